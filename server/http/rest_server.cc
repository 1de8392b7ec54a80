#include "server/http/rest_server.h"

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/synchronization/mutex.h"
#include "report/plot.h"
#include "report/results_format.h"
#include "google/protobuf/empty.pb.h"
#include "google/protobuf/struct.pb.h"
#include "server/api.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/json.h"
#include "server/record_convert.h"
#include "wire/status_mapping.h"
#include "util/format.h"
#include "util/status_macros.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim::server {
namespace pb = ::tapsim::v1;
namespace {

constexpr const char* kJson = "application/json; charset=utf-8";
// The dashboard keeps its token in this HttpOnly, SameSite=Strict cookie.
constexpr absl::string_view kTokenCookie = "tapsim_token";
// A watch stream with nothing to say sends a comment this often, so proxies
// keep it open and a gone client is noticed.
constexpr absl::Duration kKeepalive = absl::Seconds(15);

// The field an error message names: our messages start "field: ..." (or
// "body JSON: field.path: ..." for a parse error). Empty when none.
std::string ErrorField(absl::string_view message) {
  absl::ConsumePrefix(&message, "body JSON: ");
  const size_t colon = message.find(": ");
  if (colon == absl::string_view::npos || colon == 0 || colon > 64) return "";
  const absl::string_view field = message.substr(0, colon);
  for (char c : field) {
    if (!absl::ascii_isalnum(c) && c != '_' && c != '.' && c != '[' && c != ']' && c != '-') {
      return "";
    }
  }
  return std::string(field);
}

std::string ErrorJson(const absl::Status& status) {
  std::string out = absl::StrCat("{\"error\":{\"code\":", wire::HttpStatusCode(status.code()),
                                 ",\"status\":", JsonQuote(absl::StatusCodeToString(status.code())),
                                 ",\"message\":", JsonQuote(status.message()));
  const std::string field = ErrorField(status.message());
  if (!field.empty()) absl::StrAppend(&out, ",\"field\":", JsonQuote(field));
  return out + "}}";
}

// The value of cookie `name` in the request's Cookie header, or "".
std::string CookieValue(const httplib::Request& req, absl::string_view name) {
  for (absl::string_view part : absl::StrSplit(req.get_header_value("Cookie"), ';')) {
    part = absl::StripAsciiWhitespace(part);
    if (absl::ConsumePrefix(&part, name) && absl::ConsumePrefix(&part, "=")) {
      return std::string(part);
    }
  }
  return "";
}

void SendError(httplib::Response& res, const absl::Status& status) {
  res.status = wire::HttpStatusCode(status.code());
  res.set_content(ErrorJson(status), kJson);
}

void SendJson(httplib::Response& res, const google::protobuf::Message& message) {
  res.status = 200;
  res.set_content(wire::MessageToJson(message, /*indent=*/false), kJson);
}


// Query parameters: each route names the ones it takes (camelCase as in the
// JSON mapping; the proto's snake_case names are accepted too).
class Query {
 public:
  // From the request target alone: httplib also files a form-encoded body
  // under params, and our bodies are JSON whatever their content type says.
  explicit Query(const httplib::Request& req) {
    const size_t q = req.target.find('?');
    if (q == std::string::npos) return;
    for (absl::string_view pair :
         absl::StrSplit(absl::string_view(req.target).substr(q + 1), '&', absl::SkipEmpty())) {
      const size_t eq = pair.find('=');
      params_.emplace(Decode(pair.substr(0, eq)),
                      eq == absl::string_view::npos ? "" : Decode(pair.substr(eq + 1)));
    }
  }

