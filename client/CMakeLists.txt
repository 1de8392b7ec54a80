# tapsim_client: the CLI's commands over gRPC and its terminal views
# (output/). Results leave through report/; only `tapsim run` and
# `tapsim reproduce` (commands/run.cc, reproduce.cc and embedded_server.cc,
# compiled into the binary) link server/host for their embedded server, so
# the client's tests never link the server.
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
    commands/reproduce_plan.cc
    commands/results.cc
    commands/retry.cc
    commands/status.cc
    commands/submit.cc
    commands/watch.cc
    output/progress.cc
    output/run_format.cc
    output/watch_view.cc
  DEPS tapsim_proto tapsim_wire tapsim_sim gRPC::grpc++ absl::status absl::statusor absl::time
  PRIVATE_DEPS tapsim_report tapsim_util absl::strings absl::str_format absl::synchronization
    PkgConfig::CAIRO)

# CLI11 is slow to compile: it lives in cli.cc alone.
add_executable(tapsim main.cc cli.cc commands/run.cc commands/embedded_server.cc
  commands/reproduce.cc)
target_link_libraries(tapsim PRIVATE tapsim_client tapsim_host tapsim_report tapsim_wire tapsim_util
  CLI11::CLI11 absl::strings absl::str_format absl::synchronization absl::time)
tapsim_apply_flags(tapsim)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_client_test
    SRCS spec_options_test.cc packing_file_test.cc commands/arches_test.cc
      commands/reproduce_plan_test.cc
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
    DEPS tapsim_client tapsim_wire tapsim_report)
endif()
