# server/: the service core, proto conversions, gRPC and REST faces.
# server/store/ (SQL only there) is its own library, tapsim_store.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/store/CMakeLists.txt)
  add_subdirectory(store)
endif()

# tapsim_server: proto <-> domain conversions and the status mapping. Light:
# the worker and the CLI link it too.
tapsim_cc_library(NAME tapsim_server
  SRCS proto_convert.cc status_mapping.cc
  HDRS proto_convert.h status_mapping.h
  DEPS tapsim_proto tapsim_sim)

# tapsim_service: the service core over the store and its gRPC face.
tapsim_cc_library(NAME tapsim_service
  SRCS
    api.cc
    metrics.cc
    run_filter.cc
    service_core.cc
    run_watch.cc
    record_convert.cc
    grpc/tapsim_service.cc
    grpc/worker_queue_service.cc
  HDRS
    api.h
    metrics.h
    run_filter.h
    service_core.h
    record_convert.h
    grpc/tapsim_service.h
    grpc/worker_queue_service.h
  DEPS tapsim_server tapsim_store tapsim_util gRPC::grpc++ absl::synchronization
    absl::flat_hash_map absl::time)

# tapsim_rest: the REST/JSON face (cpp-httplib) over the same API calls.
tapsim_cc_library(NAME tapsim_rest
  SRCS http/rest_server.cc
  HDRS http/rest_server.h
  DEPS tapsim_service tapsim_output PkgConfig::HTTPLIB)

if(EXISTS ${CMAKE_SOURCE_DIR}/worker/CMakeLists.txt)
  # tapsim_host: a running server process (store, core, gRPC, health,
  # reflection, embedded workers): tapsim-server and `tapsim run` use it.
  tapsim_cc_library(NAME tapsim_host
    SRCS server.cc
    HDRS server.h
    DEPS tapsim_service tapsim_rest tapsim_worker gRPC::grpc++ gRPC::grpc++_reflection)

  add_executable(tapsim-server server_main.cc)
  target_link_libraries(tapsim-server PRIVATE tapsim_host CLI11::CLI11 tapsim_web_assets)
  tapsim_apply_flags(tapsim-server)
endif()

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_server_test SRCS proto_convert_test.cc status_mapping_test.cc
    DEPS tapsim_server)
  tapsim_cc_test(NAME tapsim_service_test
    SRCS run_filter_test.cc service_core_test.cc
    DEPS tapsim_service)
endif()
