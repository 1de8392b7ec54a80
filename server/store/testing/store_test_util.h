// Shared fixtures of the store tests: a fake clock, run and sample builders,
// a temporary database file and status matchers.
#ifndef TAPSIM_SERVER_STORE_TESTING_STORE_TEST_UTIL_H_
#define TAPSIM_SERVER_STORE_TESTING_STORE_TEST_UTIL_H_

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "server/store/sqlite_store.h"

namespace tapsim::store::testing {

// Time is passed to the store explicitly; tests move this clock by hand.
class FakeClock {
 public:
  absl::Time Now() const { return now_; }
  void Advance(absl::Duration d) { now_ += d; }

 private:
  absl::Time now_ = absl::FromUnixSeconds(1700000000);
};

inline NewRun MakeRun(const std::string& hash, int tasks = 2, int64_t taps = 100) {
  NewRun r;
  r.spec = absl::StrCat("{\"model\":\"C\",\"spec\":\"", hash, "\"}");
  r.spec_hash = hash;
  r.model = "C";
  r.owner = "alice";
  r.label = "lab";
  r.tags = {"paper", "model-c"};
  r.code_version = "0.1.0";
  r.taps_per_task.assign(tasks, taps);
  return r;
}

// The identity the store tests lease as, unless a test says otherwise.
inline constexpr char kIdentity[] = "alice";

// A lease request of `worker` for `identity`, with a secret of its own (each
// call a new one, as the service core makes them).
inline LeaseRequest LeaseFor(const std::string& worker, const std::string& identity = kIdentity) {
  static std::atomic<int> made{0};
  return LeaseRequest{worker, identity, absl::StrCat("secret-", ++made, "-", worker), 0};
}

inline sim::Sample MakeSample(int point, int64_t tap) {
  sim::Sample s;
  s.point = point;
  s.tap = tap;
  s.epsilon = 0.5 + point;
  s.expansion = 1.25;
  s.phi = 0.8 + 1e-6 * static_cast<double>(tap);
  s.phi_half = 0.79;
  s.bed_height = 30.5;
  s.cm_height = 15.25;
  s.arches = 12;
  s.mean_arch_size = 3.5;
  s.in_arches = 42;
  s.deposition_sweeps = tap * 3;
  s.capped = tap % 7 == 0;
  return s;
}

inline std::vector<sim::Sample> MakeSamples(int point, int64_t first_tap, int64_t count) {
  std::vector<sim::Sample> out;
  for (int64_t t = first_tap; t < first_tap + count; ++t) out.push_back(MakeSample(point, t));
  return out;
}

// A fresh path in a fresh temporary directory, removed with its WAL and
// shared-memory files on destruction.
class TempDbPath {
 public:
  TempDbPath() {
    std::string tmpl = ::testing::TempDir() + "tapsim_store_XXXXXX";
    char* dir = mkdtemp(tmpl.data());
    EXPECT_NE(dir, nullptr);
    dir_ = tmpl;
    path_ = dir_ + "/tapsim.db";
  }
  ~TempDbPath() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path_ + suffix).c_str());
    rmdir(dir_.c_str());
  }
  const std::string& path() const { return path_; }

 private:
  std::string dir_, path_;
};

MATCHER_P(StatusIs, code, "") { return arg.code() == code; }
MATCHER_P2(StatusIsWithMessage, code, substring, "") {
  return arg.code() == code && std::string(arg.message()).find(substring) != std::string::npos;
}

inline const absl::Status& StatusOf(const absl::Status& s) { return s; }
template <typename T>
const absl::Status& StatusOf(const absl::StatusOr<T>& s) {
  return s.status();
}

#define TAPSIM_ASSERT_OK(expr)                                                      \
  do {                                                                              \
    const auto& tapsim_ok_ = (expr);                                                \
    ASSERT_TRUE(tapsim_ok_.ok()) << ::tapsim::store::testing::StatusOf(tapsim_ok_); \
  } while (0)
#define TAPSIM_EXPECT_OK(expr)                                                      \
  do {                                                                              \
    const auto& tapsim_ok_ = (expr);                                                \
    EXPECT_TRUE(tapsim_ok_.ok()) << ::tapsim::store::testing::StatusOf(tapsim_ok_); \
  } while (0)

// The value of an OK StatusOr; aborts the test binary otherwise (setup only).
template <typename T>
T ValueOrDie(absl::StatusOr<T> v) {
  if (!v.ok()) {
    ADD_FAILURE() << v.status();
    std::abort();
  }
  return *std::move(v);
}

}  // namespace tapsim::store::testing

#endif  // TAPSIM_SERVER_STORE_TESTING_STORE_TEST_UTIL_H_
