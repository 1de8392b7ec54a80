# server/: the service core, proto conversions, gRPC and REST faces.
# server/store/ (SQL only there) is its own library, tapsim_store.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/store/CMakeLists.txt)
  add_subdirectory(store)
endif()

# --- tapsim_server (proto conversions; the service core follows) ---
tapsim_cc_library(NAME tapsim_server
  SRCS proto_convert.cc status_mapping.cc
  HDRS proto_convert.h status_mapping.h
  DEPS tapsim_proto tapsim_sim)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_server_test SRCS proto_convert_test.cc status_mapping_test.cc
    DEPS tapsim_server)
endif()