  // INVALID_ARGUMENT naming the first parameter not in `known`.
  absl::Status Only(std::initializer_list<const char*> known) const {
    std::set<std::string> ok;
    for (const char* k : known) {
      ok.insert(k);
      ok.insert(SnakeCase(k));
    }
    for (const auto& [name, value] : params_) {
      if (ok.count(name) == 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            name, ": unknown query parameter (this resource takes: ", absl::StrJoin(known, ", "),
            ")"));
      }
    }
    return absl::OkStatus();
  }

  std::optional<std::string> Get(const char* name) const {
    for (const std::string& n : {std::string(name), SnakeCase(name)}) {
      if (auto it = params_.find(n); it != params_.end()) return it->second;
    }
    return std::nullopt;
  }

  absl::StatusOr<std::optional<int64_t>> Int(const char* name) const {
    const std::optional<std::string> v = Get(name);
    if (!v) return std::optional<int64_t>();
    int64_t out = 0;
    if (!absl::SimpleAtoi(*v, &out)) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": must be an integer, got '", *v, "'"));
    }
    return std::optional<int64_t>(out);
  }

  absl::StatusOr<bool> Bool(const char* name) const {
    const std::optional<std::string> v = Get(name);
    if (!v) return false;
    if (*v == "true" || *v == "1") return true;
    if (*v == "false" || *v == "0") return false;
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": must be true or false, got '", *v, "'"));
  }

  // "json" (the default) or "csv".
  absl::StatusOr<bool> Csv() const {
    const std::string v = Get("format").value_or("json");
    if (v == "json") return false;
    if (v == "csv") return true;
    return absl::InvalidArgumentError(absl::StrCat("format: must be json or csv, got '", v, "'"));
  }

 private:
  static std::string SnakeCase(absl::string_view camel) {
    std::string out;
    for (char c : camel) {
      if (absl::ascii_isupper(c)) {
        out += '_';
        out += absl::ascii_tolower(c);
      } else {
        out += c;
      }
    }
    return out;
  }
  // Percent-decoding, and '+' as a space.
  static std::string Decode(absl::string_view text) {
    std::string out;
    for (size_t i = 0; i < text.size(); ++i) {
      int hi = 0, lo = 0;
      if (text[i] == '%' && i + 2 < text.size() && HexDigit(text[i + 1], &hi) &&
          HexDigit(text[i + 2], &lo)) {
        out += static_cast<char>(hi * 16 + lo);
        i += 2;
      } else {
        out += text[i] == '+' ? ' ' : text[i];
      }
    }
    return out;
  }
  static bool HexDigit(char c, int* v) {
    if (c >= '0' && c <= '9')
      *v = c - '0';
    else if (c >= 'a' && c <= 'f')
      *v = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F')
      *v = c - 'A' + 10;
    else
      return false;
    return true;
  }
  std::multimap<std::string, std::string> params_;
};

absl::StatusOr<int32_t> Int32(int64_t v, const char* name) {
  if (v < 0 || v > INT32_MAX) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": must be 0 to ", INT32_MAX, ", got ", v));
  }
  return static_cast<int32_t>(v);
}

std::string RunPath(const httplib::Request& req) {
  return absl::StrCat("runs/", req.matches[1].str());
}

// A body that must be empty or "{}" (POST actions on a run).
absl::Status EmptyBody(const httplib::Request& req) {
  if (req.body.empty()) return absl::OkStatus();
  google::protobuf::Empty empty;
  return wire::MessageFromJson(req.body, "body", &empty);
}

const char* EventName(const pb::WatchRunEvent& e) {
  switch (e.event_case()) {
    case pb::WatchRunEvent::kSnapshot:
      return "snapshot";
    case pb::WatchRunEvent::kProgress:
      return "progress";
    case pb::WatchRunEvent::kSamples:
      return "samples";
    case pb::WatchRunEvent::kSummary:
      return "summary";
    case pb::WatchRunEvent::kRun:
      return "run";
    case pb::WatchRunEvent::EVENT_NOT_SET:
      break;
  }
  return "message";
}

}  // namespace

absl::StatusOr<Principal> RestServer::Caller(const httplib::Request& req) const {
  if (options_.auth == nullptr) return Principal{"anonymous", Role::kAdmin};
  const std::string header = req.get_header_value("Authorization");
  if (!header.empty()) return options_.auth->Authenticate(header);
  // The dashboard's HttpOnly cookie.
  const std::string cookie = CookieValue(req, kTokenCookie);
  if (!cookie.empty()) return options_.auth->Authenticate(absl::StrCat("Bearer ", cookie));
  return options_.auth->Authenticate("");
}

