// Durability end to end (DESIGN.md, "Queue semantics"; issue 7): faults
// injected into a real tapsim-server and real tapsim-worker processes on
// 127.0.0.1 (OS-chosen port, temporary database), every process stopped by
// its pid. After each fault the run must finish with every sample stored
// exactly once and equal, bit for bit, to sim's own runner (sim::RunTask).
//
// Progress is polled from the database, opened read-only beside the server
// (WAL mode); the database is written only while the server is stopped (or,
// in the locked-database test, locked without a write).
//
// Each test works in a directory of its own under the test temporary
// directory, removed when the test passes and kept (logs, databases) when it
// fails.
#include <signal.h>
#include <sqlite3.h>

#include <functional>
#include <future>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/sweep/task_run.h"
#include "tests/testing/child_process.h"
#include "tests/testing/db_query.h"
#include "tests/testing/health_check.h"
#include "tests/testing/service_harness.h"
#include "tests/testing/subprocess.h"

namespace tapsim {
namespace {

using ::tapsim::testing::ChildProcess;
using ::tapsim::testing::DiskSweep;
using ::tapsim::testing::HealthStatus;
using ::tapsim::testing::ProcessResult;
using ::tapsim::testing::Query;
using ::tapsim::testing::QueryInt;
using ::tapsim::testing::ReferenceInBackground;
using ::tapsim::testing::RunProcess;
using ::tapsim::testing::WaitUntil;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

// Seconds a lease lives without a heartbeat (the server's minimum), and
// between a worker's checkpoints: faults and their recovery take seconds.
constexpr char kLeaseTtl[] = "2";
constexpr char kCheckpointEvery[] = "0.2";
// The longest wait of a worker between attempts to reach a server that is
// down: short, so that a restarted server is found at once.
constexpr char kMaxBackoff[] = "0.2";

// The parts of a "a|b|c" row, as integers.
std::vector<int64_t> Ints(const std::string& row) {
  std::vector<int64_t> out;
  for (absl::string_view f : absl::StrSplit(row, '|')) {
    int64_t v = -1;
    EXPECT_TRUE(absl::SimpleAtoi(f, &v)) << row;
    out.push_back(v);
  }
  return out;
}

// Replaces the blob of the one stored checkpoint by edit(blob). REQUIRES: the
// server is stopped.
void RewriteCheckpoint(const std::string& db_path,
                       const std::function<std::string(std::string)>& edit) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_stmt* read = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT blob FROM checkpoints", -1, &read, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(read), SQLITE_ROW) << "no checkpoint stored";
  const std::string blob(static_cast<const char*>(sqlite3_column_blob(read, 0)),
                         sqlite3_column_bytes(read, 0));
  EXPECT_EQ(sqlite3_step(read), SQLITE_DONE) << "more than one checkpoint stored";
  sqlite3_finalize(read);
  const std::string edited = edit(blob);
  ASSERT_NE(edited, blob);
  sqlite3_stmt* write = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "UPDATE checkpoints SET blob = ?", -1, &write, nullptr),
            SQLITE_OK);
  sqlite3_bind_blob(write, 1, edited.data(), static_cast<int>(edited.size()), SQLITE_TRANSIENT);
  EXPECT_EQ(sqlite3_step(write), SQLITE_DONE) << sqlite3_errmsg(db);
  sqlite3_finalize(write);
  sqlite3_close(db);
}

class DurabilityTest : public ::tapsim::testing::ServiceHarness {
 protected:
  DurabilityTest()
      : ServiceHarness(
            {.server_flags = {"--lease-ttl", kLeaseTtl},
             .worker_flags = {"--checkpoint-every", kCheckpointEvery, "--max-backoff", kMaxBackoff},
             .start_timeout = 20,
             .stop_timeout = 20,
             .cli_timeout = 60}) {}

  // The files made immutable writable again, then every process stopped.
  void TearDown() override {
    SetImmutable(immutable_, false);
    ServiceHarness::TearDown();
  }

