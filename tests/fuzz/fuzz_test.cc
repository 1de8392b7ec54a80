// Bounded fuzzing of what tapsim reads from outside (issue 15): the spec JSON
// mapping (REST bodies, `tapsim submit --spec`), checkpoint decoding (bytes a
// worker sends), packing files (`tapsim arches`) and the stored arch size
// column. Each target takes mutated variants of a corpus in
// tests/fuzz/corpus/ (checkpoints are made here from small runs) and checks
// that every input is either refused with INVALID_ARGUMENT / DATA_LOSS or
// accepted into a value that holds the parser's invariants and round-trips.
// Deterministic for a given iteration count; TAPSIM_FUZZ_ITERATIONS and
// TAPSIM_FUZZ_SECONDS lengthen (or cut) a run.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/packing_file.h"
#include "google/protobuf/util/field_comparator.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"
#include "sim/analysis/arches.h"
#include "sim/analysis/overlaps.h"
#include "sim/analysis/supports.h"
#include "sim/sweep/spec_hash.h"
#include "sim/sweep/sweep_spec.h"
#include "sim/sweep/task_run.h"
#include "sim/testing/small_specs.h"
#include "tests/fuzz/mutator.h"
#include "wire/json.h"
#include "wire/spec_convert.h"

namespace tapsim::fuzz {
namespace {

namespace pb = tapsim::v1;

std::string CorpusDir(const char* target) { return std::string(TAPSIM_FUZZ_CORPUS) + "/" + target; }

void Report(const char* target, int inputs, int accepted) {
  std::printf("%s: %d inputs, %d accepted\n", target, inputs, accepted);
}

bool SameMessage(const google::protobuf::Message& a, const google::protobuf::Message& b) {
  google::protobuf::util::DefaultFieldComparator numbers;
  numbers.set_treat_nan_as_equal(true);
  google::protobuf::util::MessageDifferencer diff;
  diff.set_field_comparator(&numbers);
  return diff.Compare(a, b);
}

TEST(FuzzTest, SpecJson) {
  Mutator m(ReadCorpus(CorpusDir("spec_json")), 1);
  const Budget budget(20000, 20);
  int inputs = 0, parsed = 0, valid = 0;
  for (; inputs < budget.iterations && !budget.Expired(); ++inputs) {
    const std::string in = m.Next();
    absl::StatusOr<pb::SweepSpec> proto = wire::SpecFromJson(in);
    if (!proto.ok()) {
      ASSERT_EQ(proto.status().code(), absl::StatusCode::kInvalidArgument) << proto.status();
      continue;
    }
    ++parsed;
    absl::StatusOr<pb::SweepSpec> again = wire::SpecFromJson(wire::SpecToJson(*proto));
    ASSERT_TRUE(again.ok()) << again.status() << "\nfrom: " << wire::SpecToJson(*proto);
    ASSERT_TRUE(SameMessage(*proto, *again)) << wire::SpecToJson(*proto);
    absl::StatusOr<wire::SubmittedSpec> spec = wire::SubmittedFromProto(*proto);
    if (!spec.ok()) {
      ASSERT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument) << spec.status();
      continue;
    }
    ++valid;
    ASSERT_TRUE(sim::Validate(spec->spec).ok());
    absl::StatusOr<sim::SweepSpec> back = wire::FromProto(wire::ToProto(spec->spec));
    ASSERT_TRUE(back.ok()) << back.status();
    ASSERT_EQ(sim::SpecHash(*back), sim::SpecHash(spec->spec));
  }
  Report("spec json", inputs, valid);
  // The fuzzer must reach past the JSON layer, or it tests nothing below it.
  EXPECT_GT(parsed, inputs / 50);
  EXPECT_GT(valid, 0);
}

// What `tapsim arches` does with a file, short of printing: parse, build the
// bed, refuse deep overlaps, then find supports and arches.
TEST(FuzzTest, PackingFiles) {
  Mutator m(ReadCorpus(CorpusDir("packing")), 2);
  const Budget budget(100000, 20);
  int inputs = 0, parsed = 0, analysed = 0;
  for (; inputs < budget.iterations && !budget.Expired(); ++inputs) {
    const std::string in = m.Next();
    absl::StatusOr<client::Packing> p = client::ParsePacking(in, "fuzz");
    if (!p.ok()) {
      ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << p.status();
      continue;
    }
    ++parsed;
    const size_t n = p->pos.size();
    ASSERT_GT(n, 0u);
    ASSERT_EQ(p->radius.size(), n);
    ASSERT_EQ(p->line.size(), n);
    for (size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(std::isfinite(p->pos[i].x()) && std::isfinite(p->pos[i].y()) &&
                  std::isfinite(p->pos[i].z()));
      ASSERT_TRUE(std::isfinite(p->radius[i]) && p->radius[i] > 0);
      ASSERT_GE(p->line[i], 1);
      if (i > 0) {
        ASSERT_GT(p->line[i], p->line[i - 1]);
      }
      if (p->dim == 2) {
        ASSERT_EQ(p->pos[i].y(), 0);
      }
    }
    if (p->supports) {
      ASSERT_EQ(p->supports->size(), n);
    }
    absl::StatusOr<sim::Bed> bed = client::MakeBed(*p, {});
    if (!bed.ok()) {
      ASSERT_EQ(bed.status().code(), absl::StatusCode::kInvalidArgument) << bed.status();
      continue;
    }
    if (sim::FirstBadCoordinate(*bed) >= 0) continue;
    absl::StatusOr<std::optional<sim::Overlap>> deep = sim::FindDeepOverlap(*bed, 0.05);
    if (!deep.ok()) {
      ASSERT_EQ(deep.status().code(), absl::StatusCode::kResourceExhausted) << deep.status();
      continue;
    }
    if (deep->has_value()) continue;
    absl::StatusOr<sim::Supports> supports = sim::GeometricSupports(*bed);
    if (!supports.ok()) continue;
    const sim::ArchStats arches = sim::FindArches(*supports);
    ASSERT_GE(arches.arches, 0);
    ASSERT_LE(arches.particles_in_arches, static_cast<int64_t>(n));
    ++analysed;
  }
  Report("packing files", inputs, analysed);
  EXPECT_GT(parsed, inputs / 50);
  EXPECT_GT(analysed, 0);
}

// A version-2 checkpoint is a version-3 one without its checksum (which any
// sender can compute anyway): the mutations reach the decoding behind it.
std::string WithoutChecksum(std::string v3) {
  v3.resize(v3.size() - 8);
  v3[4] = 2;  // the version word, little-endian, after the tag
  return v3;
}

struct ModelCase {
  const char* name;
  sim::SweepSpec spec;
};

std::vector<ModelCase> Models() {
  using sim::Boundary;
  using sim::ModelKind;
  sim::SweepSpec a = sim::SmallSweep(ModelKind::kA, {3, 3, 3, Boundary::kPeriodic}, 12, {0.5, 2},
                                     {.equilibrate = 1, .average = 2, .every = 1}, 3);
  sim::SweepSpec b = sim::SmallSweep(ModelKind::kB, {2, 5, 0, Boundary::kWalls}, 15, {0.5, 2},
                                     {.equilibrate = 1, .average = 2, .every = 1}, 4);
  sim::SweepSpec c = sim::SmallSweep(ModelKind::kC, {2, 5, 0, Boundary::kWalls}, 15, {0.5, 2},
                                     {.equilibrate = 1, .average = 2, .every = 1}, 5);
  sim::SweepSpec d = sim::SmallSweep(ModelKind::kD, {2, 5, 0, Boundary::kSoftWalls}, 10, {2, 4},
                                     {.equilibrate = 1, .average = 2, .every = 1}, 6);
  d.intensity_kind = sim::IntensityKind::kGamma;
  return {{"A", a}, {"B", b}, {"C", c}, {"D", d}};
}

TEST(FuzzTest, Checkpoints) {
  int total_inputs = 0, total_resumed = 0;
  uint64_t seed = 3;
  for (const ModelCase& mc : Models()) {
    ASSERT_TRUE(sim::Validate(mc.spec).ok()) << mc.name << ": " << sim::Validate(mc.spec);
    absl::StatusOr<sim::TaskRun> run = sim::TaskRun::Start(mc.spec, 0);
    ASSERT_TRUE(run.ok()) << mc.name << ": " << run.status();
    std::vector<std::string> corpus = {run->Checkpoint()};
    for (int tap = 0; tap < 2; ++tap) {
      ASSERT_TRUE(run->Step({}).ok());
      corpus.push_back(run->Checkpoint());
    }
    for (int k = 0, size = static_cast<int>(corpus.size()); k < size; ++k)
      corpus.push_back(WithoutChecksum(corpus[k]));
    for (const std::string& c : corpus) {
      ASSERT_TRUE(sim::TaskRun::Resume(mc.spec, 0, c).ok()) << mc.name << ": the corpus resumes";
    }
    Mutator m(corpus, seed++);
    const Budget budget(10000, 10);
    int inputs = 0, resumed = 0;
    for (; inputs < budget.iterations && !budget.Expired(); ++inputs) {
      const std::string in = m.Next();
      absl::StatusOr<sim::TaskRun> back = sim::TaskRun::Resume(mc.spec, 0, in);
      if (!back.ok()) {
        const absl::StatusCode code = back.status().code();
        ASSERT_TRUE(code == absl::StatusCode::kDataLoss ||
                    code == absl::StatusCode::kInvalidArgument)
            << mc.name << ": " << back.status();
        continue;
      }
      ++resumed;
      // What resumed saves again, and that resumes to the same bytes.
      const std::string saved = back->Checkpoint();
      absl::StatusOr<sim::TaskRun> again = sim::TaskRun::Resume(mc.spec, 0, saved);
      ASSERT_TRUE(again.ok()) << mc.name << ": " << again.status();
      ASSERT_EQ(again->Checkpoint(), saved) << mc.name;
    }
    Report(mc.name, inputs, resumed);
    total_inputs += inputs;
    total_resumed += resumed;
  }
  EXPECT_GT(total_resumed, 0);
  EXPECT_GT(total_inputs, 0);
}

}  // namespace
}  // namespace tapsim::fuzz