RestServer::RestServer(ServiceCore* core, RestOptions options)
    : core_(core), options_(std::move(options)) {
  if (options_.tls_cert_file.empty()) {
    http_ = std::make_unique<httplib::Server>();
  } else {
    http_ = std::make_unique<httplib::SSLServer>(options_.tls_cert_file.c_str(),
                                                 options_.tls_key_file.c_str());
  }
}

RestServer::~RestServer() { Stop(); }

absl::StatusOr<std::unique_ptr<RestServer>> RestServer::Start(ServiceCore* core,
                                                              RestOptions options) {
  std::unique_ptr<RestServer> s(new RestServer(core, std::move(options)));
  const std::string& listen = s->options_.listen;
  const size_t colon = listen.rfind(':');
  int port = -1;
  if (colon == std::string::npos || !absl::SimpleAtoi(listen.substr(colon + 1), &port) ||
      port < 0 || port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("--http: '", listen, "' is not HOST:PORT (e.g. 127.0.0.1:8080)"));
  }
  if (!s->http_->is_valid()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--tls-cert ", s->options_.tls_cert_file, " / --tls-key ", s->options_.tls_key_file,
        ": cannot load the certificate and its key for HTTPS (PEM files, the key unencrypted)"));
  }
  std::string host = listen.substr(0, colon);
  if (host.empty()) host = "127.0.0.1";
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  s->Routes();
  s->http_->set_payload_max_length(s->options_.max_body_bytes);
  // A thread per open watch stream, and more for the short calls beside them.
  s->http_->new_task_queue = [] { return new httplib::ThreadPool(32); };
  if (port == 0) {
    s->port_ = s->http_->bind_to_any_port(host);
  } else if (s->http_->bind_to_port(host, port)) {
    s->port_ = port;
  }
  if (s->port_ <= 0) {
    return absl::UnavailableError(
        absl::StrCat("--http ", listen,
                     ": cannot listen there (address in use, or not an address of this host?)"));
  }
  s->thread_ = std::thread([p = s.get()] { p->http_->listen_after_bind(); });
  return s;
}

void RestServer::Stop() {
  if (stopping_.exchange(true)) return;
  http_->stop();
  if (thread_.joinable()) thread_.join();
}