  // Waits for a checkpoint of task 0 of `run` past tap 20 and returns its
  // taps; -1 after 20 s.
  int64_t WaitForCheckpoint(const std::string& run) {
    const std::string id = std::string(absl::StripPrefix(run, "runs/"));
    const std::string sql = absl::StrCat(
        "SELECT checkpoint_taps_done FROM tasks WHERE run_id = ", id, " AND task_index = 0");
    int64_t taps = -1;
    WaitUntil([&] { return (taps = QueryInt(db_, sql)) >= 20; }, 20);
    return taps >= 20 ? taps : -1;
  }

  // The opening most tests share: the reference of `sweep` set computing,
  // the server, worker w1, and `sweep` submitted.
  struct Opening {
    std::shared_future<std::string> reference;  // ReferenceInBackground(sweep.Spec())
    ChildProcess* w1 = nullptr;
    std::string run;  // the run's name
  };
  Opening StartAndSubmit(const DiskSweep& sweep) {
    Opening opening;
    opening.reference = ReferenceInBackground(sweep.Spec());
    StartServer();
    opening.w1 = StartWorker("w1");
    opening.run = Submit(sweep);
    return opening;
  }

  // Task 0's state, attempt, failures, lease losses, checkpoint taps and
  // taps total, as integers; empty unless there is exactly one task.
  std::vector<int64_t> TaskCounters() {
    const std::vector<std::string> rows =
        Query(db_,
              "SELECT state, attempt, failures, lease_losses, checkpoint_taps_done, taps_total "
              "FROM tasks");
    if (rows.size() != 1) return {};
    return Ints(rows[0]);
  }

  // Where task 0 was given back: its checkpoint's taps, and its taps in all.
  struct Release {
    int64_t checkpoint = 0, total = 0;
  };
  // Task 0 given back uncounted before its end, at *release: QUEUED again
  // after one attempt, counted as neither a failure nor a lost lease, its
  // checkpoint short of its total (`late` says so if not).
  // REQUIRES: called in ASSERT_NO_FATAL_FAILURE; its ASSERTs end the test.
  void ExpectReleasedUncounted(absl::string_view late, Release* release) {
    // state, attempt, failures, lease losses, checkpoint, total
    const std::vector<int64_t> t = TaskCounters();
    ASSERT_EQ(t.size(), 6u) << "one task, six columns";
    EXPECT_EQ(t[0], 1) << "the task should be QUEUED again";
    EXPECT_EQ(t[1], 1);
    EXPECT_EQ(t[2], 0) << "a release is not a failure";
    EXPECT_EQ(t[3], 0) << "a release is not a lost lease";
    ASSERT_LT(t[4], t[5]) << late << ": the task had finished";
    *release = {.checkpoint = t[4], .total = t[5]};
  }

  // The end of a run whose one task was given back uncounted at `release`:
  // it finishes bit-identical to `reference`, `resumer` resumed it as
  // attempt 2 from that checkpoint, with no failure or lost lease counted,
  // and every sample is stored once. Stops the workers and the server.
  void FinishResumedOnce(const std::string& run, const DiskSweep& sweep,
                         const std::string& reference, ChildProcess* resumer, Release release) {
    FinishRun(run, reference, "resumed run and sweep runner differ");
    EXPECT_THAT(resumer->err(), HasSubstr(absl::StrCat("attempt 2: resumed at tap ",
                                                       release.checkpoint, " of ", release.total)));
    EXPECT_THAT(Query(db_, "SELECT state, attempt, failures, lease_losses FROM tasks"),
                ElementsAre("3|2|0|0"));
    EXPECT_THAT(SampleCounts(), ::testing::ElementsAreArray(sweep.ExpectedCounts()));
  }

  // The run finished: every sample of `sweep` stored once, the run SUCCEEDED.
  void ExpectSucceededOnce(const DiskSweep& sweep) {
    EXPECT_THAT(SampleCounts(), ::testing::ElementsAreArray(sweep.ExpectedCounts()));
    EXPECT_THAT(Query(db_, "SELECT state FROM runs"), ElementsAre("3"));
  }

  // A submit (of another sweep) while the database cannot be written: it
  // fails, saying it is the database, with a request id; the file's path
  // is for the server's log only (issue 15, error hygiene).
  ProcessResult ExpectSubmitRefused() {
    DiskSweep other;
    other.seed = 22;
    const ProcessResult refused = TrySubmit(other);
    EXPECT_EQ(refused.exit_code, 1) << refused.out << refused.err;
    EXPECT_THAT(refused.err, HasSubstr("database error: "));
    EXPECT_THAT(refused.err, HasSubstr("(request id "));
    EXPECT_THAT(refused.err, Not(HasSubstr(db_)));
    return refused;
  }

