// The service's storage speed: sample ingestion into SQLite (target: at
// least 50,000 samples/s) and run submission (target: at least 500/s), on a
// WAL-mode file database like the server's.
//
//   build-bench/bench/tapsim_bench_store --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "benchmark/benchmark.h"
#include "server/store/sqlite_store.h"

namespace tapsim::store {
namespace {

std::string FreshDatabase(const std::string& name) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

std::unique_ptr<SqliteStore> OpenOrDie(const std::string& path) {
  auto store = SqliteStore::Open(path);
  if (!store.ok()) std::abort();
  return std::move(*store);
}

// Batches of state.range(0) samples of one leased task, as a worker streams them.
void BM_AppendSamples(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  auto store = OpenOrDie(FreshDatabase("tapsim_bench_samples.db"));
  const absl::Time now = absl::FromUnixSeconds(1800000000);
  NewRun run;
  run.spec = "bench";
  run.spec_hash = "bench";
  run.taps_per_task = {int64_t{1} << 40};
  if (!store->CreateRun(run, {}, now).ok()) std::abort();
  auto lease = store->LeaseTask(LeaseRequest{"bench", "bench", "bench-secret", 0},
                                absl::Hours(24), now);
  if (!lease.ok() || !lease->has_value()) std::abort();
  const LeaseToken token = (*lease)->token;
  std::vector<sim::Sample> samples(batch);
  int64_t tap = 0, stored = 0;
  for (auto _ : state) {
    for (auto& s : samples) {
      s.tap = ++tap;
      s.phi = 0.78 + 1e-9 * tap;
      s.arches = s.mean_arch_size = s.in_arches = std::numeric_limits<double>::quiet_NaN();
    }
    auto result = store->AppendSamples(token, samples);
    if (!result.ok()) std::abort();
    stored += result->inserted;
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(stored), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AppendSamples)->Arg(100)->Arg(1000)->UseRealTime()->Unit(benchmark::kMillisecond);

// One CreateRun per iteration, each a distinct spec with 10 tasks.
void BM_SubmitRuns(benchmark::State& state) {
  auto store = OpenOrDie(FreshDatabase("tapsim_bench_runs.db"));
  const absl::Time now = absl::FromUnixSeconds(1800000000);
  int64_t n = 0;
  for (auto _ : state) {
    NewRun run;
    run.spec = absl::StrCat("spec ", n);
    run.spec_hash = absl::StrCat("hash ", n);
    run.owner = "bench";
    run.taps_per_task.assign(10, 1000);
    if (!store->CreateRun(run, {}, now).ok()) std::abort();
    ++n;
  }
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SubmitRuns)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tapsim::store
