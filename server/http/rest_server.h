// The REST/JSON face of the TapSim API (cpp-httplib), over the same calls as
// the gRPC service (server/api.h). Bodies are protobuf's JSON mapping of the
// messages of tapsim.proto; errors are
//   {"error": {"code": 400, "status": "INVALID_ARGUMENT", "message": "...", "field": "..."}}
// with the HTTP status from status_mapping (the one mapping place).
//
//   POST /v1/runs                       SubmitSweepRequest -> SubmitSweepResponse
//   GET  /v1/runs                       ?filter=&pageSize=&pageToken= -> ListRunsResponse
//   GET  /v1/runs/{id}                  -> Run
//   POST /v1/runs/{id}:cancel           -> Run
//   POST /v1/runs/{id}:retry            -> Run
//   GET  /v1/runs/{id}/points           ?format=json|csv -> {run, summaries} or the summary CSV
//   GET  /v1/runs/{id}/samples          ?point=&pageSize=&pageToken=&format=json|csv
//   GET  /v1/runs/{id}/packings/{point} -> the extended XYZ text
//   GET  /v1/runs/{id}/plot.svg|png     -> phi (and arches) against epsilon
//   GET  /v1/runs/{id}:watch            ?afterSeq=&includeSamples= -> server-sent events
//                                       (at most max_watch_streams at once; then 429)
//   GET  /reports/                      -> {"reports": [{name, scale, created, index}]}
//   GET  /reports/{name}/{file}         a report's index.html, report.md, report.json or
//                                       figN.png|svg|pdf (report_files.h; --reports-dir),
//                                       under a policy with no script (kReportCsp)
//   POST /v1/session                    {"token"} -> the dashboard's cookie (session.h)
//   DELETE /v1/session                  -> the cookie cleared
//   GET  /healthz, GET /metrics, GET / and /static/... (the dashboard)
//
// The caller is named by its `Authorization: Bearer <token>` header or the
// dashboard's tapsim_token cookie (http_auth.h). Before any route, requests
// from browsers on other sites are refused (http_guard.h): a Host that is not
// a name of this server (DNS rebinding) and a foreign Origin on POST, PUT,
// PATCH and DELETE get 403, a body that is not application/json 415. Every
// response carries a Content-Security-Policy (the dashboard's own files
// only, no inline script, no framing), nosniff, no referrer, X-Frame-Options.
#ifndef TAPSIM_SERVER_HTTP_REST_SERVER_H_
#define TAPSIM_SERVER_HTTP_REST_SERVER_H_

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "server/auth.h"
#include "server/metrics.h"
#include "server/service_core.h"
#include "server/watch_slots.h"

namespace httplib {
class Server;
struct Request;
}

namespace tapsim::server {
namespace internal {
class ReportsDir;
}

// A static file of the dashboard, served at `path` ("/" for index.html).
struct StaticFile {
  std::string path, content_type;
  absl::string_view data;  // not owned; lives as long as the server
};

// Threads of the REST face's pool beyond its watch streams: for everything
// else (submits, reads, /healthz, the dashboard's files).
inline constexpr int kShortCallThreads = 16;

struct RestOptions {
  // HOST:PORT; port 0: the OS picks (see RestServer::port()).
  std::string listen = "127.0.0.1:0";
  // Request bodies larger than this get 413.
  size_t max_body_bytes = 1 << 20;
  // A watch stream checks for events (and for the server stopping) this often.
  absl::Duration watch_poll = absl::Milliseconds(250);
  // Watch streams open at once (each holds a thread while open); one more
  // gets 429 with Retry-After. The pool has this many threads and
  // kShortCallThreads more, so the short calls always find one. 0: no cap
  // (and a pool of 32, which enough watches fill).
  int max_watch_streams = 16;
  // Gauges sampled at each scrape of /metrics (may be empty).
  std::function<std::vector<GaugeFamily>()> gauges;
  Metrics* metrics = nullptr;  // request counts and latencies; may be null
  // Names each caller from its `Authorization: Bearer <token>` header (or
  // the dashboard's tapsim_token cookie); null: every caller is an
  // anonymous admin (tapsim-server --no-auth). Not owned.
  const Authenticator* auth = nullptr;
  // PEM files: serve HTTPS with this certificate and key (both or neither).
  std::string tls_cert_file, tls_key_file;
  // Host names clients may use besides the listen address (and, on
  // loopback, localhost): tapsim-server --http-allowed-host.
  std::vector<std::string> allowed_hosts;
  std::vector<StaticFile> files;
  // The folder of `tapsim reproduce`'s reports, served at /reports/ (an
  // existing directory, or Start() fails); empty: those routes answer 404.
  std::string reports_dir;
};

class RestServer {
 public:
  // Binds and starts serving on a thread of its own. UNAVAILABLE when the
  // address cannot be bound.
  static absl::StatusOr<std::unique_ptr<RestServer>> Start(ServiceCore* core, RestOptions options);
  RestServer(const RestServer&) = delete;
  RestServer& operator=(const RestServer&) = delete;
  ~RestServer();  // Stop()

  int port() const { return port_; }
  // Ends open watch streams, stops accepting and joins. Idempotent.
  void Stop();

 private:
  RestServer(ServiceCore* core, RestOptions options);
  void Routes();

  ServiceCore* const core_;
  const RestOptions options_;
  std::unique_ptr<httplib::Server> http_;
  WatchSlots watch_slots_;  // before the routes that hold its slots
  std::unique_ptr<internal::ReportsDir> reports_;  // null without reports_dir
  std::thread thread_;
  int port_ = 0;
  std::atomic<bool> stopping_{false};
};

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_HTTP_REST_SERVER_H_
