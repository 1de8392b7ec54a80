#include "client/output/run_format.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "client/testing/fake_tapsim.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;
using ::testing::HasSubstr;
using testing::MakeRun;
using ::testing::StartsWith;

TEST(RunFormatTest, TimestampsAreRfc3339Utc) {
  google::protobuf::Timestamp t;
  EXPECT_EQ(FormatTimestamp(t), "");
  t.set_seconds(1767225600 + 3661);
  t.set_nanos(5);
  EXPECT_EQ(FormatTimestamp(t), "2026-01-01T01:01:01Z");
}

TEST(RunFormatTest, CsvQuotesOnlyWhenNeeded) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
}

TEST(RunFormatTest, RunsCsvHasAHeaderAndOneRowPerRun) {
  v1::Run run = MakeRun(3, v1::Run::SUCCEEDED);
  run.add_tags("paper");
  const std::string csv = RunsCsv({run, MakeRun(2, v1::Run::QUEUED)});
  const std::vector<std::string> lines = absl::StrSplit(csv, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], kRunsCsvHeader);
  EXPECT_EQ(lines[1],
            "runs/3,C,SUCCEEDED,12,12,100,\"label, 3\",survey;paper,alice@lab,"
            "2026-01-01T00:00:03Z,,,abc123,,");
  EXPECT_THAT(lines[2], StartsWith("runs/2,C,QUEUED,0,12,0,"));
}

TEST(RunFormatTest, TableHasTheColumnsPeopleLookFor) {
  v1::Run run = MakeRun(3, v1::Run::RUNNING);
  run.set_taps_done(3);
  run.set_label(std::string(50, 'x'));
  const std::string table = RunsTable({run});
  EXPECT_THAT(table, StartsWith("run         model  state      progress  label"));
  EXPECT_THAT(table, HasSubstr("runs/3      C      RUNNING       25.0%  xxxx"));
  EXPECT_THAT(table, HasSubstr("...  2026-01-01T00:00:03Z  alice@lab"));
}

TEST(RunFormatTest, DetailsNameEverything) {
  v1::Run run = MakeRun(3, v1::Run::FAILED);
  run.set_error("task 0: out of memory");
  const std::string text = RunDetails(run, nullptr, absl::FromUnixSeconds(1767225600 + 63));
  EXPECT_THAT(text, StartsWith("runs/3: FAILED\n"));
  EXPECT_THAT(text, HasSubstr("model C, 40 disks, W=5 walls; epsilon 0.5, 1, 1.5; (1 + 3) taps"));
  EXPECT_THAT(text, HasSubstr("created   2026-01-01T00:00:03Z (1m00s ago)"));
  EXPECT_THAT(text, HasSubstr("started   -\n"));
  EXPECT_THAT(text, HasSubstr("error     task 0: out of memory"));
}

// Issue 15: an OSC 52 sequence in a label wrote to the user's clipboard
// through `tapsim list`; strings from the server reach the terminal without
// a single control character (C0, DEL, C1) or invalid UTF-8 byte.
TEST(RunFormatTest, ServerStringsReachTheTerminalWithoutControlCharacters) {
  v1::Run run = MakeRun(3, v1::Run::FAILED);
  const std::string osc52 = "a\x1b]52;c;aGVsbG8=\x07" "b";
  run.set_label(osc52);
  run.set_owner("eve\x1b[2J");
  run.add_tags("t\xC2\x9B" "31m");
  run.set_error("bad\r\x1b[1Aline\xFF");
  for (const std::string& text :
       {RunsTable({run}), RunsCsv({run}), RunDetails(run, nullptr, absl::FromUnixSeconds(0)),
        RunChange(run, "table"), RunChange(run, "csv")}) {
    EXPECT_EQ(text.find('\x1b'), std::string::npos) << text;
    EXPECT_EQ(text.find('\x07'), std::string::npos) << text;
    EXPECT_EQ(text.find('\r'), std::string::npos) << text;
    EXPECT_EQ(text.find("\xC2\x9B"), std::string::npos) << text;
    EXPECT_EQ(text.find('\xFF'), std::string::npos) << text;
  }
  EXPECT_THAT(RunDetails(run, nullptr, absl::FromUnixSeconds(0)), HasSubstr("a]52;c;aGVsbG8=b"));
}

TEST(RunFormatTest, JsonIsTheProtobufMapping) {
  const std::string json = ProtoJson(MakeRun(3, v1::Run::QUEUED));
  EXPECT_THAT(json, HasSubstr("\"name\": \"runs/3\""));
  EXPECT_THAT(json, HasSubstr("\"state\": \"QUEUED\""));
  EXPECT_THAT(json, HasSubstr("\"tapsDone\": \"0\""));  // zeros too; int64 as strings
  EXPECT_EQ(json.back(), '\n');
}

