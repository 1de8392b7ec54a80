# proto/: the contract, generated once into tapsim_proto (messages + gRPC stubs).
# protoc sees the files as "tapsim/v1/*.proto" (imports use that path); the
# generated code lands in ${CMAKE_CURRENT_BINARY_DIR}/tapsim/v1, so project
# code includes "proto/tapsim/v1/sweep.pb.h" (via ${PROJECT_BINARY_DIR}) and
# the generated files include each other as "tapsim/v1/..." (via this dir).
add_library(tapsim_proto STATIC
  tapsim/v1/sweep.proto
  tapsim/v1/tapsim.proto
  tapsim/v1/worker_queue.proto
  tapsim/v1/reflection_v1.proto)
target_link_libraries(tapsim_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(tapsim_proto PUBLIC ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET tapsim_proto LANGUAGE cpp)
protobuf_generate(TARGET tapsim_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>")
