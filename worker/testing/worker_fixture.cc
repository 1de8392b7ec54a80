#include "worker/testing/worker_fixture.h"

#include <utility>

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
  return fake_.Snapshot();
}

}  // namespace tapsim::worker::testing
