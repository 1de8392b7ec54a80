tapsim_cc_library(NAME tapsim_testing
  SRCS subprocess.cc child_process.cc
  HDRS subprocess.h child_process.h
  DEPS GTest::gtest)
