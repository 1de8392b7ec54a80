# Bounded fuzzing of the parsers that read bytes from outside (fuzz_test.cc):
# a unit test, so the sanitizer stage of .ci/run runs it under ASan + UBSan.
if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_fuzz_test
    SRCS fuzz_test.cc mutator.cc
    DEPS tapsim_client tapsim_wire tapsim_sim tapsim_proto protobuf::libprotobuf absl::statusor)
  target_compile_definitions(tapsim_fuzz_test PRIVATE
    TAPSIM_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
endif()
