tapsim_cc_test(NAME tapsim_integration_test LABEL integration
  SRCS cli_test.cc
  DEPS tapsim_testing absl::strings)
target_compile_definitions(tapsim_integration_test PRIVATE TAPSIM_BINARY="$<TARGET_FILE:tapsim>")
add_dependencies(tapsim_integration_test tapsim)
