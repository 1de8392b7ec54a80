// A fake TapSim server for the client's unit tests: canned runs, summaries
// and samples, scripted WatchRun streams, and a record of every call (its
// owner metadata and deadline). Serves on 127.0.0.1 at a free port.
//
//   FakeTapSimServer fake;
//   fake.service().runs = {MakeRun(1, v1::Run::SUCCEEDED)};
//   auto stub = fake.NewStub();
//   ... call the client function under test with *stub ...
//   EXPECT_EQ(fake.service().calls()[0].owner, "alice@lab");
#ifndef TAPSIM_CLIENT_TESTING_FAKE_TAPSIM_H_
#define TAPSIM_CLIENT_TESTING_FAKE_TAPSIM_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "grpcpp/server.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client::testing {

namespace v1 = ::tapsim::v1;

// One scripted WatchRun stream: its events, then how it ends.
struct WatchScript {
  std::vector<v1::WatchRunEvent> events;
  grpc::Status end = grpc::Status::OK;
  bool block_until_cancelled = false;  // after the events, wait for the client to cancel
};

class FakeTapSim final : public v1::TapSim::Service {
 public:
  struct Call {
    std::string method;
    std::string owner;            // "tapsim-owner" metadata; empty if absent
    bool has_deadline = false;    // whether the client set one
    double deadline_seconds = 0;  // time left when the call arrived
  };

  // Canned data; set before the calls.
  std::vector<v1::Run> runs;  // newest first; GetRun/ListRuns/CancelRun/RetryRun/GetResults look here
  std::map<std::string, std::vector<v1::PointSummary>> summaries;  // by run name
  std::map<std::string, std::vector<v1::Sample>> samples;          // by run name
  std::map<std::string, std::map<int, std::string>> packings;      // run name -> point -> text
  int default_samples_page = 4;            // GetResults page size when the request says 0
  int max_list_page = 3;                   // ListRuns serves at most this many per page
  std::vector<WatchScript> watch_scripts;  // one per WatchRun call, in order
  grpc::Status submit_error = grpc::Status::OK;

  // What arrived.
  std::vector<Call> calls() const;
  std::vector<v1::WatchRunRequest> watch_requests() const;
  std::vector<v1::ListRunsRequest> list_requests() const;
  std::vector<v1::GetResultsRequest> results_requests() const;
  std::vector<v1::SubmitSweepRequest> submit_requests() const;

  grpc::Status SubmitSweep(grpc::ServerContext* context, const v1::SubmitSweepRequest* request,
                           v1::SubmitSweepResponse* response) override;
  grpc::Status GetRun(grpc::ServerContext* context, const v1::GetRunRequest* request,
                      v1::Run* response) override;
  grpc::Status ListRuns(grpc::ServerContext* context, const v1::ListRunsRequest* request,
                        v1::ListRunsResponse* response) override;
  grpc::Status WatchRun(grpc::ServerContext* context, const v1::WatchRunRequest* request,
                        grpc::ServerWriter<v1::WatchRunEvent>* writer) override;
  grpc::Status CancelRun(grpc::ServerContext* context, const v1::CancelRunRequest* request,
                         v1::Run* response) override;
  // The run RUNNING (QUEUED if it has no taps done) when FAILED or CANCELLED,
  // else FAILED_PRECONDITION; the canned run itself is left as it is.
  grpc::Status RetryRun(grpc::ServerContext* context, const v1::RetryRunRequest* request,
                        v1::Run* response) override;
  grpc::Status GetResults(grpc::ServerContext* context, const v1::GetResultsRequest* request,
                          v1::GetResultsResponse* response) override;
  // NOT_FOUND for an unknown run or a point not in `packings`; INVALID_ARGUMENT
  // for a point outside the run's intensities.
  grpc::Status GetPacking(grpc::ServerContext* context, const v1::GetPackingRequest* request,
                          v1::Packing* response) override;

 private:
  void Record(const char* method, grpc::ServerContext* context);
  const v1::Run* Find(const std::string& name) const;

  mutable absl::Mutex mu_;
  std::vector<Call> calls_ ABSL_GUARDED_BY(mu_);
  std::vector<v1::WatchRunRequest> watch_requests_ ABSL_GUARDED_BY(mu_);
  std::vector<v1::ListRunsRequest> list_requests_ ABSL_GUARDED_BY(mu_);
  std::vector<v1::GetResultsRequest> results_requests_ ABSL_GUARDED_BY(mu_);
  std::vector<v1::SubmitSweepRequest> submit_requests_ ABSL_GUARDED_BY(mu_);
  size_t next_watch_ ABSL_GUARDED_BY(mu_) = 0;
};

class FakeTapSimServer {
 public:
  FakeTapSimServer();
  ~FakeTapSimServer();

  FakeTapSim& service() { return service_; }
  std::string address() const;  // "127.0.0.1:PORT"
  std::unique_ptr<v1::TapSim::Stub> NewStub() const;

 private:
  FakeTapSim service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

// Canned data: a run of model C with `points` intensity points, a point
// summary, a sample, and events.
v1::Run MakeRun(int id, v1::Run::State state, int points = 3);
v1::PointSummary MakeSummary(int point);
v1::Sample MakeSample(int point, int64_t tap);
v1::WatchRunEvent SnapshotEvent(int64_t seq, const v1::Run& run, int tasks);
v1::WatchRunEvent ProgressEvent(int64_t seq, int task, int64_t taps_done, int64_t taps_total,
                                double taps_per_second = 0);
v1::WatchRunEvent SummaryEvent(int64_t seq, int point);
v1::WatchRunEvent RunEvent(int64_t seq, v1::Run run, v1::Run::State state);

}  // namespace tapsim::client::testing

#endif  // TAPSIM_CLIENT_TESTING_FAKE_TAPSIM_H_
