#include "client/output/run_format.h"

#include "absl/strings/str_split.h"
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

TEST(RunFormatTest, JsonIsTheProtobufMapping) {
  const std::string json = ProtoJson(MakeRun(3, v1::Run::QUEUED));
  EXPECT_THAT(json, HasSubstr("\"name\": \"runs/3\""));
  EXPECT_THAT(json, HasSubstr("\"state\": \"QUEUED\""));
  EXPECT_THAT(json, HasSubstr("\"tapsDone\": \"0\""));  // zeros too; int64 as strings
  EXPECT_EQ(json.back(), '\n');
}

}  // namespace
}  // namespace tapsim::client