// A snapshot of a run with two tasks: task 0 done at its first attempt, task
// 1 at its third, its last attempt lost to an expired lease.
v1::RunSnapshot TwoTaskSnapshot(const v1::Run& run) {
  v1::RunSnapshot snap;
  *snap.mutable_run() = run;
  v1::TaskProgress* t0 = snap.add_tasks();
  t0->set_task("runs/3/tasks/0");
  t0->add_points(0);
  t0->set_state(v1::Task::SUCCEEDED);
  t0->set_attempt(1);
  t0->set_taps_done(4);
  t0->set_taps_total(4);
  v1::TaskProgress* t1 = snap.add_tasks();
  t1->set_task("runs/3/tasks/1");
  t1->add_points(1);
  t1->set_state(v1::Task::LEASED);
  t1->set_attempt(3);
  t1->set_lease_losses(2);
  t1->set_error("lease of worker w2/0 expired at 2026-01-01T00:01:00Z");
  t1->set_worker("w1/0");
  return snap;
}

TEST(RunFormatTest, DetailsShowEachTasksAttemptAndLastError) {
  const v1::Run run = MakeRun(3, v1::Run::RUNNING);
  const v1::RunSnapshot snap = TwoTaskSnapshot(run);
  const std::string text = RunDetails(run, &snap, absl::FromUnixSeconds(1767225600 + 63));
  EXPECT_THAT(text, HasSubstr("  task    points      state      attempt  taps"));
  EXPECT_THAT(text, HasSubstr("  0       0           SUCCEEDED        1  4/4 (100%)"));
  EXPECT_THAT(text, HasSubstr("  1       1           LEASED           3  0/0 (0%)"));
  EXPECT_THAT(text, HasSubstr("\n          last error: lease of worker w2/0 expired at "
                              "2026-01-01T00:01:00Z\n"));
  // Only task 1 has an error.
  EXPECT_EQ(text.find("last error"), text.rfind("last error"));
}

TEST(RunFormatTest, StatusCsvAppendsTaskAttemptsAndErrorsToTheListRow) {
  const v1::Run run = MakeRun(3, v1::Run::RUNNING);
  const v1::RunSnapshot snap = TwoTaskSnapshot(run);
  const std::vector<std::string> lines =
      absl::StrSplit(StatusCsv(run, &snap), '\n', absl::SkipEmpty());
  const std::vector<std::string> list = absl::StrSplit(RunsCsv({run}), '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 2u);
  ASSERT_EQ(list.size(), 2u);
  // The contract's columns, unchanged and in order, then the new ones.
  EXPECT_EQ(lines[0], absl::StrCat(kRunsCsvHeader, ",task_attempts,task_errors"));
  EXPECT_EQ(lines[1], absl::StrCat(list[1], ",1;3,task 1: lease of worker w2/0 expired at "
                                            "2026-01-01T00:01:00Z"));
  // Without a snapshot: the same columns, empty.
  const std::vector<std::string> bare =
      absl::StrSplit(StatusCsv(run, nullptr), '\n', absl::SkipEmpty());
  EXPECT_EQ(bare[1], absl::StrCat(list[1], ",,"));
}

TEST(RunFormatTest, StatusJsonIsTheRunWithItsTasksAppended) {
  const v1::Run run = MakeRun(3, v1::Run::RUNNING);
  const v1::RunSnapshot snap = TwoTaskSnapshot(run);
  const std::string json = StatusJson(run, &snap);
  // Still the Run (every field of ProtoJson(run) is there), now with tasks.
  v1::Run parsed;
  google::protobuf::util::JsonParseOptions lenient;
  lenient.ignore_unknown_fields = true;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed, lenient).ok()) << json;
  EXPECT_EQ(parsed.SerializeAsString(), run.SerializeAsString());
  google::protobuf::Struct as_struct;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &as_struct).ok()) << json;
  const google::protobuf::ListValue& tasks = as_struct.fields().at("tasks").list_value();
  ASSERT_EQ(tasks.values_size(), 2);
  const auto& t1 = tasks.values(1).struct_value().fields();
  EXPECT_EQ(t1.at("task").string_value(), "runs/3/tasks/1");
  EXPECT_EQ(t1.at("attempt").string_value(), "3");  // int64 as a string
  EXPECT_EQ(t1.at("leaseLosses").number_value(), 2);
  EXPECT_EQ(t1.at("error").string_value(), "lease of worker w2/0 expired at 2026-01-01T00:01:00Z");
  EXPECT_EQ(tasks.values(0).struct_value().fields().at("error").string_value(), "");
  EXPECT_EQ(json.back(), '\n');
  // No snapshot: an empty list.
  google::protobuf::Struct bare;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(StatusJson(run, nullptr), &bare).ok());
  EXPECT_EQ(bare.fields().at("tasks").list_value().values_size(), 0);
}

}  // namespace
}  // namespace tapsim::client
