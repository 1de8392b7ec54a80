#include "worker/worker.h"

#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "gtest/gtest.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/queue_convert.h"
#include "sim/sweep/task_run.h"
#include "worker/testing/fake_worker_queue.h"
#include "worker/testing/test_util.h"
#include "worker/testing/worker_fixture.h"

// In the namespace of the test helpers (test_util.h, the fake, the fixture),
// which these tests use throughout.
namespace tapsim::worker::testing {
namespace {

using State = FakeWorkerQueue::State;

TEST(WorkerTest, CompletesBothTasksWithTheSamplesOfALocalRun) {
  const sim::SweepSpec spec = TinySpec();
  ASSERT_TRUE(sim::Validate(spec).ok());
  WorkerFixture f;
  WorkerOptions options = f.Options();
  options.slots = 2;
  options.checkpoint_interval = absl::ZeroDuration();  // one after every tap
  f.Start({LeaseFor(spec, 0), LeaseFor(spec, 1)}, options);
  ASSERT_TRUE(f.Await([](const State& s) { return s.completed.size() == 2; })) << f.log().All();

  const State state = f.Stop();
  int64_t samples = 0;
  for (int task = 0; task < 2; ++task) {
    SCOPED_TRACE(task);
    const Measured want = RunLocally(spec, task);
    ExpectSameBits(f.fake().Samples(TaskName(task)), want.samples);
    const v1::CompleteTaskRequest& done = state.completed.at(TaskName(task));
    ExpectSameBits(Vec(done.summaries()), want.summaries);
    EXPECT_EQ(done.attempt(), 1);
    EXPECT_EQ(done.taps_done(), sim::TapsPerTask(spec, task));
    samples += want.samples.size();
    // The point's summary and final packing came on the stream, once.
    const auto& points = state.points.at(TaskName(task));
    ASSERT_EQ(points.size(), 1u);
    ExpectSameBits(std::vector<v1::PointFinished>{points.at(task)}, {want.Finished(0)});
    EXPECT_FALSE(points.at(task).final_packing_xyz().empty());
    EXPECT_EQ(state.point_messages.at(TaskName(task)).at(task), 1);
  }
  EXPECT_EQ(state.checkpoints.size(), 2u);
  EXPECT_TRUE(state.checkpoints_ordered);  // each after the samples of its taps
  EXPECT_TRUE(state.checkpoints_after_points);
  EXPECT_EQ(state.duplicates, 0);
  EXPECT_EQ(state.wrong_secrets, 0);  // every write carried its lease's secret
  EXPECT_TRUE(state.ids_increasing);
  EXPECT_TRUE(state.failed.empty());
  const Worker::Stats stats = f.worker().stats();
  EXPECT_EQ(stats.tasks_completed, 2);
  EXPECT_EQ(stats.leases, 2);
  EXPECT_EQ(stats.samples_sent, samples);  // every batch was acked
  EXPECT_EQ(f.log().Count("runs/1/tasks/1 attempt 1: done"), 1) << f.log().All();
  EXPECT_EQ(f.log().Count("fake-secret-"), 0) << f.log().All();  // never logged
}

TEST(WorkerTest, ResumesFromACheckpointBitIdentically) {
  const sim::SweepSpec spec = TinySpec(sim::Protocol::kAnnealing);  // one task, both points
  const Measured want = RunLocally(spec, 0);
  // An earlier attempt stopped after 9 of 14 taps: point 0 finished, point 1 begun.
  Measured before;
  absl::StatusOr<sim::TaskRun> run = sim::TaskRun::Start(spec, 0);
  ASSERT_TRUE(run.ok());
  while (run->taps_done() < 9) ASSERT_TRUE(run->Step(before.Sink()).ok());
  ASSERT_EQ(before.summaries.size(), 1u);
  v1::TaskCheckpointState state;
  state.set_run_state(run->Checkpoint());
  *state.add_summaries() = before.summaries[0];
  v1::Lease lease = LeaseFor(spec, 0);
  lease.mutable_checkpoint()->set_task(TaskName(0));
  lease.mutable_checkpoint()->set_attempt(1);
  lease.mutable_checkpoint()->set_taps_done(9);
  lease.mutable_checkpoint()->set_state(state.SerializeAsString());

  WorkerFixture f;
  f.fake().SetAttempts(TaskName(0), 1);
  f.fake().StoreSamples(TaskName(0), before.samples);
  f.fake().StorePoint(TaskName(0), before.Finished(0));  // the earlier attempt sent point 0
  f.Start({lease});
  ASSERT_TRUE(f.Await([](const State& s) { return s.completed.size() == 1; })) << f.log().All();
  const v1::CompleteTaskRequest done = f.fake().Snapshot().completed.at(TaskName(0));
  EXPECT_EQ(done.attempt(), 2);
  EXPECT_EQ(done.taps_done(), 14);
  ExpectSameBits(f.fake().Samples(TaskName(0)), want.samples);
  ExpectSameBits(Vec(done.summaries()), want.summaries);
  EXPECT_EQ(f.log().Count("resumed at tap 9 of 14"), 1) << f.log().All();
  // The checkpoint carried point 0's summary but not its packing; the resumed
  // attempt sent only point 1, whose packing is the uninterrupted run's.
  const State after = f.fake().Snapshot();
  const auto& sent = after.point_messages.at(TaskName(0));
  EXPECT_EQ(sent.count(0), 0u);
  EXPECT_EQ(sent.at(1), 1);
  ExpectSameBits(std::vector<v1::PointFinished>{after.points.at(TaskName(0)).at(1)},
                 {want.Finished(1)});
  EXPECT_TRUE(after.checkpoints_after_points);
}

// Under annealing one task walks every point: each point's summary and
// packing go up as the point ends, ahead of the checkpoints after it, which
// therefore never need the packing.
TEST(WorkerTest, AnnealingSendsEachFinishedPointBeforeTheCheckpointsAfterIt) {
  const sim::SweepSpec spec = TinySpec(sim::Protocol::kAnnealing);
  const Measured want = RunLocally(spec, 0);
  WorkerFixture f;
  WorkerOptions options = f.Options();
  options.checkpoint_interval = absl::ZeroDuration();  // one after every tap
  f.Start({LeaseFor(spec, 0)}, options);
  ASSERT_TRUE(f.Await([](const State& s) { return s.completed.size() == 1; })) << f.log().All();
  const State state = f.Stop();
  const auto& points = state.points.at(TaskName(0));
  ASSERT_EQ(points.size(), 2u);
  ExpectSameBits(std::vector<v1::PointFinished>{points.at(0), points.at(1)},
                 {want.Finished(0), want.Finished(1)});
  EXPECT_NE(points.at(0).final_packing_xyz(), points.at(1).final_packing_xyz());
  EXPECT_TRUE(state.checkpoints_after_points);
  // The last checkpoint (tap 13) holds point 0's summary, without a packing.
  v1::TaskCheckpointState saved;
  ASSERT_TRUE(saved.ParseFromString(state.checkpoints.at(TaskName(0)).state()));
  ExpectSameBits(Vec(saved.summaries()), {want.summaries[0]});
  EXPECT_EQ(state.checkpoints.at(TaskName(0)).state().find(want.packings[0].substr(0, 40)),
            std::string::npos);
}

TEST(WorkerTest, ACorruptCheckpointStartsFromScratch) {
  const sim::SweepSpec spec = TinySpec();
  v1::Lease lease = LeaseFor(spec, 1);
  lease.mutable_checkpoint()->set_taps_done(3);
  lease.mutable_checkpoint()->set_state("not a checkpoint");
  WorkerFixture f;
  f.Start({lease});
  ASSERT_TRUE(f.Await([](const State& s) { return s.completed.size() == 1; })) << f.log().All();
  ExpectSameBits(f.fake().Samples(TaskName(1)), RunLocally(spec, 1).samples);
  EXPECT_EQ(f.log().Count("checkpoint unusable"), 1) << f.log().All();
}

TEST(WorkerTest, ABadSpecFailsPermanently) {
  sim::SweepSpec spec = TinySpec();
  v1::Lease lease = LeaseFor(spec, 0);
  lease.mutable_spec()->set_particles(0);
  WorkerFixture f;
  f.Start({lease});
  ASSERT_TRUE(f.Await([](const State& s) { return s.failed.size() == 1; })) << f.log().All();
  const v1::FailTaskRequest failed = f.fake().Snapshot().failed[0];
  EXPECT_EQ(failed.kind(), v1::FailTaskRequest::PERMANENT);
  EXPECT_TRUE(absl::StrContains(failed.error(), "particles")) << failed.error();
  EXPECT_EQ(f.fake().Snapshot().streams, 0);
  f.Stop();
  EXPECT_EQ(f.worker().stats().tasks_failed, 1);
}

}  // namespace
}  // namespace tapsim::worker::testing
