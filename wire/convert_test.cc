#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/queue_convert.h"
#include "wire/json.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"
#include "proto/tapsim/v1/tapsim.pb.h"
#include "sim/sweep/presets.h"
#include "sim/sweep/spec_hash.h"
#include "sim/testing/small_specs.h"

namespace tapsim::wire {
namespace {

namespace pb = ::tapsim::v1;
using ::google::protobuf::util::MessageDifferencer;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void ExpectSameSpec(const sim::SweepSpec& a, const sim::SweepSpec& b) {
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.container.dim, b.container.dim);
  EXPECT_EQ(a.container.width, b.container.width);
  EXPECT_EQ(a.container.depth, b.container.depth);
  EXPECT_EQ(a.container.boundary, b.container.boundary);
  EXPECT_EQ(a.particles, b.particles);
  EXPECT_EQ(a.intensity_kind, b.intensity_kind);
  EXPECT_EQ(a.intensities, b.intensities);
  EXPECT_EQ(a.equilibrate, b.equilibrate);
  EXPECT_EQ(a.average, b.average);
  EXPECT_EQ(a.every, b.every);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.protocol, b.protocol);
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(a.preset, b.preset);
}

// The same spec as sim/sweep/spec_hash_test.cc's.
sim::SweepSpec Small() { return sim::PinnedSmallSpec(); }

sim::SweepSpec ThreeDAnnealing() {
  sim::SweepSpec s;
  s.model = sim::ModelKind::kC;
  s.container = sim::Container{3, 7.25, 6.0000000000000009, sim::Boundary::kPeriodic};
  s.particles = 864;
  s.intensity_kind = sim::IntensityKind::kExpansion;
  s.intensities = {1.01, 1.1, 1.0 / 3.0 + 1, 9};
  s.equilibrate = 0;
  s.average = 700;
  s.every = 7;
  s.seed = std::numeric_limits<uint64_t>::max();  // beyond a JSON double's integers
  s.protocol = sim::Protocol::kAnnealing;
  s.params = {{"window", 50}, {"threshold", 1e-3}, {"max_sweeps", 2e6}};
  s.preset = "paper-C3";
  return s;
}

sim::SweepSpec ModelD() {
  sim::SweepSpec s;
  s.model = sim::ModelKind::kD;
  s.container = sim::Container{2, 12.39, 0, sim::Boundary::kSoftWalls};
  s.particles = 512;
  s.intensity_kind = sim::IntensityKind::kGamma;
  s.intensities = {2, 4.5, 16};
  s.equilibrate = 10;
  s.average = 20;
  s.every = 1;
  s.seed = 0;
  return s;
}

sim::SweepSpec RoundTrip(const sim::SweepSpec& spec) {
  absl::StatusOr<sim::SweepSpec> back = FromProto(ToProto(spec));
  EXPECT_TRUE(back.ok()) << back.status();
  return back.ok() ? *back : sim::SweepSpec{};
}

std::string ErrorOf(const pb::SweepSpec& proto) {
  absl::StatusOr<sim::SweepSpec> spec = FromProto(proto);
  if (spec.ok()) return "OK";
  EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(spec.status().message());
}

