#include "client/testing/fake_tapsim.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"

namespace tapsim::client::testing {
namespace {

int Offset(const std::string& token) {
  int offset = 0;
  return absl::SimpleAtoi(token, &offset) ? offset : 0;
}

}  // namespace

void FakeTapSim::Record(const char* method, grpc::ServerContext* context) {
  Call call;
  call.method = method;
  const auto& metadata = context->client_metadata();
  if (auto it = metadata.find("tapsim-owner"); it != metadata.end()) {
    call.owner = std::string(it->second.data(), it->second.size());
  }
  const auto deadline = context->deadline();
  call.has_deadline = deadline != std::chrono::system_clock::time_point::max() &&
                      deadline - std::chrono::system_clock::now() < std::chrono::hours(24 * 365);
  call.deadline_seconds =
      std::chrono::duration<double>(deadline - std::chrono::system_clock::now()).count();
  absl::MutexLock lock(&mu_);
  calls_.push_back(call);
}

const v1::Run* FakeTapSim::Find(const std::string& name) const {
  for (const v1::Run& run : runs) {
    if (run.name() == name) return &run;
  }
  return nullptr;
}

std::vector<FakeTapSim::Call> FakeTapSim::calls() const {
  absl::MutexLock lock(&mu_);
  return calls_;
}
std::vector<v1::WatchRunRequest> FakeTapSim::watch_requests() const {
  absl::MutexLock lock(&mu_);
  return watch_requests_;
}
std::vector<v1::ListRunsRequest> FakeTapSim::list_requests() const {
  absl::MutexLock lock(&mu_);
  return list_requests_;
}
std::vector<v1::GetResultsRequest> FakeTapSim::results_requests() const {
  absl::MutexLock lock(&mu_);
  return results_requests_;
}
std::vector<v1::SubmitSweepRequest> FakeTapSim::submit_requests() const {
  absl::MutexLock lock(&mu_);
  return submit_requests_;
}

grpc::Status FakeTapSim::SubmitSweep(grpc::ServerContext* context,
                                     const v1::SubmitSweepRequest* request,
                                     v1::SubmitSweepResponse* response) {
  Record("SubmitSweep", context);
  {
    absl::MutexLock lock(&mu_);
    submit_requests_.push_back(*request);
  }
  if (!submit_error.ok()) return submit_error;
  *response->mutable_run() = MakeRun(42, v1::Run::QUEUED, request->spec().intensities_size());
  *response->mutable_run()->mutable_spec() = request->spec();
  response->set_existing(request->request_id() == "again");
  return grpc::Status::OK;
}

grpc::Status FakeTapSim::GetRun(grpc::ServerContext* context, const v1::GetRunRequest* request,
                                v1::Run* response) {
  Record("GetRun", context);
  const v1::Run* run = Find(request->name());
  if (run == nullptr) return grpc::Status(grpc::StatusCode::NOT_FOUND, "no run " + request->name());
  *response = *run;
  return grpc::Status::OK;
}

grpc::Status FakeTapSim::ListRuns(grpc::ServerContext* context, const v1::ListRunsRequest* request,
                                  v1::ListRunsResponse* response) {
  Record("ListRuns", context);
  {
    absl::MutexLock lock(&mu_);
    list_requests_.push_back(*request);
  }
  const int size =
      request->page_size() > 0 ? std::min(request->page_size(), max_list_page) : max_list_page;
  const int begin = Offset(request->page_token());
  const int end = std::min<int>(begin + size, runs.size());
  for (int i = begin; i < end; ++i) *response->add_runs() = runs[i];
  if (end < static_cast<int>(runs.size())) response->set_next_page_token(absl::StrCat(end));
  return grpc::Status::OK;
}

grpc::Status FakeTapSim::WatchRun(grpc::ServerContext* context, const v1::WatchRunRequest* request,
                                  grpc::ServerWriter<v1::WatchRunEvent>* writer) {
  Record("WatchRun", context);
  WatchScript script;
  {
    absl::MutexLock lock(&mu_);
    watch_requests_.push_back(*request);
    if (next_watch_ >= watch_scripts.size()) {
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no more scripted streams");
    }
    script = watch_scripts[next_watch_++];
  }
  for (const v1::WatchRunEvent& event : script.events) {
    if (!writer->Write(event)) return grpc::Status(grpc::StatusCode::CANCELLED, "gone");
  }
  if (script.block_until_cancelled) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!context->IsCancelled() && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
  }
  return script.end;
}