void RestServer::Routes() {
  httplib::Server& http = *http_;
  Metrics* metrics = options_.metrics;
  // Every route: timed, counted, and its absl::Status turned into a JSON error.
  using Handler = std::function<absl::Status(const httplib::Request&, httplib::Response&)>;
  auto route = [metrics](std::string name, Handler handler) {
    return [metrics, name = std::move(name), handler = std::move(handler)](
               const httplib::Request& req, httplib::Response& res) {
      Metrics::Timer timer(metrics, "http", name);
      const absl::Status st = handler(req, res);
      if (!st.ok()) SendError(res, st);
      timer.Done(absl::StrCat(res.status));
    };
  };

  http.Post("/v1/runs", route("POST /v1/runs", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
              TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
              if (req.body.empty()) {
                return absl::InvalidArgumentError(
                    "body: a SubmitSweepRequest in JSON ({\"spec\": {...}}) is required");
              }
              pb::SubmitSweepRequest request;
              TAPSIM_RETURN_IF_ERROR(wire::MessageFromJson(req.body, "body", &request));
              TAPSIM_ASSIGN_OR_RETURN(pb::SubmitSweepResponse resp,
                                      api::SubmitSweep(*core_, request, who));
              SendJson(res, resp);
              return absl::OkStatus();
            }));

  http.Get("/v1/runs", route("GET /v1/runs", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
             const Query q(req);
             TAPSIM_RETURN_IF_ERROR(q.Only({"filter", "pageSize", "pageToken"}));
             pb::ListRunsRequest request;
             request.set_filter(q.Get("filter").value_or(""));
             request.set_page_token(q.Get("pageToken").value_or(""));
             TAPSIM_ASSIGN_OR_RETURN(std::optional<int64_t> size, q.Int("pageSize"));
             if (size) {
               TAPSIM_ASSIGN_OR_RETURN(int32_t s, Int32(*size, "pageSize"));
               request.set_page_size(s);
             }
             TAPSIM_ASSIGN_OR_RETURN(pb::ListRunsResponse resp, api::ListRuns(*core_, request, who));
             SendJson(res, resp);
             return absl::OkStatus();
           }));

  http.Get(R"(/v1/runs/(\d+))", route("GET /v1/runs/{id}", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
             TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
             TAPSIM_ASSIGN_OR_RETURN(pb::Run run, api::GetRun(*core_, RunPath(req), who));
             SendJson(res, run);
             return absl::OkStatus();
           }));

  http.Post(R"(/v1/runs/(\d+):cancel)",
            route("POST /v1/runs/{id}:cancel", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
              TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
              TAPSIM_RETURN_IF_ERROR(EmptyBody(req));
              TAPSIM_ASSIGN_OR_RETURN(pb::Run run, api::CancelRun(*core_, RunPath(req), who));
              SendJson(res, run);
              return absl::OkStatus();
            }));

  http.Post(R"(/v1/runs/(\d+):retry)",
            route("POST /v1/runs/{id}:retry", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
              TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
              TAPSIM_RETURN_IF_ERROR(EmptyBody(req));
              TAPSIM_ASSIGN_OR_RETURN(pb::Run run, api::RetryRun(*core_, RunPath(req), who));
              SendJson(res, run);
              return absl::OkStatus();
            }));

  http.Get(R"(/v1/runs/(\d+)/points)",
           route("GET /v1/runs/{id}/points", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
             const Query q(req);
             TAPSIM_RETURN_IF_ERROR(q.Only({"format"}));
             TAPSIM_ASSIGN_OR_RETURN(bool csv, q.Csv());
             pb::GetResultsRequest request;
             request.set_name(RunPath(req));
             TAPSIM_ASSIGN_OR_RETURN(pb::GetResultsResponse resp, api::GetResults(*core_, request, who));
             if (!csv) {
               SendJson(res, resp);
               return absl::OkStatus();
             }
             std::vector<sim::PointSummary> points;
             for (const pb::PointSummary& p : resp.summaries()) points.push_back(wire::FromProto(p));
             res.set_content(report::SummaryCsv(points), "text/csv; charset=utf-8");
             return absl::OkStatus();
           }));

  http.Get(
      R"(/v1/runs/(\d+)/samples)",
      route("GET /v1/runs/{id}/samples", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
        const Query q(req);
        TAPSIM_RETURN_IF_ERROR(q.Only({"point", "pageSize", "pageToken", "format"}));
        TAPSIM_ASSIGN_OR_RETURN(bool csv, q.Csv());
        pb::GetResultsRequest request;
        request.set_name(RunPath(req));
        request.set_include_samples(true);
        TAPSIM_ASSIGN_OR_RETURN(std::optional<int64_t> point, q.Int("point"));
        if (point) {
          TAPSIM_ASSIGN_OR_RETURN(int32_t p, Int32(*point, "point"));
          request.set_point(p);
        }
        TAPSIM_ASSIGN_OR_RETURN(std::optional<int64_t> size, q.Int("pageSize"));
        if (size) {
          TAPSIM_ASSIGN_OR_RETURN(int32_t s, Int32(*size, "pageSize"));
          request.set_page_size(s);
        }
        request.set_page_token(q.Get("pageToken").value_or(""));
        if (!csv) {
          TAPSIM_ASSIGN_OR_RETURN(pb::GetResultsResponse resp, api::GetResults(*core_, request, who));
          resp.clear_run();
          resp.clear_summaries();
          SendJson(res, resp);
          return absl::OkStatus();
        }
        // CSV: every sample from the page token on, in one file.
        std::vector<sim::Sample> samples;
        do {
          TAPSIM_ASSIGN_OR_RETURN(pb::GetResultsResponse resp, api::GetResults(*core_, request, who));
          for (const pb::Sample& s : resp.samples()) samples.push_back(wire::FromProto(s));
          request.set_page_token(resp.next_page_token());
        } while (!request.page_token().empty());
        res.set_content(report::SamplesCsv(samples), "text/csv; charset=utf-8");
        return absl::OkStatus();
      }));

  http.Get(R"(/v1/runs/(\d+)/packings/(\d+))",
           route("GET /v1/runs/{id}/packings/{point}", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
             TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
             pb::GetPackingRequest request;
             request.set_name(RunPath(req));
             int point = 0;
             if (!absl::SimpleAtoi(req.matches[2].str(), &point)) {
               return absl::InvalidArgumentError(
                   absl::StrCat("point: '", req.matches[2].str(), "' is not a point index"));
             }
             request.set_point(point);
             TAPSIM_ASSIGN_OR_RETURN(pb::Packing packing, api::GetPacking(*core_, request, who));
             res.set_header("Content-Disposition",
                            absl::StrCat("inline; filename=\"run-", req.matches[1].str(), "-point-",
                                         point, ".xyz\""));
             res.set_content(packing.data(), "text/plain; charset=utf-8");
             return absl::OkStatus();
           }));

  http.Get(R"(/v1/runs/(\d+)/plot\.(svg|png))",
           route("GET /v1/runs/{id}/plot", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
             TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
             TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(RunPath(req)));
             TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, core_->GetRun(id));
             TAPSIM_ASSIGN_OR_RETURN(wire::SubmittedSpec spec, core_->SpecOf(run));
             TAPSIM_ASSIGN_OR_RETURN(std::vector<sim::PointSummary> points,
                                     core_->GetSummaries(id));
             const std::string format = req.matches[2].str();
             TAPSIM_ASSIGN_OR_RETURN(
                 std::string bytes,
                 report::RenderFigure(report::ResultsFigure(spec.spec, points), format));
             res.set_content(bytes, format == "svg" ? "image/svg+xml" : "image/png");
             return absl::OkStatus();
           }));

  http.Get(R"(/v1/runs/(\d+):watch)", [this, metrics](const httplib::Request& req,
                                                      httplib::Response& res) {
    auto timer = std::make_shared<Metrics::Timer>(metrics, "http", "GET /v1/runs/{id}:watch");
    const absl::Status st = [&]() -> absl::Status {
      const Query q(req);
      TAPSIM_RETURN_IF_ERROR(q.Only({"afterSeq", "includeSamples"}));
      TAPSIM_ASSIGN_OR_RETURN(std::optional<int64_t> after, q.Int("afterSeq"));
      TAPSIM_ASSIGN_OR_RETURN(bool samples, q.Bool("includeSamples"));
      // An EventSource that reconnects says where it stopped.
      const std::string last = req.get_header_value("Last-Event-ID");
      int64_t after_seq = after.value_or(0);
      if (!last.empty() && !absl::SimpleAtoi(last, &after_seq)) {
        return absl::InvalidArgumentError(
            absl::StrCat("Last-Event-ID: '", last, "' is not an event id"));
      }
      if (after_seq < 0) return absl::InvalidArgumentError("afterSeq: must be >= 0");
      TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
      TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kWatchRun));
      TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(RunPath(req)));
      TAPSIM_ASSIGN_OR_RETURN(std::unique_ptr<RunWatch> w, core_->Watch(id, after_seq, samples));
      std::shared_ptr<RunWatch> watch(std::move(w));
      auto last_write = std::make_shared<absl::Time>(absl::Now());
      res.set_header("Cache-Control", "no-cache");
      res.set_chunked_content_provider(
          "text/event-stream",
          [this, watch, id, last_write](size_t, httplib::DataSink& sink) {
            auto send = [&](const std::string& frame) {
              *last_write = absl::Now();
              return sink.write(frame.data(), frame.size());
            };
            if (watch->done()) {
              sink.done();
              return true;
            }
            if (stopping_.load() || core_->draining()) {
              // The client reconnects (Last-Event-ID) to the restarted server.
              send(
                  "event: error\ndata: {\"error\":{\"code\":503,\"status\":"
                  "\"UNAVAILABLE\",\"message\":\"the server is shutting down; watch "
                  "again\"}}\n\n");
              sink.done();
              return true;
            }
            absl::StatusOr<std::vector<WatchUpdate>> updates =
                watch->Next(absl::Now() + options_.watch_poll);
            if (!updates.ok()) {
              httplib::Response error;
              SendError(error, updates.status());
              send(absl::StrCat("event: error\ndata: ", error.body, "\n\n"));
              sink.done();
              return true;
            }
            for (const WatchUpdate& u : *updates) {
              absl::StatusOr<pb::WatchRunEvent> event = WatchUpdateToProto(*core_, id, u);
              if (!event.ok()) {
                httplib::Response error;
                SendError(error, event.status());
                send(absl::StrCat("event: error\ndata: ", error.body, "\n\n"));
                sink.done();
                return true;
              }
              if (!send(absl::StrCat("id: ", event->seq(), "\nevent: ", EventName(*event),
                                     "\ndata: ", wire::MessageToJson(*event, false), "\n\n"))) {
                return false;  // the client went away
              }
            }
            if (updates->empty() && absl::Now() - *last_write > kKeepalive) {
              return send(": keepalive\n\n");
            }
            return true;
          },
          [timer](bool) { timer->Done("200"); });
      return absl::OkStatus();
    }();
    if (!st.ok()) {
      SendError(res, st);
      timer->Done(absl::StrCat(res.status));
    }
  });

  http.Get("/healthz", route("GET /healthz", [this](const auto& req, auto& res) {
             TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
             const absl::Status health = core_->CheckHealth();
             google::protobuf::Struct body;
             auto& f = *body.mutable_fields();
             f["status"].set_string_value(health.ok() ? "SERVING" : "NOT_SERVING");
             if (!health.ok()) f["message"].set_string_value(std::string(health.message()));
             res.status = health.ok() ? 200 : 503;
             res.set_content(wire::MessageToJson(body, false), kJson);
             return absl::OkStatus();
           }));

  http.Get("/metrics", route("GET /metrics", [this](const auto& req, auto& res) {
              TAPSIM_ASSIGN_OR_RETURN(const Principal who, Caller(req));
              TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kMetrics));
             TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
             std::vector<GaugeFamily> gauges;
             if (options_.gauges) gauges = options_.gauges();
             const std::string text = options_.metrics != nullptr ? options_.metrics->Render(gauges)
                                                                  : Metrics().Render(gauges);
             res.set_content(text, "text/plain; version=0.0.4; charset=utf-8");
             return absl::OkStatus();
           }));

  for (const StaticFile& file : options_.files) {
    http.Get(file.path, [file](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(file.data.data(), file.data.size(), file.content_type.c_str());
    });
  }

  // Unrouted requests and httplib's own refusals (413, 400) get JSON errors too.
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [metrics](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        absl::StatusCode code = absl::StatusCode::kNotFound;
        std::string message = absl::StrCat("no such resource: ", req.method, " ", req.path);
        if (res.status == 413) {
          code = absl::StatusCode::kResourceExhausted;
          message = "body: the request is larger than the server accepts";
        } else if (res.status == 400) {
          code = absl::StatusCode::kInvalidArgument;
          message = "malformed HTTP request";
        }
        const int http_status = res.status;
        SendError(res, absl::Status(code, message));
        res.status = http_status == 413 || http_status == 400 ? http_status : 404;
        if (metrics != nullptr) metrics->Record("http", "unmatched", absl::StrCat(res.status), {});
        return httplib::Server::HandlerResponse::Handled;
      }));
}

}  // namespace tapsim::server