std::string JsonErrorOf(absl::string_view json) {
  absl::StatusOr<pb::SweepSpec> proto = SpecFromJson(json);
  if (proto.ok()) return "OK";
  EXPECT_EQ(proto.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(proto.status().message());
}

// --- Specs ---

TEST(ProtoConvertTest, PresetsRoundTrip) {
  for (const std::string& name : sim::PresetNames()) {
    SCOPED_TRACE(name);
    absl::StatusOr<sim::SweepSpec> spec = sim::Preset(name);
    ASSERT_TRUE(spec.ok()) << spec.status();
    ExpectSameSpec(RoundTrip(*spec), *spec);
  }
}

TEST(ProtoConvertTest, HandMadeSpecsRoundTrip) {
  for (const sim::SweepSpec& spec : {Small(), ThreeDAnnealing(), ModelD()}) {
    ExpectSameSpec(RoundTrip(spec), spec);
    EXPECT_EQ(sim::SpecHash(RoundTrip(spec)), sim::SpecHash(spec));
  }
}

TEST(ProtoConvertTest, ToProtoSetsEveryEnum) {
  const pb::SweepSpec proto = ToProto(ThreeDAnnealing());
  EXPECT_EQ(proto.model(), pb::SweepSpec::C);
  EXPECT_EQ(proto.boundary(), pb::SweepSpec::PERIODIC);
  EXPECT_EQ(proto.intensity_kind(), pb::SweepSpec::EXPANSION);
  EXPECT_EQ(proto.protocol(), pb::SweepSpec::ANNEALING);
  EXPECT_EQ(ToProto(ModelD()).boundary(), pb::SweepSpec::SOFT_WALLS);
  EXPECT_EQ(ToProto(ModelD()).intensity_kind(), pb::SweepSpec::GAMMA);
  EXPECT_EQ(ToProto(Small()).protocol(), pb::SweepSpec::INDEPENDENT);
}

TEST(ProtoConvertTest, UnspecifiedEnumsAreRefusedByName) {
  pb::SweepSpec proto = ToProto(Small());
  proto.clear_model();
  EXPECT_THAT(ErrorOf(proto), AllOf(HasSubstr("model: must be set"), HasSubstr("A, B, C, D")));
  proto = ToProto(Small());
  proto.clear_boundary();
  EXPECT_THAT(ErrorOf(proto), AllOf(HasSubstr("boundary: must be set"), HasSubstr("WALLS")));
  proto = ToProto(Small());
  proto.clear_intensity_kind();
  EXPECT_THAT(ErrorOf(proto), AllOf(HasSubstr("intensity_kind: must be set"), HasSubstr("GAMMA")));
  proto = ToProto(Small());
  proto.clear_protocol();
  EXPECT_THAT(ErrorOf(proto), AllOf(HasSubstr("protocol: must be set"), HasSubstr("ANNEALING")));
}

TEST(ProtoConvertTest, UnknownEnumNumbersAreRefused) {
  // Binary proto3 keeps enum numbers this build does not know.
  pb::SweepSpec proto = ToProto(Small());
  proto.set_model(static_cast<pb::SweepSpec::Model>(17));
  EXPECT_THAT(ErrorOf(proto), HasSubstr("model: unknown value 17"));
}

TEST(ProtoConvertTest, ValidationErrorsNameTheFieldAndRange) {
  pb::SweepSpec proto = ToProto(Small());
  proto.set_particles(0);
  EXPECT_THAT(ErrorOf(proto), HasSubstr("particles: must be between 1 and 1000000, got 0"));
  proto = ToProto(Small());
  proto.set_dim(0);  // a field left out is zero, and refused as such
  EXPECT_THAT(ErrorOf(proto), HasSubstr("dim: must be 2 or 3, got 0"));
  proto = ToProto(Small());
  (*proto.mutable_params())["step_xy"] = 7;
  EXPECT_THAT(ErrorOf(proto), HasSubstr("param step_xy: must be in [1e-06, 0.5], got 7"));
  proto = ToProto(Small());
  (*proto.mutable_params())["stepxy"] = 0.1;
  EXPECT_THAT(ErrorOf(proto), HasSubstr("no parameter 'stepxy'"));
  proto = ToProto(Small());
  proto.clear_intensities();
  EXPECT_THAT(ErrorOf(proto), HasSubstr("intensities: give at least one"));
}

TEST(ProtoConvertTest, LabelAndTagsPassBesideTheSpec) {
  pb::SweepSpec proto = ToProto(Small());
  proto.set_label("first try, 30 disks");
  proto.add_tags("calibration");
  proto.add_tags("c2");
  absl::StatusOr<SubmittedSpec> submitted = SubmittedFromProto(proto);
  ASSERT_TRUE(submitted.ok()) << submitted.status();
  EXPECT_EQ(submitted->label, "first try, 30 disks");
  EXPECT_THAT(submitted->tags, testing::ElementsAre("calibration", "c2"));
  ExpectSameSpec(submitted->spec, Small());
  EXPECT_TRUE(MessageDifferencer::Equals(ToProto(*submitted), proto));
}

TEST(ProtoConvertTest, BadTagsAndLabelsAreRefused) {
  pb::SweepSpec proto = ToProto(Small());
  proto.add_tags("two words");
  EXPECT_THAT(SubmittedFromProto(proto).status().message(), HasSubstr("tags: 'two words'"));
  proto = ToProto(Small());
  proto.add_tags("");
  EXPECT_THAT(SubmittedFromProto(proto).status().message(), HasSubstr("tags:"));
  proto = ToProto(Small());
  proto.set_label(std::string(kMaxLabelLength + 1, 'x'));
  EXPECT_THAT(SubmittedFromProto(proto).status().message(), HasSubstr("label: must be at most"));
}

// Issue 15: text from a client must be printable UTF-8; a stored spec read
// back with SubmittedFromProto stays readable whatever it holds.
TEST(ProtoConvertTest, ClientTextMustBePrintableUtf8) {
  const std::string osc52 = "x\x1b]52;c;SGVsbG8=\x07";
  const std::string cut = std::string(255, 'a') + "\xc3";  // an e-acute cut in two
  struct Case {
    std::string label, tag, preset, field;
  };
  for (const Case& c : {Case{osc52, "", "", "label: control character U+001B"},
                        Case{cut, "", "", "label: not valid UTF-8 (byte 255)"},
                        Case{"\xff", "", "", "label: not valid UTF-8"},
                        Case{"", "t\x07", "", "tags: control character U+0007"},
                        Case{"", "", "paper-A\x1b[2J", "preset: control character"},
                        Case{"", "", std::string(kMaxPresetLength + 1, 'p'), "preset: at most"}}) {
    SCOPED_TRACE(c.field);
    pb::SweepSpec proto = ToProto(Small());
    proto.set_label(c.label);
    if (!c.tag.empty()) proto.add_tags(c.tag);
    proto.set_preset(c.preset);
    const absl::Status st = SubmittedFromClient(proto).status();
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(st.message()), HasSubstr(c.field));
    EXPECT_TRUE(SubmittedFromProto(proto).ok());
  }
  pb::SweepSpec fine = ToProto(Small());
  fine.set_label("\xce\xb5 = 0.5, r\xc3\xa9sum\xc3\xa9");
  fine.add_tags("\xce\xb5-scan");
  fine.set_preset("paper-C2");
  EXPECT_TRUE(SubmittedFromClient(fine).ok()) << SubmittedFromClient(fine).status();
}

