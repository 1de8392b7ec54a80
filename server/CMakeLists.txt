# server/: the service core (tapsim_server: validate, submit, cancel, watch,
# the API both faces call, metrics) over the store, and its faces and host
# in their own folders.
add_subdirectory(store)

tapsim_cc_library(NAME tapsim_server
  SRCS
    api.cc
    auth.cc
    metrics.cc
    result_checks.cc
    run_filter.cc
    run_limits.cc
    service_core.cc
    watch_slots.cc
    run_watch.cc
    record_convert.cc
  HDRS
    api.h
    auth.h
    metrics.h
    result_checks.h
    run_filter.h
    run_limits.h
    service_core.h
    watch_slots.h
    record_convert.h
  DEPS tapsim_store tapsim_wire tapsim_proto absl::synchronization absl::flat_hash_map absl::time
  PRIVATE_DEPS tapsim_util)

add_subdirectory(grpc)
add_subdirectory(http)
add_subdirectory(host)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_server_test
    SRCS auth_test.cc run_filter_test.cc service_core_test.cc service_limits_test.cc
    DEPS tapsim_server)
endif()
