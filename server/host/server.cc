#include "server/host/server.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "server/grpc/reflection_service.h"
#include "server/grpc/tapsim_service.h"
#include "server/grpc/worker_queue_service.h"
#include "server/store/sqlite_store.h"
#include "util/status_macros.h"
#include "wire/status_mapping.h"

namespace tapsim::server {
namespace {

constexpr absl::Duration kHealthInterval = absl::Seconds(2);
constexpr const char* kServices[] = {"", "tapsim.v1.TapSim", "tapsim.v1.WorkerQueue"};

// The gauges of /metrics, sampled from the core at each scrape.
std::vector<GaugeFamily> ServiceGauges(ServiceCore& core) {
  std::vector<GaugeFamily> out;
  const absl::Status health = core.CheckHealth();
  out.push_back({"tapsim_serving", "1 while the server takes work (database writable, not draining).",
                 "gauge", {{{}, health.ok() ? 1.0 : 0.0}}});
  absl::StatusOr<ServiceStats> stats = core.Stats();
  if (!stats.ok()) return out;
  GaugeFamily tasks{"tapsim_tasks", "Tasks by state, over every run in the database.", "gauge", {}};
  for (store::TaskState state : {store::TaskState::kQueued, store::TaskState::kLeased,
                                 store::TaskState::kSucceeded, store::TaskState::kFailed,
                                 store::TaskState::kCancelled}) {
    const auto it = stats->queue.tasks.find(state);
    tasks.samples.push_back({{{"state", std::string(store::TaskStateName(state))}},
                             it == stats->queue.tasks.end() ? 0.0 : static_cast<double>(it->second)});
  }
  out.push_back(std::move(tasks));
  out.push_back({"tapsim_workers", "Workers holding a lease now.", "gauge",
                 {{{}, static_cast<double>(stats->queue.workers)}}});
  // By identity (a token's user), never by worker id: an id names a host
  // and pid, and is the worker's to choose.
  GaugeFamily age{"tapsim_worker_heartbeat_age_seconds",
                  "Seconds since the workers of each identity holding a lease last heartbeat.",
                  "gauge", {}};
  const absl::Time now = absl::Now();
  for (const auto& [identity, last] : stats->queue.identities) {
    age.samples.push_back({{{"identity", identity}}, absl::ToDoubleSeconds(now - last)});
  }
  out.push_back(std::move(age));
  out.push_back({"tapsim_taps_per_second",
                 "Taps per second over the leased tasks, as their workers measure them.", "gauge",
                 {{{}, stats->taps_per_second}}});
  out.push_back({"tapsim_samples_stored_total", "Samples stored since the server started.",
                 "counter", {{{}, static_cast<double>(stats->samples_stored)}}});
  out.push_back({"tapsim_samples_duplicate_total",
                 "Retried samples acknowledged without storing them again, since the server started.",
                 "counter", {{{}, static_cast<double>(stats->samples_duplicate)}}});
  return out;
}

absl::StatusOr<std::string> ReadPem(absl::string_view option, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || text.str().find("-----BEGIN") == std::string::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat(option, " ", path, ": cannot read a PEM file there"));
  }
  return text.str();
}

// TLS credentials from the options' PEM files, or insecure ones.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentialsFor(
    const ServerOptions& o) {
  if (o.tls_cert_file.empty() && o.tls_key_file.empty()) {
    if (!o.tls_client_ca_file.empty()) {
      return absl::InvalidArgumentError("--tls-client-ca: needs --tls-cert and --tls-key");
    }
    return grpc::InsecureServerCredentials();
  }
  if (o.tls_cert_file.empty() || o.tls_key_file.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key: give both, or neither");
  }
  grpc::SslServerCredentialsOptions ssl(
      o.tls_client_ca_file.empty() ? GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE
                                   : GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  TAPSIM_ASSIGN_OR_RETURN(std::string cert, ReadPem("--tls-cert", o.tls_cert_file));
  TAPSIM_ASSIGN_OR_RETURN(std::string key, ReadPem("--tls-key", o.tls_key_file));
  ssl.pem_key_cert_pairs.push_back({key, cert});
  if (!o.tls_client_ca_file.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(ssl.pem_root_certs, ReadPem("--tls-client-ca", o.tls_client_ca_file));
  }
  return grpc::SslServerCredentials(ssl);
}

}  // namespace


