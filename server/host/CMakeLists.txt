# tapsim_host: the composition root. A running server process (store, core,
# gRPC, health, reflection, the REST face, embedded workers), and the
# tapsim-server binary; `tapsim run` links it for its embedded server. The
# only server code that links worker/.
tapsim_cc_library(NAME tapsim_host
  SRCS server.cc token_command.cc listen_policy.cc backup_schedule.cc
  HDRS server.h token_command.h listen_policy.h backup_schedule.h
  DEPS tapsim_server tapsim_http tapsim_worker gRPC::grpc++
  PRIVATE_DEPS tapsim_grpc tapsim_store tapsim_wire gRPC::grpc++_reflection)

add_executable(tapsim-server server_main.cc)
target_link_libraries(tapsim-server PRIVATE tapsim_host tapsim_store tapsim_web tapsim_util CLI11::CLI11)
tapsim_apply_flags(tapsim-server)
# Where the README, scripts and users' job files have always found it.
set_target_properties(tapsim-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/server)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_host_test SRCS listen_policy_test.cc DEPS tapsim_host)
endif()