// --- Hash through the proto face ---

TEST(ProtoConvertTest, HashIgnoresLabelTagsAndPreset) {
  pb::SweepSpec plain = ToProto(Small());
  pb::SweepSpec dressed = plain;
  dressed.set_label("anything");
  dressed.add_tags("x");
  dressed.set_preset("paper-C2");
  EXPECT_EQ(sim::SpecHash(*FromProto(plain)), sim::SpecHash(*FromProto(dressed)));
}

// The golden value is the one pinned in sim/sweep/spec_hash_test.cc.
constexpr char kSmallJson[] = R"({
  "model": "C", "dim": 2, "particles": 30, "width": 6.5, "boundary": "WALLS",
  "intensityKind": "EPSILON", "intensities": [0.1, 0.5, 2],
  "equilibrate": 2, "average": 4, "every": 2, "seed": "42",
  "protocol": "INDEPENDENT", "params": {"step_xy": 0.02}, "label": "golden"
})";
constexpr char kGoldenHash[] = "f159534b0c30be05015888663b6d4e5b4ec18c1a67d99bbf4e5f6dd73553e287";

TEST(ProtoConvertTest, GoldenHashFromJson) {
  absl::StatusOr<pb::SweepSpec> proto = SpecFromJson(kSmallJson);
  ASSERT_TRUE(proto.ok()) << proto.status();
  absl::StatusOr<sim::SweepSpec> spec = FromProto(*proto);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(sim::SpecHash(*spec), kGoldenHash);
}

