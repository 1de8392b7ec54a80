tapsim_cc_library(NAME tapsim_util
  SRCS constant_time.cc duration.cc format.cc sha256.cc text.cc
  HDRS constant_time.h duration.h format.h status_macros.h sha256.h text.h
  DEPS absl::status absl::statusor absl::strings absl::str_format absl::time)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_util_test SRCS constant_time_test.cc duration_test.cc format_test.cc sha256_test.cc text_test.cc DEPS tapsim_util)
endif()
