// submit, status, list, results, plot, cancel and retry over a fake server.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "client/commands/cancel.h"
#include "client/commands/list.h"
#include "client/commands/packing.h"
#include "client/commands/results.h"
#include "client/commands/retry.h"
#include "client/commands/status.h"
#include "client/commands/submit.h"
#include "report/results_format.h"
#include "client/testing/fake_tapsim.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "wire/result_convert.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;
using ::testing::ElementsAre;
using testing::FakeTapSimServer;
using ::testing::HasSubstr;
using testing::MakeRun;
using testing::MakeSample;
using testing::MakeSummary;
using ::testing::StartsWith;

class CommandsTest : public ::testing::Test {
 protected:
  CommandsTest() : stub_(fake_.NewStub()) {
    call_.server = fake_.address();
    call_.timeout_seconds = 5;
  }
  FakeTapSimServer fake_;
  std::unique_ptr<v1::TapSim::Stub> stub_;
  CallOptions call_;
};

TEST(ListFilterTest, BuildsTheFilterSyntax) {
  ListFilter f;
  EXPECT_EQ(*BuildListFilter(f), "");
  f.model = "c";
  f.state = "running";
  f.label = R"(C2 "small" \ run)";
  f.tag = "survey";
  f.owner = "alice@lab";
  f.created_after = "2026-01-01";
  f.created_before = "2026-02-01T01:00:00+01:00";
  EXPECT_EQ(*BuildListFilter(f),
            R"(model=C state=RUNNING label="C2 \"small\" \\ run" tag=survey owner=alice@lab )"
            R"(created>2026-01-01T00:00:00Z created<2026-02-01T00:00:00Z)");
}

TEST(ListFilterTest, RefusesBadValuesNamingTheOption) {
  std::vector<std::pair<ListFilter, std::string>> cases(5);
  cases[0].first.model = "E";
  cases[0].second = "--model";
  cases[1].first.state = "DONE";
  cases[1].second = "--state";
  cases[2].first.tag = "two words";
  cases[2].second = "--tag";
  cases[3].first.created_after = "yesterday";
  cases[3].second = "--created-after";
  cases[4].first.created_before = "2026-13-01";
  cases[4].second = "--created-before";
  for (const auto& [filter, option] : cases) {
    const auto built = BuildListFilter(filter);
    EXPECT_EQ(built.status().code(), absl::StatusCode::kInvalidArgument) << option;
    EXPECT_THAT(std::string(built.status().message()), StartsWith(option));
  }
}

TEST_F(CommandsTest, ListFollowsPagesUpToTheLimit) {
  for (int id = 7; id >= 1; --id) fake_.service().runs.push_back(MakeRun(id, v1::Run::SUCCEEDED));
  auto all = ListAllRuns(*stub_, "model=C", 50, "", call_);
  ASSERT_TRUE(all.ok()) << all.status();
  ASSERT_EQ(all->runs.size(), 7u);  // pages of 3, 3, 1
  EXPECT_EQ(all->runs.front().name(), "runs/7");
  EXPECT_EQ(all->next_page_token, "");
  const auto requests = fake_.service().list_requests();
  ASSERT_EQ(requests.size(), 3u);
  EXPECT_EQ(requests[0].filter(), "model=C");
  EXPECT_EQ(requests[1].page_token(), "3");

  auto five = ListAllRuns(*stub_, "", 5, "", call_);
  ASSERT_TRUE(five.ok());
  EXPECT_EQ(five->runs.size(), 5u);
  EXPECT_EQ(five->next_page_token, "5");  // more remain
  auto rest = ListAllRuns(*stub_, "", 5, five->next_page_token, call_);
  ASSERT_TRUE(rest.ok());
  ASSERT_EQ(rest->runs.size(), 2u);
  EXPECT_EQ(rest->runs.back().name(), "runs/1");
  for (const auto& call : fake_.service().calls()) EXPECT_TRUE(call.has_deadline);
}

