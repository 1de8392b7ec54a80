tapsim_cc_library(NAME tapsim_testing
  SRCS subprocess.cc
  HDRS subprocess.h
  DEPS GTest::gtest)
