# tapsim_output: result formats (CSV, JSON, tables) and pictures (plots,
# packings), for the CLI and the server's REST face alike.
tapsim_cc_library(NAME tapsim_output
  SRCS
    output/packing_picture.cc
    output/cairo_file.cc
    output/plot.cc
    output/results_format.cc
    output/text_file.cc
  DEPS tapsim_sim tapsim_server tapsim_util absl::strings absl::str_format PkgConfig::CAIRO)

tapsim_cc_library(NAME tapsim_client
  SRCS
    spec_options.cc
    rpc.cc
    packing_file.cc
    commands/arches.cc
    commands/cancel.cc
    commands/list.cc
    commands/packing.cc
    commands/plot.cc
    commands/results.cc
    commands/retry.cc
    commands/run.cc
    commands/status.cc
    commands/submit.cc
    commands/watch.cc
    output/progress.cc
    output/run_format.cc
    output/watch_view.cc
  DEPS tapsim_output tapsim_sim tapsim_server tapsim_host tapsim_util absl::strings absl::str_format absl::synchronization
       absl::time PkgConfig::CAIRO)

# CLI11 is slow to compile: it lives in cli.cc alone.
add_executable(tapsim main.cc cli.cc)
target_link_libraries(tapsim PRIVATE tapsim_client CLI11::CLI11)
tapsim_apply_flags(tapsim)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_client_test
    SRCS spec_options_test.cc output/results_format_test.cc output/plot_test.cc
         packing_file_test.cc commands/arches_test.cc
    DEPS tapsim_client PkgConfig::FONTCONFIG)
  # The commands over gRPC, against a fake TapSim server on 127.0.0.1.
  tapsim_cc_test(NAME tapsim_client_rpc_test
    SRCS
      rpc_test.cc
      commands/commands_test.cc
      commands/watch_test.cc
      output/run_format_test.cc
      output/watch_view_test.cc
      testing/fake_tapsim.cc
    DEPS tapsim_client)
endif()
