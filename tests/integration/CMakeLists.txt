tapsim_cc_test(NAME tapsim_integration_test LABEL integration
SRCS cli_test.cc
DEPS tapsim_testing absl::strings)
target_compile_definitions(tapsim_integration_test PRIVATE TAPSIM_BINARY="$<TARGET_FILE:tapsim>")
add_dependencies(tapsim_integration_test tapsim)

# The service end to end: tapsim-server, tapsim-worker and the CLI as
# separate processes on 127.0.0.1, started by the service harness
# (tests/testing/service_harness.h, which has them built first).
tapsim_cc_test(NAME tapsim_service_e2e_test LABEL integration
  SRCS service_test.cc
  DEPS tapsim_testing tapsim_testing_grpc tapsim_client tapsim_report tapsim_wire tapsim_sim SQLite::SQLite3
    tapsim_proto gRPC::grpc++ PkgConfig::HTTPLIB protobuf::libprotobuf absl::strings absl::time)
target_compile_definitions(tapsim_service_e2e_test PRIVATE TAPSIM_BINARY="$<TARGET_FILE:tapsim>")

# Faults injected into that service: workers and the server killed or
# stopped mid-task, a corrupted checkpoint (issue 7).
tapsim_cc_test(NAME tapsim_durability_test LABEL integration
  SRCS durability_test.cc
  DEPS tapsim_testing tapsim_testing_grpc tapsim_client tapsim_wire tapsim_sim SQLite::SQLite3
    absl::strings absl::time)

# The REST/JSON face of tapsim-server (issue 8) against a real server.
tapsim_cc_test(NAME tapsim_rest_test LABEL integration
  SRCS rest_test.cc
  DEPS tapsim_testing tapsim_testing_grpc tapsim_report PkgConfig::HTTPLIB protobuf::libprotobuf
    absl::strings)
target_compile_definitions(tapsim_rest_test PRIVATE TAPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Issue 15: every RPC and route x every kind of caller, in one table.
tapsim_cc_test(NAME tapsim_auth_matrix_test LABEL integration
  SRCS auth_matrix_test.cc
  DEPS tapsim_testing tapsim_host tapsim_store tapsim_wire PkgConfig::HTTPLIB protobuf::libprotobuf
    absl::strings)