  // The checkpoint stored now, and task 0's state, taps done and total.
  std::vector<std::string> Task0() {
    return Query(db_,
                 "SELECT checkpoint_taps_done, state, taps_done, taps_total FROM tasks "
                 "WHERE task_index = 0");
  }

  // "attempt=N worker=W" of every lease granted, in order.
  std::vector<std::string> Leases() {
    return Query(db_,
                 "SELECT substr(payload, instr(payload, 'attempt=')) FROM events "
                 "WHERE kind = 3 AND payload LIKE 'state=LEASED%' ORDER BY seq");
  }

  // chattr +i (or -i) on `files`; whether it worked. Files made immutable
  // are listed in immutable_, so that TearDown makes them writable again.
  bool SetImmutable(const std::vector<std::string>& files, bool on) {
    if (files.empty()) return true;
    std::vector<std::string> argv = {"/usr/bin/chattr", on ? "+i" : "-i"};
    argv.insert(argv.end(), files.begin(), files.end());
    const ProcessResult r = RunProcess(argv, 20);
    if (r.exit_code != 0) return false;
    immutable_ = on ? files : std::vector<std::string>();
    return true;
  }

  std::vector<std::string> immutable_;
};

TEST_F(DurabilityTest, WorkerKilledMidTaskIsResumedFromItsCheckpointByAnother) {
  const DiskSweep sweep;
  const auto [reference, w1, run] = StartAndSubmit(sweep);
  ASSERT_GE(WaitForCheckpoint(run), 20) << w1->err();
  ASSERT_EQ(KillWorker(w1), -1);
  // Killed mid-task: still leased, a checkpoint stored, taps left to do.
  const std::vector<std::string> at_kill = Task0();
  ASSERT_EQ(at_kill.size(), 1u);
  std::vector<std::string> cols = absl::StrSplit(at_kill[0], '|');
  int64_t checkpoint = 0, total = 0;
  ASSERT_TRUE(absl::SimpleAtoi(cols[0], &checkpoint));
  ASSERT_TRUE(absl::SimpleAtoi(cols[3], &total));
  EXPECT_EQ(cols[1], "2") << "task 0 should still be LEASED to the dead worker";
  ASSERT_LT(checkpoint, total) << "the kill came too late: the task had finished";

  ChildProcess* w2 = StartWorker("w2");
  FinishRun(run, reference.get(), "resumed run and sweep runner differ");

  EXPECT_THAT(w2->err(),
              HasSubstr(absl::StrCat("attempt 2: resumed at tap ", checkpoint, " of ", total)));
  EXPECT_THAT(Leases(), ElementsAre("attempt=1 worker=w1/0", "attempt=2 worker=w2/0"));
  EXPECT_THAT(Query(db_, "SELECT state, attempt, taps_done, taps_total FROM tasks"),
              ElementsAre(absl::StrCat("3|2|", total, "|", total)));
  ExpectSucceededOnce(sweep);
}

