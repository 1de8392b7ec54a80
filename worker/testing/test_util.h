// Helpers shared by the worker's tests: tiny specs, leases for them, the
// samples a local run measures, and a thread-safe log collector.
#ifndef TAPSIM_WORKER_TESTING_TEST_UTIL_H_
#define TAPSIM_WORKER_TESTING_TEST_UTIL_H_

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"
#include "proto/tapsim/v1/worker_queue.pb.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/queue_convert.h"
#include "sim/sweep/task_run.h"
#include "worker/worker.h"

namespace tapsim::worker::testing {

namespace v1 = ::tapsim::v1;

// How long a test waits for an event; generous, since only a failure waits it out.
inline constexpr absl::Duration kPatience = absl::Seconds(15);

// A model-C bed of 20 disks: a tap takes about a millisecond.
inline sim::SweepSpec TinySpec(sim::Protocol protocol = sim::Protocol::kIndependent,
                               int average = 5) {
  sim::SweepSpec s;
  s.model = sim::ModelKind::kC;
  s.container = sim::Container{2, 5, 0, sim::Boundary::kWalls};
  s.particles = 20;
  s.intensities = {0.5, 1};
  s.equilibrate = 2;
  s.average = average;
  s.every = 1;
  s.seed = 7;
  s.protocol = protocol;
  return s;
}

// TinySpec() at its first intensity alone: one task.
inline sim::SweepSpec OnePointSpec(int average = 5) {
  sim::SweepSpec s = TinySpec(sim::Protocol::kIndependent, average);
  s.intensities = {0.5};
  return s;
}

// Long enough that a test stops it midway.
inline sim::SweepSpec EndlessSpec() { return OnePointSpec(10000000); }

inline std::string TaskName(int index) { return absl::StrCat("runs/1/tasks/", index); }

inline v1::Lease LeaseFor(const sim::SweepSpec& spec, int index) {
  v1::Lease lease;
  lease.set_task(TaskName(index));
  lease.set_run("runs/1");
  lease.set_index(index);
  *lease.mutable_spec() = wire::ToProto(spec);
  for (int p : sim::PointsOfTask(spec, index)) lease.add_points(p);
  return lease;
}

struct Measured {
  std::vector<v1::Sample> samples;  // by (point, tap), as the fake keeps them
  std::vector<v1::PointSummary> summaries;
  std::vector<std::string> packings;  // final_packing of each summary
  sim::SweepSink Sink() {
    return {[this](const sim::Sample& s) { samples.push_back(wire::ToProto(s)); },
            [this](const sim::PointSummary& p) {
              summaries.push_back(wire::ToProto(p));
              packings.push_back(p.final_packing);
            }};
  }
  // What a worker sends when summary i's point finishes.
  v1::PointFinished Finished(size_t i) const {
    v1::PointFinished f;
    *f.mutable_summary() = summaries[i];
    f.set_final_packing_xyz(packings[i]);
    return f;
  }
};

inline Measured RunLocally(const sim::SweepSpec& spec, int task) {
  Measured m;
  EXPECT_TRUE(sim::RunTask(spec, task, m.Sink()).ok());
  std::sort(m.samples.begin(), m.samples.end(), [](const v1::Sample& a, const v1::Sample& b) {
    return std::make_pair(a.point(), a.tap()) < std::make_pair(b.point(), b.tap());
  });
  return m;
}

// Field for field and bit for bit (NaN included): the wire bytes are equal.
template <class Message>
void ExpectSameBits(const std::vector<Message>& got, const std::vector<Message>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].SerializeAsString(), want[i].SerializeAsString())
        << "#" << i << "\ngot:  " << got[i].ShortDebugString()
        << "\nwant: " << want[i].ShortDebugString();
  }
}

template <class Message>
std::vector<Message> Vec(const google::protobuf::RepeatedPtrField<Message>& r) {
  return {r.begin(), r.end()};
}

class LogLines {
 public:
  std::function<void(absl::string_view)> Sink() {
    return [this](absl::string_view line) {
      absl::MutexLock lock(&mu_);
      lines_.emplace_back(line);
    };
  }
  int Count(absl::string_view needle) const {
    absl::MutexLock lock(&mu_);
    return CountLocked(needle);
  }
  bool Await(absl::string_view needle, absl::Duration timeout) {
    absl::MutexLock lock(&mu_);
    auto seen = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return CountLocked(needle) > 0; };
    return mu_.AwaitWithTimeout(absl::Condition(&seen), timeout);
  }
  std::string All() const {
    absl::MutexLock lock(&mu_);
    return absl::StrJoin(lines_, "\n");
  }

 private:
  int CountLocked(absl::string_view needle) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return std::count_if(lines_.begin(), lines_.end(),
                         [&](const std::string& l) { return absl::StrContains(l, needle); });
  }
  mutable absl::Mutex mu_;
  std::vector<std::string> lines_ ABSL_GUARDED_BY(mu_);
};

inline WorkerOptions TestOptions(LogLines& log) {
  WorkerOptions o;
  o.worker_id = "test";
  o.lease_wait = absl::Milliseconds(200);
  o.rpc_deadline = absl::Seconds(5);
  o.batch_interval = absl::Milliseconds(20);
  o.max_batch = 3;  // several batches per task
  o.min_backoff = absl::Milliseconds(20);
  o.max_backoff = absl::Milliseconds(200);
  o.log = log.Sink();
  return o;
}

inline int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), len), 0);
  EXPECT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  close(fd);
  return ntohs(addr.sin_port);
}

}  // namespace tapsim::worker::testing

#endif  // TAPSIM_WORKER_TESTING_TEST_UTIL_H_