absl::StatusOr<std::unique_ptr<TapsimServer>> TapsimServer::Start(ServerOptions options) {
  if (absl::Status st = BackupSchedule::Validate({.db_path = options.db_path,
                                                  .dir = options.backup_dir,
                                                  .every = options.backup_every,
                                                  .keep = options.backup_keep,
                                                  .log = nullptr});
      !st.ok()) {
    return st;
  }
  store::SqliteStore::Options store_options;
  store_options.max_attempts = options.max_attempts;
  store_options.max_lease_losses = options.max_lease_losses;
  store_options.max_bytes = options.db_max_bytes;
  store_options.log = options.log;
  auto store = store::SqliteStore::Open(options.db_path, store_options);
  if (!store.ok()) {
    return absl::Status(store.status().code(), absl::StrCat("--db ", options.db_path, ": ",
                                                            store.status().message()));
  }
  std::unique_ptr<TapsimServer> s(new TapsimServer());
  // The originals of the errors clients see redacted (wire/status_mapping.h).
  if (options.log) wire::SetErrorLog(options.log);
  // The string workers report too, so a run and its workers compare equal.
  if (options.service.code_version.empty()) {
    options.service.code_version = worker::WorkerCodeVersion();
  }
  // The embedded workers share one identity: its lease cap must let all of
  // them work.
  options.service.max_leases_per_identity =
      std::max(options.service.max_leases_per_identity, options.embedded_workers);
  s->options_ = std::move(options);
  store::TokenStore* tokens = store->get();
  s->auth_ = std::make_unique<Authenticator>(s->options_.require_tokens ? tokens : nullptr);
  s->core_ = std::make_unique<ServiceCore>(std::move(*store), s->options_.service);
  s->core_->Start();
  s->tapsim_service_ = std::make_unique<TapSimService>(s->core_.get(), &s->metrics_, s->auth_.get(),
                                                       s->options_.max_grpc_watches);
  s->worker_service_ = std::make_unique<WorkerQueueService>(s->core_.get(), s->auth_.get(),
                                                           &s->metrics_);

  grpc::EnableDefaultHealthCheckService(true);
  // --as-needed drops the reflection library unless something calls into it.
  if (s->options_.reflection) grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> creds =
      ServerCredentialsFor(s->options_);
  if (!creds.ok()) {
    s->core_->Shutdown();
    return creds.status();
  }
  grpc::ServerBuilder builder;
  if (!s->options_.listen.empty()) {
    builder.AddListeningPort(s->options_.listen, *creds, &s->port_);
  }
  // Workers ping idle channels (keepalive); allow it.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 5000);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, 0);
  builder.SetMaxReceiveMessageSize(64 << 20);  // checkpoints of big beds
  builder.RegisterService(s->tapsim_service_.get());
  builder.RegisterService(s->worker_service_.get());
  if (s->options_.reflection) {
    // v1 beside the library's v1alpha, listing the same services.
    s->reflection_v1_ = std::make_unique<ReflectionV1Service>(std::vector<std::string>{
        "tapsim.v1.TapSim", "tapsim.v1.WorkerQueue", "grpc.health.v1.Health",
        "grpc.reflection.v1alpha.ServerReflection", "grpc.reflection.v1.ServerReflection"});
    builder.RegisterService(s->reflection_v1_.get());
  }
  s->server_ = builder.BuildAndStart();
  if (s->server_ == nullptr || (!s->options_.listen.empty() && s->port_ == 0)) {
    s->core_->Shutdown();
    return absl::UnavailableError(absl::StrCat(
        "--listen ", s->options_.listen,
        ": cannot listen there (address in use, or not an address of this host?)"));
  }
  if (!s->options_.http_listen.empty()) {
    RestOptions rest;
    rest.listen = s->options_.http_listen;
    rest.metrics = &s->metrics_;
    rest.auth = s->auth_.get();
    rest.tls_cert_file = s->options_.tls_cert_file;
    rest.tls_key_file = s->options_.tls_key_file;
    rest.files = s->options_.web_files;
    rest.reports_dir = s->options_.reports_dir;
    rest.allowed_hosts = s->options_.http_allowed_hosts;
    rest.max_watch_streams = s->options_.max_sse_watches;
    rest.gauges = [core = s->core_.get()] { return ServiceGauges(*core); };
    absl::StatusOr<std::unique_ptr<RestServer>> started =
        RestServer::Start(s->core_.get(), std::move(rest));
    if (!started.ok()) {
      s->server_->Shutdown();
      s->core_->Shutdown();
      return started.status();
    }
    s->rest_ = std::move(*started);
  }
  s->SetServing(s->core_->CheckHealth().ok());
  s->health_ = std::thread([p = s.get()] { p->HealthLoop(); });
  if (!s->options_.backup_dir.empty()) {
    s->backups_ = std::make_unique<BackupSchedule>(BackupScheduleOptions{
        .db_path = s->options_.db_path,
        .dir = s->options_.backup_dir,
        .every = s->options_.backup_every,
        .keep = s->options_.backup_keep,
        .log = s->options_.log});
    s->backups_->Start();
  }
  if (s->options_.embedded_workers > 0) {
    worker::WorkerOptions wo = s->options_.worker;
    wo.slots = s->options_.embedded_workers;
    if (wo.worker_id.empty()) wo.worker_id = "embedded";
    // In-process workers hold a worker token that lives in this process only.
    absl::StatusOr<std::string> token = s->auth_->AddProcessToken({"embedded", Role::kWorker});
    if (!token.ok()) return token.status();
    wo.token = *token;
    s->workers_ = std::make_unique<worker::Worker>(
        s->server_->InProcessChannel(worker::WorkerChannelArguments()), wo);
    s->workers_->Start();
  }
  s->Log(absl::StrCat("tapsim-server ", s->options_.service.code_version, ": database ",
                      s->options_.db_path, s->port_ > 0 ? absl::StrCat(", listening on port ", s->port_) : "",
                      s->rest_ ? absl::StrCat(", REST and dashboard on http port ", s->rest_->port())
                               : "",
                      s->options_.embedded_workers > 0
                          ? absl::StrCat(", ", s->options_.embedded_workers, " embedded workers")
                          : ""));
  return s;
}