grpc::Status FakeTapSim::CancelRun(grpc::ServerContext* context,
                                   const v1::CancelRunRequest* request, v1::Run* response) {
  Record("CancelRun", context);
  const v1::Run* run = Find(request->name());
  if (run == nullptr) return grpc::Status(grpc::StatusCode::NOT_FOUND, "no run " + request->name());
  if (run->state() == v1::Run::SUCCEEDED || run->state() == v1::Run::FAILED ||
      run->state() == v1::Run::CANCELLED) {
    return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                        absl::StrCat(run->name(), " has already finished (",
                                     v1::Run::State_Name(run->state()), ")"));
  }
  *response = *run;
  response->set_state(v1::Run::CANCELLED);
  return grpc::Status::OK;
}

grpc::Status FakeTapSim::RetryRun(grpc::ServerContext* context, const v1::RetryRunRequest* request,
                                  v1::Run* response) {
  Record("RetryRun", context);
  const v1::Run* run = Find(request->name());
  if (run == nullptr) return grpc::Status(grpc::StatusCode::NOT_FOUND, "no run " + request->name());
  if (run->state() != v1::Run::FAILED && run->state() != v1::Run::CANCELLED) {
    return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                        absl::StrCat(run->name(), " is ", v1::Run::State_Name(run->state()),
                                     "; only a FAILED or CANCELLED run can be retried"));
  }
  *response = *run;
  response->set_state(run->taps_done() > 0 ? v1::Run::RUNNING : v1::Run::QUEUED);
  return grpc::Status::OK;
}

grpc::Status FakeTapSim::GetResults(grpc::ServerContext* context,
                                    const v1::GetResultsRequest* request,
                                    v1::GetResultsResponse* response) {
  Record("GetResults", context);
  {
    absl::MutexLock lock(&mu_);
    results_requests_.push_back(*request);
  }
  const v1::Run* run = Find(request->name());
  if (run == nullptr) return grpc::Status(grpc::StatusCode::NOT_FOUND, "no run " + request->name());
  *response->mutable_run() = *run;
  for (const v1::PointSummary& p : summaries[request->name()]) {
    if (!request->has_point() || p.point() == request->point().value()) *response->add_summaries() = p;
  }
  if (!request->include_samples()) return grpc::Status::OK;
  std::vector<v1::Sample> chosen;
  for (const v1::Sample& s : samples[request->name()]) {
    if (!request->has_point() || s.point() == request->point().value()) chosen.push_back(s);
  }
  const int size = request->page_size() > 0 ? request->page_size() : default_samples_page;
  const int begin = Offset(request->page_token());
  const int end = std::min<int>(begin + size, chosen.size());
  for (int i = begin; i < end; ++i) *response->add_samples() = chosen[i];
  if (end < static_cast<int>(chosen.size())) response->set_next_page_token(absl::StrCat(end));
  return grpc::Status::OK;
}

grpc::Status FakeTapSim::GetPacking(grpc::ServerContext* context,
                                    const v1::GetPackingRequest* request,
                                    v1::Packing* response) {
  Record("GetPacking", context);
  const v1::Run* run = Find(request->name());
  if (run == nullptr) return grpc::Status(grpc::StatusCode::NOT_FOUND, "no run " + request->name());
  if (request->point() < 0 || request->point() >= run->spec().intensities_size()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        absl::StrCat("point: must be in [0, ", run->spec().intensities_size() - 1,
                                     "], got ", request->point()));
  }
  auto of_run = packings.find(request->name());
  auto it = of_run == packings.end() ? std::map<int, std::string>::const_iterator()
                                     : of_run->second.find(request->point());
  if (of_run == packings.end() || it == of_run->second.end()) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        absl::StrCat(request->name(), " has no packing of point ",
                                     request->point(), " yet"));
  }
  response->set_run(request->name());
  response->set_point(request->point());
  response->set_format("extxyz");
  response->set_data(it->second);
  return grpc::Status::OK;
}

FakeTapSimServer::FakeTapSimServer() {
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
  builder.RegisterService(&service_);
  server_ = builder.BuildAndStart();
}

FakeTapSimServer::~FakeTapSimServer() {
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
}

std::string FakeTapSimServer::address() const { return absl::StrCat("127.0.0.1:", port_); }

std::unique_ptr<v1::TapSim::Stub> FakeTapSimServer::NewStub() const {
  return v1::TapSim::NewStub(grpc::CreateChannel(address(), grpc::InsecureChannelCredentials()));
}

