// Issue 15: the JSON mapping is strict about kinds. protobuf's parser takes
// "yes", "1" or "t" for a bool, a bare value for a list and a number in a
// string; tapsim refuses each with INVALID_ARGUMENT naming the field, and
// still reads back everything it writes itself.
#include "wire/json.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/tapsim/v1/tapsim.pb.h"

namespace tapsim::wire {
namespace {

using ::testing::HasSubstr;

std::string BodyError(const std::string& json) {
  tapsim::v1::SubmitSweepRequest req;
  const absl::Status st = MessageFromJson(json, "body", &req);
  if (st.ok()) return "OK";
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << st;
  return std::string(st.message());
}

std::string SpecError(const std::string& json) {
  absl::StatusOr<tapsim::v1::SweepSpec> spec = SpecFromJson(json);
  return spec.ok() ? "OK" : std::string(spec.status().message());
}

TEST(StrictJsonTest, BoolsAreOnlyTrueOrFalse) {
  EXPECT_EQ(BodyError(R"({"force": true})"), "OK");
  EXPECT_EQ(BodyError(R"({"force": false})"), "OK");
  EXPECT_EQ(BodyError(R"({"force": "yes"})"),
            "body JSON: force: must be true or false, got a string");
  EXPECT_EQ(BodyError(R"({"force": "1"})"),
            "body JSON: force: must be true or false, got a string");
  EXPECT_EQ(BodyError(R"({"force": "true"})"),
            "body JSON: force: must be true or false, got a string");
  EXPECT_THAT(BodyError(R"({"force": 1})"), HasSubstr("force"));
  EXPECT_NE(BodyError(R"({"force": 1})"), "OK");
}

TEST(StrictJsonTest, NumbersAreOnlyNumbers) {
  EXPECT_EQ(SpecError(R"({"dim": "2"})"), "spec JSON: dim: must be a JSON number, got a string");
  EXPECT_EQ(SpecError(R"({"width": "6"})"),
            "spec JSON: width: must be a JSON number, got a string");
  EXPECT_EQ(SpecError(R"({"intensities": [0.5, "1"]})"),
            "spec JSON: intensities[1]: must be a JSON number, got a string");
  EXPECT_EQ(SpecError(R"({"params": {"delta": "0.1"}})"),
            "spec JSON: params.delta: must be a JSON number, got a string");
  EXPECT_EQ(BodyError(R"({"spec": {"particles": "40"}})"),
            "body JSON: spec.particles: must be a JSON number, got a string");
  // What the proto3 JSON mapping itself writes in strings stays readable:
  // 64-bit integers and the non-finite doubles (refused later by validation).
  EXPECT_EQ(SpecError(R"({"seed": "21", "width": "NaN", "intensities": ["Infinity"]})"), "OK");
  EXPECT_EQ(SpecError(R"({"seed": 21})"), "OK");
  EXPECT_THAT(SpecError(R"({"seed": "twenty"})"), HasSubstr("seed"));
  EXPECT_NE(SpecError(R"({"seed": "twenty"})"), "OK");
}

TEST(StrictJsonTest, ListsAreOnlyListsAndObjectsOnlyObjects) {
  EXPECT_EQ(SpecError(R"({"tags": "x"})"),
            "spec JSON: tags: must be a JSON list [...], got a single value");
  EXPECT_EQ(BodyError(R"({"spec": {"intensities": 0.5}})"),
            "body JSON: spec.intensities: must be a JSON list [...], got a single value");
  EXPECT_EQ(SpecError(R"({"label": 5})").substr(0, 17), "spec JSON: label:");
  EXPECT_EQ(SpecError(R"({"tags": null, "params": null, "label": null})"), "OK");
}

TEST(StrictJsonTest, EverythingWrittenReadsBack) {
  tapsim::v1::SubmitSweepRequest req;
  req.set_force(true);
  req.set_request_id("r1");
  auto* spec = req.mutable_spec();
  spec->set_model(tapsim::v1::SweepSpec::C);
  spec->set_dim(2);
  spec->set_width(6);
  spec->add_intensities(0.5);
  spec->set_seed(uint64_t{1} << 60);
  (*spec->mutable_params())["delta"] = 0.25;
  spec->add_tags("a");
  tapsim::v1::SubmitSweepRequest back;
  ASSERT_TRUE(MessageFromJson(MessageToJson(req), "body", &back).ok());
  EXPECT_EQ(back.SerializeAsString(), req.SerializeAsString());
  ASSERT_TRUE(MessageFromJson(MessageToJson(req, /*indent=*/false), "body", &back).ok());
}

}  // namespace
}  // namespace tapsim::wire
