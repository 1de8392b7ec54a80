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

# Issue 20: tapsim-server --reports-dir serves tapsim reproduce's reports at
# /reports/ (a copy of tests/fixtures/reports/demo): types, the report
# policy, traversal attempts, roles, and 404 without the flag.
tapsim_cc_test(NAME tapsim_reports_rest_test LABEL integration
  SRCS reports_rest_test.cc
  DEPS tapsim_testing tapsim_host tapsim_store PkgConfig::HTTPLIB protobuf::libprotobuf
    absl::strings)
target_compile_definitions(tapsim_reports_rest_test PRIVATE TAPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Issue 15, "Browsers" and "Error hygiene": Host, Origin and Content-Type
# refused before any route, the security headers, the dashboard's sign-in
# cookie, and a store failure reaching clients without SQL or path.
tapsim_cc_test(NAME tapsim_http_hardening_test LABEL integration
  SRCS http_hardening_test.cc
  DEPS tapsim_testing tapsim_host tapsim_store tapsim_wire PkgConfig::HTTPLIB protobuf::libprotobuf
    absl::strings absl::synchronization)

# Issue 15, "Tests": TLS end to end with certificates made in the test
# (tls_test.py), and examples/grpc_client.py against a real server
# (grpc_client_test.py); Python drivers over the real binaries, everything
# on 127.0.0.1, stopped by PID. Their gRPC parts need a python3 with
# python3-grpcio (Debian's, which need not be the first python3 on PATH);
# without one, grpc_client_test is skipped (77) and tls_test skips its
# client-certificate call.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(TAPSIM_GRPC_PYTHON "")
foreach(candidate /usr/bin/python3 ${Python3_EXECUTABLE})
  if(NOT TAPSIM_GRPC_PYTHON AND EXISTS ${candidate})
    execute_process(COMMAND ${candidate} -c "import grpc, google.protobuf"
      RESULT_VARIABLE grpc_missing OUTPUT_QUIET ERROR_QUIET)
    if(grpc_missing EQUAL 0)
      set(TAPSIM_GRPC_PYTHON ${candidate})
    endif()
  endif()
endforeach()
if(NOT TAPSIM_GRPC_PYTHON)
  message(STATUS "no python3 with grpc (apt-get install python3-grpcio): "
                 "integration.grpc_client_example will be skipped")
  set(TAPSIM_GRPC_PYTHON ${Python3_EXECUTABLE})
endif()
set(tapsim_py_driver_args
  --server-bin $<TARGET_FILE:tapsim-server>
  --worker-bin $<TARGET_FILE:tapsim-worker>
  --cli-bin $<TARGET_FILE:tapsim>
  --example ${PROJECT_SOURCE_DIR}/examples/grpc_client.py
  --stubs ${TAPSIM_PY_STUBS_DIR})
add_test(NAME integration.tls
  COMMAND ${TAPSIM_GRPC_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tls_test.py ${tapsim_py_driver_args})
add_test(NAME integration.grpc_client_example
  COMMAND ${TAPSIM_GRPC_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/grpc_client_test.py
    ${tapsim_py_driver_args})
# Issue 21: examples/grpc_sweep.py (submit, watch, results, packings) with
# stubs the test makes with Debian's python3-grpc-tools (its own protoc).
add_test(NAME integration.grpc_sweep_example
  COMMAND ${TAPSIM_GRPC_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/grpc_sweep_test.py
    --server-bin $<TARGET_FILE:tapsim-server>
    --worker-bin $<TARGET_FILE:tapsim-worker>
    --cli-bin $<TARGET_FILE:tapsim>
    --example ${PROJECT_SOURCE_DIR}/examples/grpc_sweep.py
    --stubs ${TAPSIM_PY_STUBS_DIR}
    --proto-dir ${PROJECT_SOURCE_DIR}/proto)
set_tests_properties(integration.tls integration.grpc_client_example
  integration.grpc_sweep_example PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)

# Issue 15, limits with clear errors: run sizes, text, queued runs per user,
# and the caps on open watches, against a real server.
tapsim_cc_test(NAME tapsim_limits_test LABEL integration
  SRCS limits_test.cc
  DEPS tapsim_testing tapsim_testing_grpc tapsim_proto PkgConfig::HTTPLIB gRPC::grpc++
    absl::strings)
target_compile_definitions(tapsim_limits_test PRIVATE
  TAPSIM_SERVER_BINARY="$<TARGET_FILE:tapsim-server>")

# Issue 20: `tapsim reproduce --scale quick` end to end (the whole report,
# then the same command again reusing every run). One ctest test,
# integration.reproduce_quick, about two minutes of two cores.
add_executable(tapsim_reproduce_test reproduce_test.cc)
target_link_libraries(tapsim_reproduce_test PRIVATE tapsim_testing protobuf::libprotobuf
  absl::strings GTest::gmock GTest::gtest_main)
tapsim_apply_flags(tapsim_reproduce_test)
target_compile_definitions(tapsim_reproduce_test PRIVATE TAPSIM_BINARY="$<TARGET_FILE:tapsim>"
  TAPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(tapsim_reproduce_test tapsim)
add_test(NAME integration.reproduce_quick COMMAND tapsim_reproduce_test)
set_tests_properties(integration.reproduce_quick PROPERTIES LABELS integration TIMEOUT 900)