TEST_F(DurabilityTest, WorkerStoppedPastItsLeaseIsFencedOffWhenItComesBack) {
  const DiskSweep sweep;
  const auto [reference, w1, run] = StartAndSubmit(sweep);
  ASSERT_GE(WaitForCheckpoint(run), 20) << w1->err();
  ASSERT_TRUE(w1->Signal(SIGSTOP));
  ChildProcess* w2 = StartWorker("w2");
  WatchToTheEnd(run);  // w2 leases the task once w1's lease expires, and finishes it
  EXPECT_THAT(Leases(), ElementsAre("attempt=1 worker=w1/0", "attempt=2 worker=w2/0"));
  const std::vector<std::string> tasks_done = Query(db_, "SELECT * FROM tasks");
  const std::vector<std::string> runs_done = Query(db_, "SELECT * FROM runs");
  const int64_t events_done = QueryInt(db_, "SELECT COUNT(*) FROM events");
  const int64_t samples_done = QueryInt(db_, "SELECT COUNT(*) FROM samples");

  // w1 wakes up under a stale lease, mid-tap, with samples to send.
  ASSERT_TRUE(w1->Signal(SIGCONT));
  EXPECT_TRUE(WaitUntil([&] { return absl::StrContains(w1->err(), "abandoning the task"); }, 15))
      << w1->err();
  EXPECT_THAT(w1->err(), HasSubstr("attempt 1: lease lost"));
  EXPECT_TRUE(w1->running()) << "the worker should go on leasing: " << w1->err();
  EXPECT_EQ(SamplesCsv(run), reference.get());
  StopWorkers();
  EXPECT_THAT(w1->err(), HasSubstr("0 tasks completed, 0 released, 0 failed, 0 cancelled, "
                                   "1 abandoned"));
  EXPECT_THAT(w2->err(), HasSubstr("1 tasks completed"));
  StopServer();

  // Nothing w1 sent after its lease expired was stored.
  EXPECT_EQ(Query(db_, "SELECT * FROM tasks"), tasks_done);
  EXPECT_EQ(Query(db_, "SELECT * FROM runs"), runs_done);
  EXPECT_EQ(QueryInt(db_, "SELECT COUNT(*) FROM events"), events_done);
  EXPECT_EQ(QueryInt(db_, "SELECT COUNT(*) FROM samples"), samples_done);
  ExpectSucceededOnce(sweep);
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM events WHERE kind = 2 AND payload = 'SUCCEEDED'"),
              ElementsAre("1"));
}

// Kills the worker after a checkpoint, stops the server, rewrites the stored
// checkpoint with `corrupt`, restarts, and lets a second worker run the task.
// Returns that worker's log.
class DurabilityCorruptCheckpointTest : public DurabilityTest {
 protected:
  std::string RunWithCorruptedCheckpoint(const std::function<std::string(std::string)>& corrupt) {
    const DiskSweep sweep;
    const auto [reference, w1, run] = StartAndSubmit(sweep);
    EXPECT_GE(WaitForCheckpoint(run), 20) << w1->err();
    KillWorker(w1);
    StopServer();
    RewriteCheckpoint(db_, corrupt);
    StartServer();
    ChildProcess* w2 = StartWorker("w2");
    FinishRun(run, reference.get(), "a corrupted checkpoint changed the samples");
    EXPECT_THAT(Query(db_, "SELECT state, attempt FROM tasks"), ElementsAre("3|2"));
    ExpectSucceededOnce(sweep);
    return w2->err();
  }
};

TEST_F(DurabilityCorruptCheckpointTest, TruncatedCheckpointIsRefusedAndTheTaskStartsAfresh) {
  const std::string log =
      RunWithCorruptedCheckpoint([](std::string b) { return b.substr(0, b.size() / 2); });
  EXPECT_THAT(log, HasSubstr("attempt 2: checkpoint unusable ("));
  EXPECT_THAT(log, HasSubstr("): starting from scratch"));
  EXPECT_THAT(log, HasSubstr("attempt 2: started, 610 taps"));
}

TEST_F(DurabilityCorruptCheckpointTest, GarbageCheckpointIsRefusedAndTheTaskStartsAfresh) {
  // A well-formed TaskCheckpointState whose run state is five stray bytes.
  const std::string log = RunWithCorruptedCheckpoint(
      [](std::string) { return std::string("\x0a\x05\xde\xad\xbe\xef\x00", 7); });
  EXPECT_THAT(log, HasSubstr("attempt 2: checkpoint unusable ("));
  EXPECT_THAT(log, HasSubstr("attempt 2: started, 610 taps"));
}

// The offset in a stored checkpoint blob (a serialized TaskCheckpointState,
// field 1 the run state) of byte `at` of sim::TaskRun::Checkpoint()'s bytes.
size_t RunStateByte(const std::string& blob, size_t at) {
  size_t i = 1;  // past the tag of field 1
  while (static_cast<unsigned char>(blob[i]) & 0x80) ++i;
  return i + 1 + at;
}

// TaskRun::Checkpoint() (sim/sweep/task_run.cc): tag, version, task, point,
// tap in point (4 bytes each), then taps done (8, little-endian), the number
// of samples measured at the point so far (8), and those samples: point (4),
// tap (8), epsilon, expansion, phi, ... (8 each).
constexpr size_t kTapsDoneByte = 20;
constexpr size_t kFirstSamplePhiTopByte = 36 + 4 + 8 + 8 + 8 + 7;