TEST_F(CommandsTest, FetchResultsReadsEveryPageAndKeepsTheCsvBytes) {
  const v1::Run run = MakeRun(1, v1::Run::SUCCEEDED, 2);
  fake_.service().runs = {run};
  std::vector<v1::Sample> samples;
  for (int point = 0; point < 2; ++point) {
    for (int tap = 2; tap <= 6; ++tap) samples.push_back(MakeSample(point, tap));
  }
  fake_.service().samples["runs/1"] = samples;  // 10 samples: pages of 4, 4, 2
  fake_.service().summaries["runs/1"] = {MakeSummary(0), MakeSummary(1)};

  auto fetched = FetchResults(*stub_, "runs/1", /*samples=*/true, std::nullopt, call_);
  ASSERT_TRUE(fetched.ok()) << fetched.status();
  EXPECT_EQ(fake_.service().results_requests().size(), 3u);
  ASSERT_EQ(fetched->samples.size(), 10u);
  EXPECT_EQ(fetched->spec.particles, 40);
  std::vector<sim::Sample> direct;
  for (const auto& s : samples) direct.push_back(wire::FromProto(s));
  ResultsOutput csv;
  csv.format = "csv";
  csv.samples = true;
  EXPECT_EQ(FormatResults(*fetched, csv), report::SamplesCsv(direct));
  std::vector<sim::PointSummary> points = {wire::FromProto(MakeSummary(0)),
                                           wire::FromProto(MakeSummary(1))};
  csv.samples = false;
  EXPECT_EQ(FormatResults(*fetched, csv), report::SummaryCsv(points));
  ResultsOutput json;
  json.format = "json";
  EXPECT_THAT(FormatResults(*fetched, json),
              HasSubstr("\"label\":\"label, 1\""));  // the run's own spec, label included

  auto one = FetchResults(*stub_, "runs/1", true, 1, call_, /*page_size=*/100);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->samples.size(), 5u);
  EXPECT_EQ(one->points.size(), 1u);
  EXPECT_TRUE(fake_.service().results_requests().back().has_point());
  EXPECT_EQ(fake_.service().results_requests().back().point().value(), 1);
  EXPECT_EQ(FetchResults(*stub_, "runs/9", false, std::nullopt, call_).status().code(),
            absl::StatusCode::kNotFound);
}

TEST_F(CommandsTest, ResultsCommandWritesTheCsvFile) {
  fake_.service().runs = {MakeRun(1, v1::Run::SUCCEEDED, 1)};
  fake_.service().summaries["runs/1"] = {MakeSummary(0)};
  const std::string path = ::testing::TempDir() + "/results_command.csv";
  ResultsOptions o;
  o.run = "1";
  o.output.format = "csv";
  o.output.out = path;
  o.output.quiet = true;
  o.call = call_;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(ResultsCommand(o, *stub_), 0);
  EXPECT_THAT(::testing::internal::GetCapturedStdout(), HasSubstr("phi_half"));  // the table
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  char buf[4096] = {};
  buf[std::fread(buf, 1, sizeof(buf) - 1, f)] = '\0';
  std::fclose(f);
  EXPECT_EQ(std::string(buf), report::SummaryCsv({wire::FromProto(MakeSummary(0))}));
  o.point = -1;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ResultsCommand(o, *stub_), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("--point"));
}

TEST_F(CommandsTest, SubmitPrintsTheRunIdLast) {
  SubmitOptions o;
  o.call = call_;
  o.spec.particles = "40";
  o.spec.eps = "0.5,2";
  o.spec.label = "C2 small";
  o.spec.tags = {"survey"};
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(SubmitCommand(o, *stub_), 0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(out, StartsWith("new run runs/42: model C, 40 disks"));
  EXPECT_THAT(out, ::testing::EndsWith("\nruns/42\n"));  // the id is the last line
  const auto requests = fake_.service().submit_requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].spec().label(), "C2 small");
  EXPECT_THAT(requests[0].spec().tags(), ElementsAre("survey"));
  EXPECT_EQ(requests[0].spec().particles(), 40);
  EXPECT_FALSE(requests[0].force());

  o.request_id = "again";  // the fake's "existing run"
  o.force = true;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(SubmitCommand(o, *stub_), 0);
  EXPECT_THAT(::testing::internal::GetCapturedStdout(), StartsWith("existing run runs/42"));
  EXPECT_TRUE(fake_.service().submit_requests().back().force());
}

TEST_F(CommandsTest, SubmitErrorsMapToExitCodes) {
  SubmitOptions o;
  o.call = call_;
  o.spec.tags = {"has space"};
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(SubmitCommand(o, *stub_), 2);  // refused before any call
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("tapsim submit: --tag: "));
  EXPECT_TRUE(fake_.service().submit_requests().empty());
  o.spec.tags.clear();
  fake_.service().submit_error =
      grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "particles: must be at most 1000");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(SubmitCommand(o, *stub_), 2);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "tapsim submit: particles: must be at most 1000\n");
  fake_.service().submit_error = grpc::Status(grpc::StatusCode::PERMISSION_DENIED, "no");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(SubmitCommand(o, *stub_), 1);
  ::testing::internal::GetCapturedStderr();
}

