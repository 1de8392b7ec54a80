# worker/: the worker library (the server's embedded mode and `tapsim run`
# reuse it) and the tapsim-worker binary. It speaks the wire only: never the
# server's code.
tapsim_cc_library(NAME tapsim_worker
  SRCS worker.cc task_runner.cc
  HDRS worker.h task_runner.h
  DEPS tapsim_proto tapsim_sim gRPC::grpc++ absl::status absl::statusor absl::synchronization
    absl::time
  PRIVATE_DEPS tapsim_wire tapsim_util absl::strings absl::str_format absl::random_random)
target_compile_definitions(tapsim_worker PRIVATE TAPSIM_VERSION="${PROJECT_VERSION}")

# CLI11 is slow to compile: it lives in worker_main.cc alone.
add_executable(tapsim-worker worker_main.cc)
target_link_libraries(tapsim-worker PRIVATE tapsim_worker tapsim_wire tapsim_util CLI11::CLI11)
tapsim_apply_flags(tapsim-worker)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_worker_test
    SRCS testing/fake_worker_queue.cc testing/worker_fixture.cc worker_test.cc worker_fault_test.cc
    DEPS tapsim_worker tapsim_wire)
endif()