// One bit flipped in the tap counter: the blob still parses, and the RNG
// stream of every later tap is keyed by that counter.
// (Before task checkpoints carried a checksum, this resumed at the wrong tap.)
TEST_F(DurabilityCorruptCheckpointTest, FlippedTapCounterIsRefusedAndTheTaskStartsAfresh) {
  const std::string log = RunWithCorruptedCheckpoint([](std::string b) {
    b[RunStateByte(b, kTapsDoneByte)] ^= 0x01;
    return b;
  });
  EXPECT_THAT(log, HasSubstr("attempt 2: checkpoint unusable ("));
  EXPECT_THAT(log, HasSubstr("attempt 2: started, 610 taps"));
}

// One bit flipped in the exponent of a sample kept in the checkpoint for the
// point's summary: the samples table is right (that sample was stored
// before), the summary must be too.
// (Before task checkpoints carried a checksum, the summary took the flip.)
TEST_F(DurabilityCorruptCheckpointTest, FlippedSampleInACheckpointIsRefusedAndTheTaskStartsAfresh) {
  const std::string log = RunWithCorruptedCheckpoint([](std::string b) {
    b[RunStateByte(b, kFirstSamplePhiTopByte)] ^= 0x10;
    return b;
  });
  sim::PointSummary reference;
  ASSERT_TRUE(
      sim::RunTask(DiskSweep().Spec(), 0, {{}, [&](const sim::PointSummary& p) { reference = p; }})
          .ok());
  const std::vector<std::string> phi = Query(db_, "SELECT phi_mean FROM summaries");
  double stored_phi = 0;
  ASSERT_EQ(phi.size(), 1u);
  ASSERT_TRUE(absl::SimpleAtod(phi[0], &stored_phi));
  EXPECT_NEAR(stored_phi, reference.phi.mean, 1e-13) << "the summary took the corrupted sample";
  EXPECT_THAT(log, HasSubstr("attempt 2: checkpoint unusable ("));
  EXPECT_THAT(log, HasSubstr("attempt 2: started, 610 taps"));
}

// Each trial: a 3-point sweep on two workers, the server SIGKILLed at a
// seeded random moment after the submit, restarted on the same database and
// port. The workers reconnect; the run finishes; nothing lost or duplicated.
TEST_F(DurabilityTest, ServerKilledAtRandomMomentsLosesNothing) {
  constexpr int kTrials = 10;
  DiskSweep sweep;
  sweep.eps = {0.5, 1, 2};
  sweep.average = 80;
  sweep.seed = 13;
  auto reference = ReferenceInBackground(sweep.Spec());
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> delay_ms(0, 1500);
  for (int trial = 0; trial < kTrials; ++trial) {
    SCOPED_TRACE(absl::StrCat("trial ", trial));
    db_ = absl::StrCat(dir_, "/trial", trial, ".db");
    port_ = 0;
    StartServer();
    StartWorker(absl::StrCat("t", trial, "a"));
    StartWorker(absl::StrCat("t", trial, "b"));
    const std::string run = Submit(sweep);
    const int delay = delay_ms(rng);
    absl::SleepFor(absl::Milliseconds(delay));
    const int64_t stored_before = QueryInt(db_, "SELECT COUNT(*) FROM samples");
    KillServer();
    StartServer();
    FinishRun(run, reference.get(), absl::StrCat("killed after ", delay, " ms"));
    workers_.clear();
    EXPECT_THAT(SampleCounts(), ::testing::ElementsAreArray(sweep.ExpectedCounts()))
        << "killed after " << delay << " ms, " << stored_before << " samples stored";
    EXPECT_THAT(Query(db_, "SELECT state FROM runs"), ElementsAre("3"));
    EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM summaries"), ElementsAre("3"));
  }
}

