# tapsim-autoscale: Slurm jobs of workers on demand (autoscale_main.cc). A
# client of the server (wire + proto), never its code; the policy is pure.
tapsim_cc_library(NAME tapsim_autoscale
  SRCS policy.cc queue_probe.cc slurm.cc
  HDRS policy.h queue_probe.h slurm.h
  DEPS tapsim_proto tapsim_wire gRPC::grpc++ absl::status absl::statusor absl::time
  PRIVATE_DEPS absl::strings)

add_executable(tapsim-autoscale autoscale_main.cc)
target_link_libraries(tapsim-autoscale PRIVATE tapsim_autoscale tapsim_wire tapsim_util
  CLI11::CLI11 absl::strings absl::str_format absl::synchronization)
tapsim_apply_flags(tapsim-autoscale)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_autoscale_test SRCS policy_test.cc slurm_test.cc
    DEPS tapsim_autoscale)
endif()
