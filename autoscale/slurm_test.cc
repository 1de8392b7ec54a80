#include "autoscale/slurm.h"

#include "gtest/gtest.h"

namespace tapsim::autoscale {
namespace {

TEST(SlurmParseTest, CountsPendingAndActiveJobs) {
  const SlurmJobs jobs = ParseSqueueStates("PENDING\nRUNNING\nCOMPLETING\nCONFIGURING\n\n");
  EXPECT_EQ(jobs.pending, 2);
  EXPECT_EQ(jobs.active, 4);
  EXPECT_EQ(ParseSqueueStates("").active, 0);
}

TEST(SlurmParseTest, ReadsSbatchParsableOutput) {
  EXPECT_EQ(*ParseSbatchJobId("123\n"), "123");
  EXPECT_EQ(*ParseSbatchJobId("77;cluster\n"), "77");
  EXPECT_FALSE(ParseSbatchJobId("").ok());
  EXPECT_FALSE(ParseSbatchJobId("sbatch: error: x").ok());
}

TEST(RunCommandTest, ReturnsStdoutOrSaysWhyNot) {
  EXPECT_EQ(*RunCommand({"echo", "a", "b"}), "a b\n");
  absl::StatusOr<std::string> failed = RunCommand({"false"});
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.status().message().find("exit status 1"), absl::string_view::npos);
  EXPECT_FALSE(RunCommand({"/nonexistent/tapsim-no-such-binary"}).ok());
  const absl::Time start = absl::Now();
  absl::StatusOr<std::string> slow = RunCommand({"sleep", "30"}, absl::Milliseconds(300));
  ASSERT_FALSE(slow.ok());
  EXPECT_NE(slow.status().message().find("killed"), absl::string_view::npos);
  EXPECT_LT(absl::Now() - start, absl::Seconds(10));
}

}  // namespace
}  // namespace tapsim::autoscale