v1::Run MakeRun(int id, v1::Run::State state, int points) {
  v1::Run run;
  run.set_name(absl::StrCat("runs/", id));
  v1::SweepSpec* s = run.mutable_spec();
  s->set_model(v1::SweepSpec::C);
  s->set_dim(2);
  s->set_particles(40);
  s->set_width(5);
  s->set_boundary(v1::SweepSpec::WALLS);
  s->set_intensity_kind(v1::SweepSpec::EPSILON);
  for (int p = 0; p < points; ++p) s->add_intensities(0.5 * (p + 1));
  s->set_equilibrate(1);
  s->set_average(3);
  s->set_every(1);
  s->set_seed(3);
  s->set_protocol(v1::SweepSpec::INDEPENDENT);
  s->set_label(absl::StrCat("label, ", id));
  run.set_label(s->label());
  run.add_tags("survey");
  run.set_owner("alice@lab");
  run.mutable_create_time()->set_seconds(1767225600 + id);  // 2026-01-01T00:00:00Z + id s
  run.set_state(state);
  run.set_taps_total(4 * points);
  run.set_taps_done(state == v1::Run::SUCCEEDED ? 4 * points : 0);
  run.set_spec_hash("abc123");
  return run;
}

v1::PointSummary MakeSummary(int point) {
  v1::PointSummary p;
  p.set_point(point);
  p.mutable_epsilon()->set_mean(0.5 * (point + 1));
  p.set_expansion(1 + 0.25 * (point + 1) * (point + 1));
  p.set_gamma(std::numeric_limits<double>::quiet_NaN());
  p.mutable_phi()->set_mean(0.1 + 0.2 + point);  // 0.30000000000000004: round-trip digits
  p.mutable_phi()->set_err(1.0 / 3e4);
  p.mutable_phi_half()->set_mean(0.8);
  for (v1::Estimate* e : {p.mutable_arches(), p.mutable_mean_arch_size(), p.mutable_in_arches()}) {
    e->set_mean(std::numeric_limits<double>::quiet_NaN());
    e->set_err(std::numeric_limits<double>::quiet_NaN());
  }
  p.set_samples(3);
  return p;
}

v1::Sample MakeSample(int point, int64_t tap) {
  v1::Sample s;
  s.set_point(point);
  s.set_tap(tap);
  s.set_epsilon(0.5 * (point + 1));
  s.set_phi(0.7 + tap / 3.0);
  s.set_phi_half(0.1 * tap);
  s.set_bed_height(10 + tap);
  s.set_arches(std::numeric_limits<double>::quiet_NaN());
  s.set_mean_arch_size(std::numeric_limits<double>::quiet_NaN());
  s.set_in_arches(std::numeric_limits<double>::quiet_NaN());
  s.set_deposition_sweeps(tap * 7);
  return s;
}

v1::WatchRunEvent SnapshotEvent(int64_t seq, const v1::Run& run, int tasks) {
  v1::WatchRunEvent e;
  e.set_seq(seq);
  *e.mutable_snapshot()->mutable_run() = run;
  for (int t = 0; t < tasks; ++t) {
    v1::TaskProgress* p = e.mutable_snapshot()->add_tasks();
    p->set_task(absl::StrCat(run.name(), "/tasks/", t));
    p->add_points(t);
    p->set_current_point(t);
    p->set_state(v1::Task::QUEUED);
    p->set_taps_total(4);
  }
  return e;
}

v1::WatchRunEvent ProgressEvent(int64_t seq, int task, int64_t taps_done, int64_t taps_total,
                                double taps_per_second) {
  v1::WatchRunEvent e;
  e.set_seq(seq);
  v1::TaskProgress* p = e.mutable_progress();
  p->set_task(absl::StrCat("runs/1/tasks/", task));
  p->add_points(task);
  p->set_current_point(task);
  p->set_state(v1::Task::LEASED);
  p->set_taps_done(taps_done);
  p->set_taps_total(taps_total);
  p->set_taps_per_second(taps_per_second);
  p->set_worker("node1:4121");
  return e;
}

v1::WatchRunEvent SummaryEvent(int64_t seq, int point) {
  v1::WatchRunEvent e;
  e.set_seq(seq);
  *e.mutable_summary() = MakeSummary(point);
  return e;
}

v1::WatchRunEvent RunEvent(int64_t seq, v1::Run run, v1::Run::State state) {
  v1::WatchRunEvent e;
  e.set_seq(seq);
  run.set_state(state);
  *e.mutable_run() = run;
  return e;
}

}  // namespace tapsim::client::testing
