#include "sim/sweep/task_run.h"

#include <cmath>
#include <vector>

#include "absl/strings/match.h"
#include "gtest/gtest.h"
#include "sim/analysis/packing_xyz.h"
#include "sim/testing/small_specs.h"

namespace tapsim::sim {
namespace {

SweepSpec Small(Protocol protocol, int dim) {
  SweepSpec s = SmallSweep(
      ModelKind::kC,
      dim == 2 ? Container{2, 5, 0, Boundary::kWalls} : Container{3, 3.5, 3.5, Boundary::kPeriodic},
      30, {0.5, 1.5}, {.equilibrate = 2, .average = 4, .every = 2}, 77);
  s.protocol = protocol;
  return s;
}

struct Collected {
  std::vector<Sample> samples;
  std::vector<PointSummary> summaries;
  SweepSink sink() {
    return {[this](const Sample& s) { samples.push_back(s); },
            [this](const PointSummary& p) { summaries.push_back(p); }};
  }
};

void ExpectSameBits(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].point, b[i].point);
    EXPECT_EQ(a[i].tap, b[i].tap);
    EXPECT_EQ(a[i].phi, b[i].phi);
    EXPECT_EQ(a[i].phi_half, b[i].phi_half);
    EXPECT_EQ(a[i].bed_height, b[i].bed_height);
    EXPECT_EQ(a[i].cm_height, b[i].cm_height);
    EXPECT_EQ(a[i].deposition_sweeps, b[i].deposition_sweeps);
  }
}

TEST(TaskRunTest, EmitsTheMeasuredTapsAndOneSummaryPerPoint) {
  const SweepSpec spec = Small(Protocol::kAnnealing, 2);
  Collected got;
  ASSERT_TRUE(RunTask(spec, 0, got.sink()).ok());
  ASSERT_EQ(got.samples.size(), 4u);
  EXPECT_EQ(got.samples[0].tap, 4);  // equilibrate 2, then every 2nd of 4
  EXPECT_EQ(got.samples[1].tap, 6);
  EXPECT_EQ(got.samples[2].point, 1);
  ASSERT_EQ(got.summaries.size(), 2u);
  EXPECT_EQ(got.summaries[1].samples, 2);
  EXPECT_EQ(got.summaries[1].epsilon.mean, 1.5);
  EXPECT_EQ(got.summaries[1].epsilon.err, 0.0);
  EXPECT_TRUE(std::isnan(got.summaries[0].arches.mean));  // model C: no arches
  for (const Sample& s : got.samples) {
    EXPECT_GT(s.phi, 0.4);
    EXPECT_LT(s.phi, 0.9069);
    EXPECT_TRUE(std::isnan(s.arches));
  }
}

TEST(TaskRunTest, SameSpecSameSeedBitIdentical) {
  for (int dim : {2, 3}) {
    const SweepSpec spec = Small(Protocol::kIndependent, dim);
    Collected a, b;
    ASSERT_TRUE(RunTask(spec, 1, a.sink()).ok());
    ASSERT_TRUE(RunTask(spec, 1, b.sink()).ok());
    ExpectSameBits(a.samples, b.samples);
    SweepSpec other = spec;
    other.seed = 78;
    Collected c;
    ASSERT_TRUE(RunTask(other, 1, c.sink()).ok());
    EXPECT_NE(a.samples[0].phi, c.samples[0].phi);
  }
}

TEST(TaskRunTest, ResumedFromCheckpointContinuesBitIdentically) {
  for (int dim : {2, 3}) {
    const SweepSpec spec = Small(Protocol::kAnnealing, dim);
    Collected whole;
    ASSERT_TRUE(RunTask(spec, 0, whole.sink()).ok());
    for (int k : {0, 1, 3, 5, 6, 9}) {
      Collected part;
      auto run = TaskRun::Start(spec, 0);
      ASSERT_TRUE(run.ok());
      for (int i = 0; i < k; ++i) ASSERT_TRUE(run->Step(part.sink()).ok());
      const std::string bytes = run->Checkpoint();
      auto resumed = TaskRun::Resume(spec, 0, bytes);
      ASSERT_TRUE(resumed.ok()) << resumed.status();
      EXPECT_EQ(resumed->taps_done(), k);
      EXPECT_EQ(resumed->Checkpoint(), bytes);
      while (!resumed->done()) ASSERT_TRUE(resumed->Step(part.sink()).ok());
      ExpectSameBits(whole.samples, part.samples);
      ASSERT_EQ(part.summaries.size(), 2u);
      EXPECT_EQ(part.summaries[1].phi.mean, whole.summaries[1].phi.mean);
      EXPECT_EQ(part.summaries[1].final_packing, whole.summaries[1].final_packing);
    }
  }
}