TEST(ProtoConvertTest, HashIgnoresFieldOrderAndDefaultsGivenExplicitly) {
  // Fields and params in another order, snake_case names, seed as a number,
  // and two model C parameters given at their defaults.
  constexpr char kShuffled[] = R"({
    "params": {"window": 3000, "step_xy": 0.02, "threshold": 0.003},
    "seed": 42, "every": 2, "average": 4, "equilibrate": 2,
    "intensities": [0.1, 0.5, 2], "intensity_kind": "EPSILON", "protocol": "INDEPENDENT",
    "boundary": "WALLS", "width": 6.5, "particles": 30, "dim": 2, "model": "C",
    "tags": ["other"]
  })";
  absl::StatusOr<pb::SweepSpec> proto = SpecFromJson(kShuffled);
  ASSERT_TRUE(proto.ok()) << proto.status();
  absl::StatusOr<sim::SweepSpec> spec = FromProto(*proto);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(sim::SpecHash(*spec), kGoldenHash);
}

TEST(ProtoConvertTest, HashChangesWithSeedOrParam) {
  pb::SweepSpec proto = *SpecFromJson(kSmallJson);
  const std::string base = sim::SpecHash(*FromProto(proto));
  pb::SweepSpec other_seed = proto;
  other_seed.set_seed(43);
  EXPECT_NE(sim::SpecHash(*FromProto(other_seed)), base);
  pb::SweepSpec other_param = proto;
  (*other_param.mutable_params())["step_z"] = 0.02;
  EXPECT_NE(sim::SpecHash(*FromProto(other_param)), base);
}

// --- JSON ---

TEST(ProtoConvertTest, JsonRoundTrip) {
  for (const sim::SweepSpec& spec : {Small(), ThreeDAnnealing(), ModelD()}) {
    SubmittedSpec submitted{spec, "label \"quoted\"\n", {"a", "b"}};
    const pb::SweepSpec proto = ToProto(submitted);
    const std::string json = SpecToJson(proto);
    absl::StatusOr<pb::SweepSpec> back = SpecFromJson(json);
    ASSERT_TRUE(back.ok()) << back.status() << "\n" << json;
    EXPECT_TRUE(MessageDifferencer::Equals(*back, proto)) << json;
    absl::StatusOr<sim::SweepSpec> domain = FromProto(*back);
    ASSERT_TRUE(domain.ok()) << domain.status();
    ExpectSameSpec(*domain, spec);
  }
}

TEST(ProtoConvertTest, JsonPrintsEveryFieldWithEnumNames) {
  const std::string json = SpecToJson(ToProto(ModelD()));
  EXPECT_THAT(json, HasSubstr(R"("model": "D")"));
  EXPECT_THAT(json, HasSubstr(R"("boundary": "SOFT_WALLS")"));
  EXPECT_THAT(json, HasSubstr(R"("intensityKind": "GAMMA")"));
  EXPECT_THAT(json, HasSubstr(R"("seed": "0")"));  // zeros printed too
  EXPECT_THAT(json, HasSubstr(R"("depth": 0)"));
}

TEST(ProtoConvertTest, JsonUnknownFieldIsRefusedByName) {
  EXPECT_EQ(JsonErrorOf(R"({"model": "C", "partcles": 30})"),
            "spec JSON: partcles: Cannot find field.");
}

