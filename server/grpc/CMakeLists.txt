# tapsim_grpc: the TapSim and WorkerQueue gRPC services, thin over the core.
tapsim_cc_library(NAME tapsim_grpc
  SRCS tapsim_service.cc worker_queue_service.cc reflection_service.cc
  HDRS tapsim_service.h worker_queue_service.h reflection_service.h
  DEPS tapsim_server tapsim_proto gRPC::grpc++
  PRIVATE_DEPS tapsim_wire tapsim_util)