// Slurm-style preemption: SIGUSR1 (the warning before the wall time) makes
// the worker stop after its tap, checkpoint, give the task back and exit 0.
// The task is queued again at once, counted as neither a failure nor a lost
// lease, and another worker resumes it from that checkpoint, bit-identically.
TEST_F(DurabilityTest, WorkerPreemptedWithSigusr1ReleasesItsTaskToAnother) {
  const DiskSweep sweep;
  const auto [reference, w1, run] = StartAndSubmit(sweep);
  ASSERT_GE(WaitForCheckpoint(run), 20) << w1->err();
  ASSERT_TRUE(w1->Signal(SIGUSR1));
  ASSERT_EQ(w1->Wait(10), 0) << w1->err();  // a bound for safety: it takes a fraction of that
  EXPECT_THAT(w1->err(), HasSubstr("User defined signal 1: releasing the running tasks"));
  EXPECT_THAT(w1->err(), HasSubstr("0 tasks completed, 1 released, 0 failed, 0 cancelled, "
                                   "0 abandoned"));
  Release release;
  ASSERT_NO_FATAL_FAILURE(ExpectReleasedUncounted("the signal came too late", &release));
  // The checkpoint stored is the one taken at the release, after the last tap.
  EXPECT_THAT(w1->err(),
              HasSubstr(absl::StrCat("attempt 1: released (worker shutting down, at tap ",
                                     release.checkpoint, "), requeued")));

  ChildProcess* w2 = StartWorker("w2");
  FinishResumedOnce(run, sweep, reference.get(), w2, release);
}

// The server drained (SIGTERM) with a task running on a remote worker: the
// worker is asked to checkpoint and give it back, the server waits for that,
// then exits 0. Restarted on the same database and port, it hands the task
// out again to the same worker, which resumes it; the release counted as
// nothing.
TEST_F(DurabilityTest, ServerDrainGetsRunningTasksBackCheckpointedAndUncounted) {
  const DiskSweep sweep;
  const auto [reference, w1, run] = StartAndSubmit(sweep);
  ASSERT_GE(WaitForCheckpoint(run), 20) << w1->err();
  StopServer();  // exits 0
  EXPECT_THAT(server_->err(), HasSubstr("waiting for 1 leased tasks to be checkpointed and "
                                        "released"));
  EXPECT_THAT(w1->err(), HasSubstr("attempt 1: released (the server is shutting down, at tap "));
  Release release;
  ASSERT_NO_FATAL_FAILURE(ExpectReleasedUncounted("the drain came too late", &release));
  EXPECT_TRUE(w1->running()) << "a worker outlives its server: " << w1->err();

  StartServer();
  FinishResumedOnce(run, sweep, reference.get(), w1, release);
}