TEST_F(CommandsTest, CancelAFinishedRunExitsOneWithTheServersMessage) {
  fake_.service().runs = {MakeRun(2, v1::Run::RUNNING), MakeRun(1, v1::Run::SUCCEEDED)};
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(CancelCommand({.run = "runs/2", .call = call_}, *stub_), 0);
  EXPECT_THAT(::testing::internal::GetCapturedStdout(), StartsWith("runs/2: CANCELLED"));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(CancelCommand({.run = "1", .call = call_}, *stub_), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "tapsim cancel: runs/1 has already finished (SUCCEEDED)\n");
}

TEST_F(CommandsTest, RetryPrintsTheNewStateAndRefusesAnActiveRunWithExitOne) {
  v1::Run failed = MakeRun(3, v1::Run::FAILED);
  failed.set_taps_done(7);
  fake_.service().runs = {failed, MakeRun(2, v1::Run::RUNNING)};
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RetryCommand({.run = "runs/3", .call = call_}, *stub_), 0);
  EXPECT_THAT(::testing::internal::GetCapturedStdout(), StartsWith("runs/3: RUNNING (7/"));
  EXPECT_EQ(fake_.service().calls().back().method, "RetryRun");
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RetryCommand({.run = "3", .call = call_, .format = "json"}, *stub_), 0);
  EXPECT_THAT(::testing::internal::GetCapturedStdout(), HasSubstr("\"RUNNING\""));

  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RetryCommand({.run = "2", .call = call_}, *stub_), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "tapsim retry: runs/2 is RUNNING; only a FAILED or CANCELLED run can be retried\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RetryCommand({.run = "9", .call = call_}, *stub_), 1);  // NOT_FOUND
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), StartsWith("tapsim retry: "));

  const size_t calls = fake_.service().calls().size();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RetryCommand({.run = "a/b", .call = call_}, *stub_), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), StartsWith("tapsim retry: "));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RetryCommand({.run = "3", .call = call_, .format = "xml"}, *stub_), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("--format"));
  EXPECT_EQ(fake_.service().calls().size(), calls);  // refused before any call
}

