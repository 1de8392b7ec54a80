#include "autoscale/policy.h"

#include "gtest/gtest.h"

namespace tapsim::autoscale {
namespace {

ScaleInput Waiting(int64_t tasks) {
  return ScaleInput{.queued_tasks = tasks, .queued_last_poll = true};
}

TEST(JobsToSubmitTest, NothingWhileNothingWaits) {
  EXPECT_EQ(JobsToSubmit(ScalePolicy{}, ScaleInput{}), 0);
  EXPECT_EQ(JobsToSubmit(ScalePolicy{}, ScaleInput{.queued_last_poll = true}), 0);
}

TEST(JobsToSubmitTest, NothingOnTheFirstSighting) {
  ScaleInput in = Waiting(5);
  in.queued_last_poll = false;  // maybe just released, about to be leased again
  EXPECT_EQ(JobsToSubmit(ScalePolicy{}, in), 0);
}

TEST(JobsToSubmitTest, NothingWhileOneOfOursIsPending) {
  ScaleInput in = Waiting(5);
  in.jobs_pending = 1;
  in.jobs_active = 1;
  EXPECT_EQ(JobsToSubmit(ScalePolicy{}, in), 0);
}

TEST(JobsToSubmitTest, EnoughJobsForTheWaitingTasks) {
  ScalePolicy p{.max_jobs = 10, .slots_per_job = 4, .max_submit_per_poll = 10};
  EXPECT_EQ(JobsToSubmit(p, Waiting(1)), 1);
  EXPECT_EQ(JobsToSubmit(p, Waiting(4)), 1);
  EXPECT_EQ(JobsToSubmit(p, Waiting(5)), 2);
  EXPECT_EQ(JobsToSubmit(p, Waiting(16)), 4);
}

TEST(JobsToSubmitTest, NeverBeyondMaxJobsOrThePerPollCap) {
  ScalePolicy p{.max_jobs = 3, .slots_per_job = 1, .max_submit_per_poll = 2};
  EXPECT_EQ(JobsToSubmit(p, Waiting(100)), 2);
  ScaleInput in = Waiting(100);
  in.jobs_active = 2;  // running
  EXPECT_EQ(JobsToSubmit(p, in), 1);
  in.jobs_active = 3;
  EXPECT_EQ(JobsToSubmit(p, in), 0);
  in.jobs_active = 7;  // more than the cap (submitted by hand): still none
  EXPECT_EQ(JobsToSubmit(p, in), 0);
}

TEST(JobsToSubmitTest, ADegeneratePolicySubmitsNothingRatherThanCrash) {
  EXPECT_EQ(JobsToSubmit(ScalePolicy{.max_jobs = 0}, Waiting(5)), 0);
  EXPECT_EQ(JobsToSubmit(ScalePolicy{.max_jobs = 2, .slots_per_job = 0}, Waiting(5)), 2);
}

}  // namespace
}  // namespace tapsim::autoscale