// Another process opens the database and holds its write lock (BEGIN
// EXCLUSIVE) while a run is going: the server's health turns NOT_SERVING,
// a user's write is refused with UNAVAILABLE naming the database, nothing is
// stored meanwhile and nothing stored is lost. Once the lock is let go the
// server is SERVING again and the run completes, bit-identical.
TEST_F(DurabilityTest, DatabaseLockedByAnotherProcessIsNotServingUntilItLetsGo) {
  const DiskSweep sweep;
  const auto [reference, w1, run] = StartAndSubmit(sweep);
  ASSERT_GE(WaitForCheckpoint(run), 20) << w1->err();
  EXPECT_EQ(HealthStatus(address_), "SERVING");

  sqlite3* locker = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_.c_str(), &locker, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_busy_timeout(locker, 10000);
  ASSERT_EQ(sqlite3_exec(locker, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(locker);
  const int64_t stored_at_lock = QueryInt(db_, "SELECT COUNT(*) FROM samples");
  EXPECT_TRUE(AwaitHealth("NOT_SERVING", 20)) << HealthStatus(address_) << "\n" << server_->err();

  EXPECT_THAT(ExpectSubmitRefused().err, HasSubstr("database is locked"));
  EXPECT_EQ(HealthStatus(address_), "NOT_SERVING");
  EXPECT_EQ(QueryInt(db_, "SELECT COUNT(*) FROM samples"), stored_at_lock);

  ASSERT_EQ(sqlite3_exec(locker, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(locker);
  EXPECT_TRUE(AwaitHealth("SERVING", 20)) << HealthStatus(address_) << "\n" << server_->err();
  FinishRun(run, reference.get(), "the lock cost samples");
  EXPECT_THAT(server_->err(), HasSubstr(absl::StrCat("health: NOT_SERVING: database ", db_)));
  EXPECT_THAT(server_->err(), HasSubstr("health: SERVING again"));
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM runs"), ElementsAre("1"))
      << "the refused submit stored a run";
  ExpectSucceededOnce(sweep);
}

// The database reaches its size limit (--db-max-size, as a lab quota or a
// full disk would stop it) mid-run: writes are refused with
// RESOURCE_EXHAUSTED naming the database, health turns NOT_SERVING, no
// more tasks are leased (an attempt could store nothing) and the run does
// not fail. Restarted without the limit (the quota raised), the server is
// SERVING, the run completes, and nothing that was acknowledged is lost or
// duplicated.
TEST_F(DurabilityTest, DatabaseFullIsNotServingAndLosesNothingOnceThereIsRoom) {
  const DiskSweep sweep;  // its samples and checkpoints need ~150 KiB
  auto reference = ReferenceInBackground(sweep.Spec());
  StartServer({"--db-max-size", "128K", "--drain-timeout", "3"});
  ChildProcess* w1 = StartWorker("w1");
  const std::string run = Submit(sweep);
  EXPECT_TRUE(AwaitHealth("NOT_SERVING", 60)) << HealthStatus(address_) << "\n"
                                              << server_->err() << w1->err();

  EXPECT_THAT(ExpectSubmitRefused().err, HasSubstr("database or disk is full"));
  const ProcessResult status = Cli({"status", run});
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_THAT(status.out, HasSubstr(absl::StrCat(run, ": RUNNING")))
      << "a full database must not fail the run";
  EXPECT_THAT(w1->err(), HasSubstr("the server refused a write (RESOURCE_EXHAUSTED: database "));
  StopServer();
  EXPECT_THAT(server_->err(), HasSubstr(absl::StrCat("health: NOT_SERVING: database ", db_)));
  EXPECT_THAT(server_->err(), HasSubstr("database or disk is full"));
  const int64_t stored = QueryInt(db_, "SELECT COUNT(*) FROM samples");
  EXPECT_GT(stored, 0);
  EXPECT_LT(stored, sweep.samples_per_point()) << "the limit came too late";

  StartServer();  // no limit now
  EXPECT_TRUE(AwaitHealth("SERVING", 20));
  FinishRun(run, reference.get(), "the full database cost samples");
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM runs"), ElementsAre("1"));
  ExpectSucceededOnce(sweep);
}

// The database's files made unwritable mid-run, even for root (chattr +i:
// as root, chmod does not stop writes): writes are refused with an error
// naming the database, health turns NOT_SERVING, nothing is leased and the
// run waits. Writable again, the server is SERVING within seconds and the
// run completes, bit-identical, nothing lost or duplicated.
TEST_F(DurabilityTest, DatabaseThatCannotBeWrittenIsNotServingUntilItCanBe) {
  const DiskSweep sweep;
  const auto [reference, w1, run] = StartAndSubmit(sweep);
  ASSERT_GE(WaitForCheckpoint(run), 20) << w1->err();
  // The database and its log; not the shared-memory index, which SQLite maps
  // into memory (a store to a mapped immutable page is a SIGBUS, not an error).
  if (!SetImmutable({db_, db_ + "-wal"}, true)) {
    GTEST_SKIP() << "chattr +i does not work here (it needs root and a file system with the "
                    "immutable attribute, such as ext4)";
  }
  EXPECT_TRUE(AwaitHealth("NOT_SERVING", 20)) << HealthStatus(address_) << "\n"
                                              << server_->err() << w1->err();
  ExpectSubmitRefused();
  const ProcessResult status = Cli({"status", run});
  EXPECT_THAT(status.out, HasSubstr(absl::StrCat(run, ": RUNNING"))) << status.err;

  ASSERT_TRUE(SetImmutable(immutable_, false));
  EXPECT_TRUE(AwaitHealth("SERVING", 20)) << HealthStatus(address_) << "\n" << server_->err();
  FinishRun(run, reference.get(), "the unwritable database cost samples");
  EXPECT_THAT(server_->err(), HasSubstr(absl::StrCat("health: NOT_SERVING: database ", db_)));
  EXPECT_THAT(server_->err(), HasSubstr("health: SERVING again"));
  EXPECT_THAT(Query(db_, "SELECT COUNT(*) FROM runs"), ElementsAre("1"));
  ExpectSucceededOnce(sweep);
}

}  // namespace
}  // namespace tapsim
