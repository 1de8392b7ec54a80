# Benchmarks (Google Benchmark): speed targets live here, never in timed tests.
add_executable(tapsim_bench_model_c model_c_bench.cc)
target_link_libraries(tapsim_bench_model_c PRIVATE tapsim_sim benchmark::benchmark benchmark::benchmark_main)
tapsim_apply_flags(tapsim_bench_model_c)

add_executable(tapsim_bench_model_b model_b_bench.cc)
target_link_libraries(tapsim_bench_model_b PRIVATE tapsim_sim benchmark::benchmark benchmark::benchmark_main)
tapsim_apply_flags(tapsim_bench_model_b)

add_executable(tapsim_bench_model_a model_a_bench.cc)
target_link_libraries(tapsim_bench_model_a PRIVATE tapsim_sim benchmark::benchmark benchmark::benchmark_main)
tapsim_apply_flags(tapsim_bench_model_a)

add_executable(tapsim_bench_model_d model_d_bench.cc)
target_link_libraries(tapsim_bench_model_d PRIVATE tapsim_sim benchmark::benchmark benchmark::benchmark_main)
tapsim_apply_flags(tapsim_bench_model_d)

# Issue 5: model D against LAMMPS (bench/compare-lammps runs it).
add_executable(tapsim_compare_model_d compare_model_d.cc)
target_link_libraries(tapsim_compare_model_d PRIVATE tapsim_sim)
tapsim_apply_flags(tapsim_compare_model_d)

# Issue 19: what one paper-size point costs (bench/paper-point-costs runs it).
add_executable(tapsim_paper_point_costs paper_point_costs.cc)
target_link_libraries(tapsim_paper_point_costs PRIVATE tapsim_sim absl::strings absl::str_format)
tapsim_apply_flags(tapsim_paper_point_costs)

add_executable(tapsim_bench_rng rng_bench.cc)
target_link_libraries(tapsim_bench_rng PRIVATE tapsim_sim benchmark::benchmark benchmark::benchmark_main)
tapsim_apply_flags(tapsim_bench_rng)

add_executable(tapsim_bench_store store_bench.cc)
target_link_libraries(tapsim_bench_store PRIVATE tapsim_store tapsim_sim benchmark::benchmark benchmark::benchmark_main)
tapsim_apply_flags(tapsim_bench_store)

  add_executable(tapsim_bench_service service_bench.cc)
  target_link_libraries(tapsim_bench_service PRIVATE tapsim_host tapsim_server tapsim_store benchmark::benchmark
    tapsim_wire benchmark::benchmark_main)
  tapsim_apply_flags(tapsim_bench_service)

# Model C's stopping-rule study (issue 19): one point a call, driven by
# bench/model-c-stopping.
add_executable(tapsim_model_c_stopping model_c_stopping.cc)
target_link_libraries(tapsim_model_c_stopping PRIVATE tapsim_sim)
tapsim_apply_flags(tapsim_model_c_stopping)

# One tapsim-server process, K worker slots over the real WorkerQueue
# protocol (worker::TaskRunner), a user reading meanwhile (scale_bench.cc).
add_executable(tapsim_bench_scale scale_bench.cc)
target_link_libraries(tapsim_bench_scale PRIVATE tapsim_worker tapsim_wire tapsim_proto
  gRPC::grpc++ absl::strings absl::str_format absl::synchronization absl::time)
add_dependencies(tapsim_bench_scale tapsim-server)
tapsim_apply_flags(tapsim_bench_scale)
