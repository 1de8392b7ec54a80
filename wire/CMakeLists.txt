# tapsim_wire: the wire's meeting with the domain. Proto <-> sim conversions
# (specs, results, the worker-queue messages apart), protobuf's JSON mapping,
# and absl::Status <-> gRPC status / HTTP code. The worker, the CLI and the
# server's faces all link it; it links neither of them.
tapsim_cc_library(NAME tapsim_wire
  SRCS
    spec_convert.cc
    result_convert.cc
    queue_convert.cc
    json.cc
    status_mapping.cc
    credentials.cc
  HDRS
    spec_convert.h
    result_convert.h
    queue_convert.h
    json.h
    status_mapping.h
    credentials.h
  DEPS tapsim_proto tapsim_sim gRPC::grpc++ absl::status absl::statusor absl::time
  PRIVATE_DEPS tapsim_util absl::strings absl::str_format absl::synchronization)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_wire_test SRCS convert_test.cc json_test.cc status_mapping_test.cc
    DEPS tapsim_wire)
endif()