TapsimServer::~TapsimServer() { Shutdown(); }

absl::StatusOr<std::string> TapsimServer::LocalUserToken(absl::string_view user) {
  return auth_->AddProcessToken(Principal{std::string(user), Role::kAdmin});
}

std::shared_ptr<grpc::Channel> TapsimServer::InProcessChannel() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  return server_->InProcessChannel(args);
}

void TapsimServer::SetServing(bool serving) {
  serving_ = serving;
  grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService();
  if (health == nullptr) return;
  for (const char* name : kServices) health->SetServingStatus(name, serving);
}

void TapsimServer::HealthLoop() {
  while (!stop_health_.WaitForNotificationWithTimeout(kHealthInterval)) {
    const absl::Status st = core_->CheckHealth();
    if (st.ok() != serving_) {
      Log(st.ok() ? std::string("health: SERVING again")
                  : absl::StrCat("health: NOT_SERVING: ", st.message()));
      SetServing(st.ok());
    }
  }
}

void TapsimServer::Shutdown(absl::Duration grace) {
  {
    absl::MutexLock lock(&mu_);
    if (shut_down_) return;
    shut_down_ = true;
  }
  Log("shutting down: no more leases; workers release their tasks");
  stop_health_.Notify();
  if (health_.joinable()) health_.join();
  if (backups_) backups_->Stop();  // waits for a backup in progress
  SetServing(false);
  core_->Drain();
  if (workers_) {
    workers_->Shutdown();
    workers_->Wait();
  }
  // Remote workers hear of the drain at their next heartbeat and give their
  // tasks back (FailTask RELEASED) while the server still takes their calls.
  // (In-process only, there are none: the embedded ones have released theirs.)
  const absl::Time until = absl::Now() + options_.drain_timeout;
  bool logged = false;
  while (!options_.listen.empty()) {
    const absl::StatusOr<int> leased = core_->LeasedTasks();
    if (!leased.ok() || *leased == 0) break;
    if (absl::Now() >= until) {
      Log(absl::StrCat(*leased, " tasks still leased after ",
                       absl::FormatDuration(options_.drain_timeout),
                       "; they are requeued when their leases expire"));
      break;
    }
    if (!logged) {
      Log(absl::StrCat("waiting for ", *leased, " leased tasks to be checkpointed and released"));
      logged = true;
    }
    absl::SleepFor(absl::Milliseconds(50));
  }
  server_->Shutdown(std::chrono::system_clock::now() + absl::ToChronoMilliseconds(grace));
  if (rest_) rest_->Stop();
  core_->Shutdown();
  Log("stopped");
  if (options_.log) wire::SetErrorLog(nullptr);  // options_.log may not outlive this
}

}  // namespace tapsim::server
