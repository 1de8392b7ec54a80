# tapsim_http: the REST/JSON + SSE face (cpp-httplib) over the same API calls.
tapsim_cc_library(NAME tapsim_http
  SRCS
    rest_server.cc
    query.cc
    rest_reply.cc
    sse_watch.cc
    http_auth.cc
    http_guard.cc
    session.cc
    report_files.cc
  HDRS
    rest_server.h
    query.h
    rest_reply.h
    sse_watch.h
    http_auth.h
    http_guard.h
    session.h
    report_files.h
  DEPS tapsim_server PkgConfig::HTTPLIB
  PRIVATE_DEPS tapsim_report tapsim_wire tapsim_util)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_http_test SRCS http_guard_test.cc report_files_test.cc DEPS tapsim_http tapsim_wire)
endif()
