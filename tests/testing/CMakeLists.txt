tapsim_cc_library(NAME tapsim_testing
  SRCS subprocess.cc child_process.cc db_query.cc
  HDRS subprocess.h child_process.h db_query.h
  DEPS GTest::gtest SQLite::SQLite3 absl::strings)

# The service harness (it runs sim's sweep runner for the samples a run must
# equal) and the gRPC health check it waits on: they link gRPC, sim and
# report, so apart. The harness starts this build's binaries, so they are
# built before it.
tapsim_cc_library(NAME tapsim_testing_grpc
  SRCS health_check.cc service_harness.cc
  HDRS health_check.h service_harness.h
  DEPS tapsim_testing tapsim_sim GTest::gtest gRPC::grpc++ absl::strings
  PRIVATE_DEPS tapsim_report absl::time)
target_compile_definitions(tapsim_testing_grpc PRIVATE
  TAPSIM_BINARY="$<TARGET_FILE:tapsim>"
  TAPSIM_SERVER_BINARY="$<TARGET_FILE:tapsim-server>"
  TAPSIM_WORKER_BINARY="$<TARGET_FILE:tapsim-worker>")
add_dependencies(tapsim_testing_grpc tapsim tapsim-server tapsim-worker)
