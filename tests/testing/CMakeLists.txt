tapsim_cc_library(NAME tapsim_testing
  SRCS subprocess.cc child_process.cc db_query.cc
  HDRS subprocess.h child_process.h db_query.h
  DEPS GTest::gtest SQLite::SQLite3 absl::strings)

# The gRPC health check of a server under test (links gRPC, so apart).
tapsim_cc_library(NAME tapsim_testing_grpc
  SRCS health_check.cc
  HDRS health_check.h
  DEPS gRPC::grpc++ absl::strings)