// The packing is the bed as the model holds it when the point's last tap
// ends; its comment says which point, intensity, model and taps.
TEST(TaskRunTest, EachSummaryCarriesTheFinalPackingOfItsPoint) {
  const SweepSpec spec = Small(Protocol::kAnnealing, 2);
  auto run = TaskRun::Start(spec, 0);
  ASSERT_TRUE(run.ok());
  std::vector<std::string> beds;
  Collected got;
  SweepSink sink = got.sink();
  sink.on_summary = [&](const PointSummary& p) {
    got.summaries.push_back(p);
    beds.push_back(FormatExtendedXyz(run->model().bed(), run->model().supports(), ""));
  };
  while (!run->done()) ASSERT_TRUE(run->Step(sink).ok());
  ASSERT_EQ(got.summaries.size(), 2u);
  const std::string& first = got.summaries[0].final_packing;
  EXPECT_TRUE(absl::StartsWith(first, "30\n")) << first.substr(0, 200);
  EXPECT_TRUE(absl::StrContains(first, " point=0 model=C epsilon=0.5 expansion=1.25 taps=6 "
                                       "task_tap=6 seed=77 units=diameter\n"))
      << first.substr(0, 300);
  EXPECT_TRUE(absl::StrContains(got.summaries[1].final_packing,
                                " point=1 model=C epsilon=1.5 expansion=3.25 taps=6 task_tap=12 "))
      << got.summaries[1].final_packing.substr(0, 300);
  for (int p = 0; p < 2; ++p) {
    // The particle lines (after the comment) are those of the bed then.
    const std::string& text = got.summaries[p].final_packing;
    const std::string& bed = beds[p];
    const size_t a = text.find('\n', text.find('\n') + 1), b = bed.find('\n', bed.find('\n') + 1);
    EXPECT_EQ(text.substr(a), bed.substr(b)) << "point " << p;
  }
  EXPECT_NE(got.summaries[0].final_packing, got.summaries[1].final_packing);
}

TEST(TaskRunTest, CorruptCheckpointIsRefused) {
  const SweepSpec spec = Small(Protocol::kAnnealing, 2);
  auto run = TaskRun::Start(spec, 0);
  ASSERT_TRUE(run.ok());
  std::string bytes = run->Checkpoint();
  EXPECT_FALSE(TaskRun::Resume(spec, 0, bytes.substr(0, bytes.size() / 2)).ok());
  EXPECT_FALSE(TaskRun::Resume(spec, 0, "garbage").ok());
}

// Any single flipped bit after the header is caught by the checksum: the tap
// counter, a stored sample, a particle's position, the checksum itself.
TEST(TaskRunTest, AFlippedBitAnywhereIsRefusedAsDataLoss) {
  const SweepSpec spec = Small(Protocol::kAnnealing, 2);
  auto run = TaskRun::Start(spec, 0);
  ASSERT_TRUE(run.ok());
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(run->Step({}).ok());  // samples in the checkpoint
  const std::string bytes = run->Checkpoint();
  ASSERT_TRUE(TaskRun::Resume(spec, 0, bytes).ok());
  for (size_t at = 8; at < bytes.size(); at += 7) {
    for (int bit : {0, 7}) {
      std::string bad = bytes;
      bad[at] = static_cast<char>(bad[at] ^ (1 << bit));
      const absl::Status st = TaskRun::Resume(spec, 0, bad).status();
      ASSERT_EQ(st.code(), absl::StatusCode::kDataLoss) << "byte " << at << " bit " << bit;
    }
  }
}

TEST(TaskRunTest, CancellationStopsTheTask) {
  const SweepSpec spec = Small(Protocol::kAnnealing, 2);
  int taps = 0;
  const absl::Status st = RunTask(
      spec, 0, {}, [&](const TaskRun&) { ++taps; }, [&] { return taps >= 3; });
  EXPECT_EQ(st.code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(taps, 3);
}

}  // namespace
}  // namespace tapsim::sim