TEST(ProtoConvertTest, MessageFromJsonNamesNestedFieldsByTheirPath) {
  tapsim::v1::SubmitSweepRequest req;
  EXPECT_EQ(MessageFromJson(R"({"spec": {"partcles": 30}})", "body", &req).message(),
            "body JSON: spec.partcles: Cannot find field.");
  EXPECT_THAT(std::string(MessageFromJson(R"({"spec": {"particles": "x"}})", "body", &req).message()),
              HasSubstr("body JSON: spec.particles: invalid value"));
  EXPECT_EQ(MessageFromJson(R"({"force": true, "requestId": "r1"})", "body", &req).code(),
            absl::StatusCode::kOk);
  EXPECT_TRUE(req.force());
  EXPECT_EQ(req.request_id(), "r1");
}

TEST(ProtoConvertTest, JsonWrongTypeIsRefusedByName) {
  EXPECT_THAT(JsonErrorOf(R"({"particles": "many"})"),
              HasSubstr("spec JSON: particles: invalid value \"many\""));
  EXPECT_THAT(JsonErrorOf(R"({"particles": 1.5})"), HasSubstr("particles: invalid value 1.5"));
  EXPECT_THAT(JsonErrorOf(R"({"seed": -1})"), HasSubstr("seed: invalid value -1"));
  EXPECT_THAT(JsonErrorOf(R"({"params": {"window": "big"}})"), HasSubstr("params"));
  EXPECT_THAT(JsonErrorOf(R"({"model": "E"})"), HasSubstr("model: invalid value \"E\""));
  EXPECT_THAT(JsonErrorOf(R"({"tags": [1]})"), HasSubstr("tags[0]: invalid value 1"));
  // protobuf alone would take a bare value as a list of one.
  EXPECT_THAT(JsonErrorOf(R"({"intensities": 0.5})"),
              HasSubstr("intensities: must be a JSON list"));
  EXPECT_THAT(JsonErrorOf(R"({"tags": "x"})"), HasSubstr("tags: must be a JSON list"));
  EXPECT_EQ(JsonErrorOf(R"({"intensities": [0.5], "tags": null})"), "OK");
}