TEST_F(CommandsTest, StatusShowsTheRunAndItsTasks) {
  const v1::Run run = MakeRun(1, v1::Run::RUNNING, 2);
  fake_.service().runs = {run};
  fake_.service().watch_scripts = {
      {.events = {testing::SnapshotEvent(3, run, 2)}, .block_until_cancelled = true}};
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(StatusCommand({.run = "1", .call = call_}, *stub_), 0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(out, StartsWith("runs/1: RUNNING\n"));
  EXPECT_THAT(out, HasSubstr("owner     alice@lab"));
  EXPECT_THAT(out, HasSubstr("label     label, 1"));
  EXPECT_THAT(out, HasSubstr("0 of 2 points finished"));
  EXPECT_THAT(out, HasSubstr("QUEUED"));
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(StatusCommand({.run = "1", .call = call_, .format = "json"}, *stub_), 0);
  EXPECT_THAT(::testing::internal::GetCapturedStdout(), HasSubstr("\"state\": \"RUNNING\""));
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(StatusCommand({.run = "9", .call = call_}, *stub_), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "tapsim status: no run runs/9\n");
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs `tapsim packing` against the fake; returns the exit status and fills
// what it printed on stdout and stderr.
int RunPacking(const PackingOptions& o, v1::TapSim::StubInterface& stub, std::string* out,
               std::string* err) {
  std::FILE* f = std::tmpfile();
  ::testing::internal::CaptureStderr();
  const int code = PackingCommand(o, stub, f);
  *err = ::testing::internal::GetCapturedStderr();
  std::rewind(f);
  out->clear();
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) out->append(buf, n);
  std::fclose(f);
  return code;
}

constexpr char kPoint0[] = "1\nLattice=\"6 0 0 0 1 0 0 0 1\" point=0\nP 1 0 0.5 0.5\n";
constexpr char kPoint2[] = "1\nLattice=\"6 0 0 0 1 0 0 0 1\" point=2\nP 2 0 0.5 0.5\n";

TEST_F(CommandsTest, PackingOfOnePointGoesToStdoutOrAFile) {
  fake_.service().runs = {MakeRun(1, v1::Run::SUCCEEDED, 3)};
  fake_.service().packings["runs/1"] = {{0, kPoint0}, {2, kPoint2}};
  PackingOptions o{.run = "1", .point = 2, .call = call_};
  std::string out, err;
  EXPECT_EQ(RunPacking(o, *stub_, &out, &err), 0) << err;
  EXPECT_EQ(out, kPoint2);
  o.out = ::testing::TempDir() + "/packing_command_point.xyz";
  EXPECT_EQ(RunPacking(o, *stub_, &out, &err), 0) << err;
  EXPECT_EQ(ReadFile(o.out), kPoint2);
  EXPECT_EQ(out, "");
  EXPECT_THAT(err, HasSubstr("wrote " + o.out + " (point 2, 1 particles)"));
  // A point that has not finished: NOT_FOUND, exit 1; one outside the run: 2.
  o.out.clear();
  o.point = 1;
  EXPECT_EQ(RunPacking(o, *stub_, &out, &err), 1);
  EXPECT_THAT(err, HasSubstr("tapsim packing: runs/1 has no packing of point 1 yet"));
  o.point = 3;
  EXPECT_EQ(RunPacking(o, *stub_, &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("point: must be in [0, 2]"));
  o.run = "9";
  o.point = 0;
  EXPECT_EQ(RunPacking(o, *stub_, &out, &err), 1);
}

TEST_F(CommandsTest, PackingDirWritesEveryPointAndNamesTheMissingOnes) {
  fake_.service().runs = {MakeRun(1, v1::Run::RUNNING, 3)};
  fake_.service().packings["runs/1"] = {{0, kPoint0}, {2, kPoint2}};
  const std::string dir = ::testing::TempDir() + "/packing_command_dir/beds";
  std::filesystem::remove_all(dir);
  PackingOptions o{.run = "runs/1", .dir = dir, .call = call_};
  std::string out, err;
  EXPECT_EQ(RunPacking(o, *stub_, &out, &err), 1);  // point 1 is not there yet
  EXPECT_EQ(out, PackingPath(dir, 0) + "\n" + PackingPath(dir, 2) + "\n");
  EXPECT_EQ(PackingPath(dir, 2), dir + "/point-2.xyz");
  EXPECT_EQ(ReadFile(dir + "/point-0.xyz"), kPoint0);
  EXPECT_EQ(ReadFile(dir + "/point-2.xyz"), kPoint2);
  EXPECT_FALSE(std::filesystem::exists(dir + "/point-1.xyz"));
  EXPECT_THAT(err, HasSubstr("runs/1 (RUNNING) has no packing yet for point 1"));

  fake_.service().packings["runs/1"][1] = kPoint0;
  EXPECT_EQ(RunPacking(o, *stub_, &out, &err), 0) << err;
  EXPECT_EQ(out, absl::StrCat(PackingPath(dir, 0), "\n", PackingPath(dir, 1), "\n",
                              PackingPath(dir, 2), "\n"));
  EXPECT_THAT(err, HasSubstr("wrote 3 packings of runs/1 into " + dir));
  o.point = 2;  // only that one, into the directory
  EXPECT_EQ(RunPacking(o, *stub_, &out, &err), 0) << err;
  EXPECT_EQ(out, PackingPath(dir, 2) + "\n");
}

TEST_F(CommandsTest, PackingBadInputIsExitTwoBeforeAnyCall) {
  fake_.service().runs = {MakeRun(1, v1::Run::SUCCEEDED, 3)};
  std::string out, err;
  EXPECT_EQ(RunPacking({.run = "1", .call = call_}, *stub_, &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("give --point K"));
  EXPECT_EQ(RunPacking({.run = "1", .out = "a.xyz", .dir = "d", .call = call_}, *stub_, &out,
                       &err),
            2);
  EXPECT_THAT(err, HasSubstr("-o writes one point"));
  EXPECT_EQ(RunPacking({.run = "1", .point = -1, .call = call_}, *stub_, &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("--point"));
  EXPECT_EQ(RunPacking({.run = "runs/1/tasks/0", .point = 0, .call = call_}, *stub_, &out, &err),
            2);
  for (const auto& c : fake_.service().calls()) EXPECT_NE(c.method, "GetPacking");
}

}  // namespace
}  // namespace tapsim::client
