#include "worker/testing/worker_fixture.h"

#include <utility>

#include "gtest/gtest.h"

namespace tapsim::worker::testing {

void WorkerFixture::Start(std::vector<tapsim::v1::Lease> tasks, WorkerOptions options) {
  for (tapsim::v1::Lease& task : tasks) fake_.AddTask(std::move(task));
  server_ = std::make_unique<FakeServer>(&fake_);
  worker_ = std::make_unique<Worker>(MakeWorkerChannel(server_->address()), std::move(options));
  worker_->Start();
}

FakeWorkerQueue::State WorkerFixture::Stop() {
  worker_->Shutdown();
  worker_->Wait();
  FakeWorkerQueue::State state = fake_.Snapshot();
  // Whatever the test did: every write the worker made under a live lease
  // carried that lease's secret, and no secret reached the log.
  EXPECT_EQ(state.wrong_secrets, 0);
  EXPECT_EQ(log_.Count("fake-secret-"), 0) << log_.All();
  return state;
}

}  // namespace tapsim::worker::testing