TEST(ProtoConvertTest, MalformedJsonIsRefusedOnOneLine) {
  for (const char* bad : {R"({"model": "C",)", "not json", "", "[1]", R"({"model": "C"} x)"}) {
    const std::string error = JsonErrorOf(bad);
    EXPECT_THAT(error, HasSubstr("spec JSON: ")) << bad;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  EXPECT_THAT(JsonErrorOf("not json"), HasSubstr("(near 'not json')"));
  EXPECT_EQ(JsonErrorOf("[1]"), "spec JSON: Root element must be a message.");
}

// --- Samples and summaries ---

// The blocking of an error crosses the wire: a worker's, a server's and a
// client's estimate say the same; an error too few taps carry stays NaN.
TEST(ProtoConvertTest, EstimateRoundTripKeepsBlocksAndConvergence) {
  const sim::Estimate e{0.8, 0.002, 64, 16, true};
  const sim::Estimate back = FromProto(ToProto(e));
  EXPECT_EQ(back.mean, e.mean);
  EXPECT_EQ(back.err, e.err);
  EXPECT_EQ(back.n, 64);
  EXPECT_EQ(back.blocks, 16);
  EXPECT_TRUE(back.converged);
  EXPECT_TRUE(std::isnan(FromProto(ToProto(sim::Estimate{0.8, kNaN, 1, 1, false})).err));
}

TEST(ProtoConvertTest, SampleRoundTrip) {
  sim::Sample s;
  s.point = 3;
  s.tap = 1234567890123;
  s.epsilon = 0.5;
  s.expansion = 1.25;
  s.phi = 0.8123456789012345;
  s.phi_half = 0.81;
  s.bed_height = 41.5;
  s.cm_height = 20.25;
  s.arches = kNaN;
  s.mean_arch_size = kNaN;
  s.in_arches = kNaN;
  s.deposition_sweeps = 4567;
  s.capped = true;
  const sim::Sample back = FromProto(ToProto(s));
  EXPECT_EQ(back.point, s.point);
  EXPECT_EQ(back.tap, s.tap);
  EXPECT_EQ(back.epsilon, s.epsilon);
  EXPECT_EQ(back.expansion, s.expansion);
  EXPECT_EQ(back.phi, s.phi);
  EXPECT_EQ(back.phi_half, s.phi_half);
  EXPECT_EQ(back.bed_height, s.bed_height);
  EXPECT_EQ(back.cm_height, s.cm_height);
  EXPECT_TRUE(std::isnan(back.arches));
  EXPECT_TRUE(std::isnan(back.mean_arch_size));
  EXPECT_TRUE(std::isnan(back.in_arches));
  EXPECT_EQ(back.deposition_sweeps, s.deposition_sweeps);
  EXPECT_EQ(back.capped, s.capped);
}

TEST(ProtoConvertTest, PointSummaryRoundTrip) {
  sim::PointSummary s;
  s.point = 2;
  s.epsilon = {0.5, 0, 900};
  s.expansion = 1.25;
  s.gamma = kNaN;
  s.phi = {0.81, 0.0012, 900};
  s.phi_half = {0.815, 0.0013, 900};
  s.arches = {3.5, 0.25, 900};
  s.mean_arch_size = {4.25, 0.125, 880};
  s.in_arches = {14.875, 1.5, 900};
  s.samples = 900;
  s.capped_taps = 1;
  s.arch_sizes = {{2, 1500}, {3, 620}, {7, 3}};
  const pb::PointSummary proto = ToProto(s);
  EXPECT_EQ(proto.arch_size_distribution().size(), 3u);
  EXPECT_EQ(proto.arch_size_distribution().at(3), 620);
  const sim::PointSummary back = FromProto(proto);
  EXPECT_EQ(back.point, s.point);
  for (auto [a, b] : {std::pair{back.epsilon, s.epsilon},
                      {back.phi, s.phi},
                      {back.phi_half, s.phi_half},
                      {back.arches, s.arches},
                      {back.mean_arch_size, s.mean_arch_size},
                      {back.in_arches, s.in_arches}}) {
    EXPECT_EQ(a.mean, b.mean);
    EXPECT_EQ(a.err, b.err);
    EXPECT_EQ(a.n, b.n);
  }
  EXPECT_EQ(back.expansion, s.expansion);
  EXPECT_TRUE(std::isnan(back.gamma));
  EXPECT_EQ(back.samples, s.samples);
  EXPECT_EQ(back.capped_taps, s.capped_taps);
  EXPECT_EQ(back.arch_sizes, s.arch_sizes);
}

// The packing travels in PointFinished only: a PointSummary message (results,
// watch events, checkpoints, CompleteTask) never carries it.
TEST(ProtoConvertTest, PackingTravelsInPointFinishedOnly) {
  sim::PointSummary s;
  s.point = 1;
  s.phi = {0.8, 0.01, 10};
  s.final_packing = "1\nLattice=\"5 0 0 0 1 0 0 0 1\"\nP 2.5 0 0.5 0.5\n";
  EXPECT_EQ(ToProto(s).SerializeAsString(), [&] {
    sim::PointSummary without = s;
    without.final_packing.clear();
    return ToProto(without).SerializeAsString();
  }());
  const pb::PointFinished finished = PointFinishedToProto(s);
  EXPECT_EQ(finished.summary().point(), 1);
  EXPECT_EQ(finished.final_packing_xyz(), s.final_packing);
  const sim::PointSummary back = FromProto(finished);
  EXPECT_EQ(back.point, 1);
  EXPECT_EQ(back.phi.mean, 0.8);
  EXPECT_EQ(back.final_packing, s.final_packing);
  EXPECT_EQ(FromProto(finished.summary()).final_packing, "");
}

}  // namespace
}  // namespace tapsim::wire
