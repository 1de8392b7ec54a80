tapsim_cc_library(NAME tapsim_client
  SRCS
    spec_options.cc
    local_runner.cc
    commands/run.cc
    output/plot.cc
    output/progress.cc
    output/results_format.cc
  DEPS tapsim_sim tapsim_server tapsim_util absl::strings absl::str_format absl::synchronization PkgConfig::CAIRO)

# CLI11 is slow to compile: it lives in cli.cc alone.
add_executable(tapsim main.cc cli.cc)
target_link_libraries(tapsim PRIVATE tapsim_client CLI11::CLI11)
tapsim_apply_flags(tapsim)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_client_test
    SRCS spec_options_test.cc output/results_format_test.cc output/plot_test.cc
    DEPS tapsim_client PkgConfig::FONTCONFIG)
endif()
