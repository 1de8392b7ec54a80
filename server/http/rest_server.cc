#include "server/http/rest_server.h"

#include <functional>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "util/text.h"
#include "report/plot.h"
#include "report/results_format.h"
#include "google/protobuf/empty.pb.h"
#include "google/protobuf/struct.pb.h"
#include "server/api.h"
#include "server/http/http_auth.h"
#include "server/http/http_guard.h"
#include "server/http/query.h"
#include "server/http/report_files.h"
#include "server/http/rest_reply.h"
#include "server/http/session.h"
#include "server/http/sse_watch.h"
#include "wire/spec_convert.h"
#include "wire/result_convert.h"
#include "wire/json.h"
#include "wire/status_mapping.h"
#include "util/status_macros.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim::server {
namespace pb = ::tapsim::v1;
namespace {

using internal::HttpCaller;
using internal::kJson;
using internal::Query;
using internal::RunPath;
using internal::SendError;
using internal::SendJson;



absl::StatusOr<int32_t> Int32(int64_t v, const char* name) {
  if (v < 0 || v > INT32_MAX) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": must be 0 to ", INT32_MAX, ", got ", v));
  }
  return static_cast<int32_t>(v);
}

// The query parameter `name` as an int32, when given.
absl::StatusOr<std::optional<int32_t>> OptionalInt32(const Query& q, const char* name) {
  TAPSIM_ASSIGN_OR_RETURN(std::optional<int64_t> v, q.Int(name));
  if (!v) return std::optional<int32_t>();
  TAPSIM_ASSIGN_OR_RETURN(int32_t out, Int32(*v, name));
  return std::optional<int32_t>(out);
}

// A body that must be empty or "{}" (POST actions on a run).
absl::Status EmptyBody(const httplib::Request& req) {
  if (req.body.empty()) return absl::OkStatus();
  google::protobuf::Empty empty;
  return wire::MessageFromJson(req.body, "body", &empty);
}

// ---- Routing ----------------------------------------------------------------

using Handler = std::function<absl::Status(const httplib::Request&, httplib::Response&)>;
using CoreHandler = absl::Status (*)(ServiceCore&, const Principal&, const httplib::Request&,
                                     httplib::Response&);

// The status httplib will send: a handler that only sets content (CSV, a
// plot, a packing, /metrics) leaves it -1, which httplib makes 200 (206 for
// a range).
int SentStatus(const httplib::Request& req, const httplib::Response& res) {
  if (res.status != -1) return res.status;
  return req.ranges.empty() ? 200 : 206;
}

// Every route: timed, counted, and its absl::Status turned into a JSON error.
httplib::Server::Handler Route(Metrics* metrics, std::string name, Handler handler) {
  return [metrics, name = std::move(name), handler = std::move(handler)](
             const httplib::Request& req, httplib::Response& res) {
    Metrics::Timer timer(metrics, "http", name);
    const absl::Status st = handler(req, res);
    if (!st.ok()) SendError(res, st);
    timer.Done(absl::StrCat(SentStatus(req, res)));
  };
}

// The same for a handler that calls the core as the request's caller
// (authenticated first: no token, no call).
httplib::Server::Handler Route(Metrics* metrics, std::string name, ServiceCore* core,
                               const Authenticator* auth, CoreHandler handler) {
  return Route(metrics, std::move(name), [core, auth, handler](const auto& req, auto& res) {
    TAPSIM_ASSIGN_OR_RETURN(const Principal who, HttpCaller(auth, req));
    return handler(*core, who, req, res);
  });
}

// ---- Runs -------------------------------------------------------------------

absl::Status ServeSubmit(ServiceCore& core, const Principal& who, const httplib::Request& req,
                         httplib::Response& res) {
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  if (req.body.empty()) {
    return absl::InvalidArgumentError(
        "body: a SubmitSweepRequest in JSON ({\"spec\": {...}}) is required");
  }
  pb::SubmitSweepRequest request;
  TAPSIM_RETURN_IF_ERROR(wire::MessageFromJson(req.body, "body", &request));
  absl::StatusOr<pb::SubmitSweepResponse> resp = api::SubmitSweep(core, request, who);
  if (!resp.ok()) return internal::InRequest(resp.status(), "spec");
  SendJson(res, *resp);
  return absl::OkStatus();
}

absl::Status ServeList(ServiceCore& core, const Principal& who, const httplib::Request& req,
                       httplib::Response& res) {
  const Query q(req);
  TAPSIM_RETURN_IF_ERROR(q.Only({"filter", "pageSize", "pageToken"}));
  pb::ListRunsRequest request;
  request.set_filter(q.Get("filter").value_or(""));
  request.set_page_token(q.Get("pageToken").value_or(""));
  TAPSIM_ASSIGN_OR_RETURN(std::optional<int32_t> size, OptionalInt32(q, "pageSize"));
  if (size) request.set_page_size(*size);
  TAPSIM_ASSIGN_OR_RETURN(pb::ListRunsResponse resp, api::ListRuns(core, request, who));
  SendJson(res, resp);
  return absl::OkStatus();
}

absl::Status ServeRun(ServiceCore& core, const Principal& who, const httplib::Request& req,
                      httplib::Response& res) {
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  TAPSIM_ASSIGN_OR_RETURN(pb::Run run, api::GetRun(core, RunPath(req), who));
  SendJson(res, run);
  return absl::OkStatus();
}

// POST /v1/runs/{id}:ACTION (an empty body), answered with the run.
using RunAction = absl::StatusOr<pb::Run> (*)(ServiceCore&, absl::string_view, const Principal&);
absl::Status ServeRunAction(RunAction action, ServiceCore& core, const Principal& who,
                            const httplib::Request& req, httplib::Response& res) {
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  TAPSIM_RETURN_IF_ERROR(EmptyBody(req));
  TAPSIM_ASSIGN_OR_RETURN(pb::Run run, action(core, RunPath(req), who));
  SendJson(res, run);
  return absl::OkStatus();
}

absl::Status ServeCancel(ServiceCore& core, const Principal& who, const httplib::Request& req,
                         httplib::Response& res) {
  return ServeRunAction(api::CancelRun, core, who, req, res);
}

absl::Status ServeRetry(ServiceCore& core, const Principal& who, const httplib::Request& req,
                        httplib::Response& res) {
  return ServeRunAction(api::RetryRun, core, who, req, res);
}

void AddRunRoutes(httplib::Server& http, ServiceCore* core, const Authenticator* auth,
                  Metrics* metrics) {
  http.Post("/v1/runs", Route(metrics, "POST /v1/runs", core, auth, ServeSubmit));
  http.Get("/v1/runs", Route(metrics, "GET /v1/runs", core, auth, ServeList));
  http.Get(R"(/v1/runs/(\d+))", Route(metrics, "GET /v1/runs/{id}", core, auth, ServeRun));
  http.Post(R"(/v1/runs/(\d+):cancel)",
            Route(metrics, "POST /v1/runs/{id}:cancel", core, auth, ServeCancel));
  http.Post(R"(/v1/runs/(\d+):retry)",
            Route(metrics, "POST /v1/runs/{id}:retry", core, auth, ServeRetry));
}

// ---- Results ----------------------------------------------------------------

absl::Status ServePoints(ServiceCore& core, const Principal& who, const httplib::Request& req,
                         httplib::Response& res) {
  const Query q(req);
  TAPSIM_RETURN_IF_ERROR(q.Only({"format"}));
  TAPSIM_ASSIGN_OR_RETURN(bool csv, q.Csv());
  pb::GetResultsRequest request;
  request.set_name(RunPath(req));
  TAPSIM_ASSIGN_OR_RETURN(pb::GetResultsResponse resp, api::GetResults(core, request, who));
  if (!csv) {
    SendJson(res, resp);
    return absl::OkStatus();
  }
  std::vector<sim::PointSummary> points;
  for (const pb::PointSummary& p : resp.summaries()) points.push_back(wire::FromProto(p));
  res.set_content(report::SummaryCsv(points), "text/csv; charset=utf-8");
  return absl::OkStatus();
}

// The request of GET /v1/runs/{id}/samples: a page of a run's samples.
absl::StatusOr<pb::GetResultsRequest> SamplesRequest(const httplib::Request& req, const Query& q) {
  pb::GetResultsRequest request;
  request.set_name(RunPath(req));
  request.set_include_samples(true);
  TAPSIM_ASSIGN_OR_RETURN(std::optional<int32_t> point, OptionalInt32(q, "point"));
  if (point) request.mutable_point()->set_value(*point);
  TAPSIM_ASSIGN_OR_RETURN(std::optional<int32_t> size, OptionalInt32(q, "pageSize"));
  if (size) request.set_page_size(*size);
  request.set_page_token(q.Get("pageToken").value_or(""));
  return request;
}

// CSV: every sample from the page token on, in one file.
absl::Status SendSamplesCsv(ServiceCore& core, const Principal& who,
                            pb::GetResultsRequest request, httplib::Response& res) {
  std::vector<sim::Sample> samples;
  do {
    TAPSIM_ASSIGN_OR_RETURN(pb::GetResultsResponse resp, api::GetResults(core, request, who));
    for (const pb::Sample& s : resp.samples()) samples.push_back(wire::FromProto(s));
    request.set_page_token(resp.next_page_token());
  } while (!request.page_token().empty());
  res.set_content(report::SamplesCsv(samples), "text/csv; charset=utf-8");
  return absl::OkStatus();
}

absl::Status ServeSamples(ServiceCore& core, const Principal& who, const httplib::Request& req,
                          httplib::Response& res) {
  const Query q(req);
  TAPSIM_RETURN_IF_ERROR(q.Only({"point", "pageSize", "pageToken", "format"}));
  TAPSIM_ASSIGN_OR_RETURN(bool csv, q.Csv());
  TAPSIM_ASSIGN_OR_RETURN(pb::GetResultsRequest request, SamplesRequest(req, q));
  if (csv) return SendSamplesCsv(core, who, std::move(request), res);
  TAPSIM_ASSIGN_OR_RETURN(pb::GetResultsResponse resp, api::GetResults(core, request, who));
  resp.clear_run();
  resp.clear_summaries();
  SendJson(res, resp);
  return absl::OkStatus();
}

absl::Status ServePacking(ServiceCore& core, const Principal& who, const httplib::Request& req,
                          httplib::Response& res) {
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  pb::GetPackingRequest request;
  request.set_name(RunPath(req));
  int point = 0;
  if (!absl::SimpleAtoi(req.matches[2].str(), &point)) {
    return absl::InvalidArgumentError(
        absl::StrCat("point: '", req.matches[2].str(), "' is not a point index"));
  }
  request.set_point(point);
  TAPSIM_ASSIGN_OR_RETURN(pb::Packing packing, api::GetPacking(core, request, who));
  res.set_header(
      "Content-Disposition",
      absl::StrCat("inline; filename=\"run-", req.matches[1].str(), "-point-", point, ".xyz\""));
  res.set_content(packing.data(), "text/plain; charset=utf-8");
  return absl::OkStatus();
}

absl::Status ServePlot(ServiceCore& core, const Principal& who, const httplib::Request& req,
                       httplib::Response& res) {
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  // It reads the core directly, not through api::: the same right as GetResults.
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kGetResults));
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(RunPath(req)));
  TAPSIM_ASSIGN_OR_RETURN(store::RunRecord run, core.GetRun(id));
  TAPSIM_ASSIGN_OR_RETURN(wire::SubmittedSpec spec, core.SpecOf(run));
  TAPSIM_ASSIGN_OR_RETURN(std::vector<sim::PointSummary> points, core.GetSummaries(id));
  const std::string format = req.matches[2].str();
  const report::FigureSource source{RunName(id), run.label};
  TAPSIM_ASSIGN_OR_RETURN(std::string bytes,
                          report::RenderFigure(report::ResultsFigure(spec.spec, points, source),
                                               format));
  res.set_content(bytes, format == "svg"   ? "image/svg+xml"
                         : format == "pdf" ? "application/pdf"
                                           : "image/png");
  return absl::OkStatus();
}

void AddResultRoutes(httplib::Server& http, ServiceCore* core, const Authenticator* auth,
                     Metrics* metrics) {
  http.Get(R"(/v1/runs/(\d+)/points)",
           Route(metrics, "GET /v1/runs/{id}/points", core, auth, ServePoints));
  http.Get(R"(/v1/runs/(\d+)/samples)",
           Route(metrics, "GET /v1/runs/{id}/samples", core, auth, ServeSamples));
  http.Get(R"(/v1/runs/(\d+)/packings/(\d+))",
           Route(metrics, "GET /v1/runs/{id}/packings/{point}", core, auth, ServePacking));
  http.Get(R"(/v1/runs/(\d+)/plot\.(svg|png|pdf))",
           Route(metrics, "GET /v1/runs/{id}/plot", core, auth, ServePlot));
}

// ---- The service itself -----------------------------------------------------

absl::Status ServeHealth(ServiceCore& core, const httplib::Request& req, httplib::Response& res) {
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  const absl::Status health = core.CheckHealth();
  google::protobuf::Struct body;
  auto& f = *body.mutable_fields();
  f["status"].set_string_value(health.ok() ? "SERVING" : "NOT_SERVING");
  if (!health.ok()) {
    // Open to all: what a client may see of it (no path, no SQL).
    f["message"].set_string_value(
        std::string(wire::ForClient(health, /*log=*/false).status.message()));
  }
  res.status = health.ok() ? 200 : 503;
  res.set_content(wire::MessageToJson(body, false), kJson);
  return absl::OkStatus();
}

absl::Status ServeMetrics(const RestOptions& options, const httplib::Request& req,
                          httplib::Response& res) {
  TAPSIM_ASSIGN_OR_RETURN(const Principal who, HttpCaller(options.auth, req));
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kMetrics));
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  std::vector<GaugeFamily> gauges;
  if (options.gauges) gauges = options.gauges();
  const std::string text =
      options.metrics != nullptr ? options.metrics->Render(gauges) : Metrics().Render(gauges);
  res.set_content(text, "text/plain; version=0.0.4; charset=utf-8");
  return absl::OkStatus();
}

// `options` must outlive the server.
void AddServiceRoutes(httplib::Server& http, ServiceCore* core, const RestOptions& options) {
  // Open to all: load balancers and monitors probe it without a token.
  http.Get("/healthz", Route(options.metrics, "GET /healthz", [core](const auto& req, auto& res) {
             return ServeHealth(*core, req, res);
           }));
  http.Get("/metrics",
           Route(options.metrics, "GET /metrics", [&options](const auto& req, auto& res) {
             return ServeMetrics(options, req, res);
           }));
}

void AddStaticFiles(httplib::Server& http, const std::vector<StaticFile>& files) {
  for (const StaticFile& file : files) {
    http.Get(file.path, [file](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      res.set_content(file.data.data(), file.data.size(), file.content_type.c_str());
    });
  }
}

// The dashboard's sign-in: open to all (the token is in the body).
void AddSessionRoutes(httplib::Server& http, const RestOptions& options) {
  const Authenticator* auth = options.auth;
  const bool secure = !options.tls_cert_file.empty();
  http.Post("/v1/session",
            Route(options.metrics, "POST /v1/session", [auth, secure](const auto& req, auto& res) {
              return internal::ServeSignIn(auth, secure, req, res);
            }));
  http.Delete("/v1/session",
              Route(options.metrics, "DELETE /v1/session", [secure](const auto& req, auto& res) {
                return internal::ServeSignOut(secure, req, res);
              }));
}

// ---- Reports (tapsim reproduce's folders; --reports-dir) --------------------

absl::Status ReportsOff() {
  return absl::NotFoundError(
      "reports are not served here: start tapsim-server with --reports-dir DIR (the folder "
      "`tapsim reproduce --out DIR/NAME` writes its reports into)");
}

// GET /reports/: {"reports": [{"name", "scale", "created", "index"}]}.
absl::Status ServeReportList(const internal::ReportsDir* reports, const Authenticator* auth,
                             const httplib::Request& req, httplib::Response& res) {
  TAPSIM_ASSIGN_OR_RETURN(const Principal who, HttpCaller(auth, req));
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kGetReport));
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  if (reports == nullptr) return ReportsOff();
  TAPSIM_ASSIGN_OR_RETURN(std::vector<internal::ReportEntry> entries, reports->List());
  google::protobuf::Struct body;
  google::protobuf::ListValue& list = *(*body.mutable_fields())["reports"].mutable_list_value();
  for (const internal::ReportEntry& e : entries) {
    auto& f = *list.add_values()->mutable_struct_value()->mutable_fields();
    f["name"].set_string_value(e.name);
    f["scale"].set_string_value(e.scale);
    f["created"].set_string_value(e.created);
    f["index"].set_string_value(absl::StrCat("/reports/", e.name, "/index.html"));
  }
  SendJson(res, body);
  return absl::OkStatus();
}

// GET /reports/NAME/FILE: one of a report's files, under a policy that lets
// its page show inline styles and data: images and run no script.
absl::Status ServeReportFile(const internal::ReportsDir* reports, const Authenticator* auth,
                             const httplib::Request& req, httplib::Response& res) {
  TAPSIM_ASSIGN_OR_RETURN(const Principal who, HttpCaller(auth, req));
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kGetReport));
  TAPSIM_RETURN_IF_ERROR(Query(req).Only({}));
  if (reports == nullptr) return ReportsOff();
  TAPSIM_ASSIGN_OR_RETURN(internal::ReportFile file,
                          reports->Read(req.matches[1].str(), req.matches[2].str()));
  res.headers.erase("Content-Security-Policy");
  res.set_header("Content-Security-Policy", internal::kReportCsp);
  res.set_header("Cache-Control", "no-cache");
  res.set_content(std::move(file.bytes), file.content_type.c_str());
  return absl::OkStatus();
}

// `reports` (null without --reports-dir) must outlive the server.
void AddReportRoutes(httplib::Server& http, const internal::ReportsDir* reports,
                     const Authenticator* auth, Metrics* metrics) {
  http.Get(R"(/reports/?)",
           Route(metrics, "GET /reports/", [reports, auth](const auto& req, auto& res) {
             return ServeReportList(reports, auth, req, res);
           }));
  http.Get(R"(/reports/([^/]+)/([^/]+))",
           Route(metrics, "GET /reports/{name}/{file}",
                 [reports, auth](const auto& req, auto& res) {
                   return ServeReportFile(reports, auth, req, res);
                 }));
}

// ---- Requests refused before routing ----------------------------------------

// The HOST of a HOST:PORT listen address ("" for ":8080"), without brackets.
std::string ListenHost(const std::string& listen) {
  std::string host = listen.substr(0, listen.rfind(':'));
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return host.empty() ? "127.0.0.1" : host;
}

// Refuses what http_guard.h describes, before a route (or the body) is read.
httplib::Server::HandlerResponse Guard(const internal::HttpGuardOptions& guard, Metrics* metrics,
                                       const httplib::Request& req, httplib::Response& res) {
  const absl::Status st = internal::GuardRequest(guard, req);
  if (st.ok()) {
    // A request with neither Content-Length nor Transfer-Encoding has no
    // body (RFC 9112, 6.3, rule 7): `curl -X POST .../runs/7:cancel`. httplib
    // 0.11 reads such a POST or DELETE to the end of the connection instead
    // (a keep-alive client waits, then gets 400), so the length is made
    // explicit before it reads. The Request is httplib's own, not const.
    if (!req.has_header("Content-Length") && !req.has_header("Transfer-Encoding")) {
      const_cast<httplib::Request&>(req).headers.emplace("Content-Length", "0");
    }
    return httplib::Server::HandlerResponse::Unhandled;
  }
  SendError(res, st);
  // The body, if any, is left unread: the connection cannot be reused.
  res.set_header("Connection", "close");
  if (metrics != nullptr) metrics->Record("http", "refused", absl::StrCat(res.status), {});
  return httplib::Server::HandlerResponse::Handled;
}

// ---- Unrouted requests ------------------------------------------------------

// The shape of each route, for what an unrouted request is told: a run id
// that is not one (400, as gRPC's INVALID_ARGUMENT), a method the resource
// does not take (405 with Allow), and the route a refused body was for (its
// metrics label). `id` marks the run-id segment; static files take GET.
struct RouteShape {
  const char* pattern;  // the path, [^/:]+ where the route takes a run id
  const char* name;     // the route's metrics name after the method
  const char* allow;
};

constexpr RouteShape kRouteShapes[] = {
    {"/v1/runs", "/v1/runs", "GET, HEAD, POST"},
    {"/v1/runs/([^/:]+)", "/v1/runs/{id}", "GET, HEAD"},
    {"/v1/runs/([^/:]+):cancel", "/v1/runs/{id}:cancel", "POST"},
    {"/v1/runs/([^/:]+):retry", "/v1/runs/{id}:retry", "POST"},
    {"/v1/runs/([^/:]+):watch", "/v1/runs/{id}:watch", "GET, HEAD"},
    {"/v1/runs/([^/:]+)/points", "/v1/runs/{id}/points", "GET, HEAD"},
    {"/v1/runs/([^/:]+)/samples", "/v1/runs/{id}/samples", "GET, HEAD"},
    {"/v1/runs/([^/:]+)/packings/[^/]+", "/v1/runs/{id}/packings/{point}", "GET, HEAD"},
    {"/v1/runs/([^/:]+)/plot\\.(svg|png|pdf)", "/v1/runs/{id}/plot", "GET, HEAD"},
    {"/healthz", "/healthz", "GET, HEAD"},
    {"/metrics", "/metrics", "GET, HEAD"},
    {"/v1/session", "/v1/session", "POST, DELETE"},
    {"/reports/?", "/reports/", "GET, HEAD"},
    {"/reports/[^/]+/[^/]+", "/reports/{name}/{file}", "GET, HEAD"},
};

struct Matched {
  const RouteShape* shape = nullptr;
  std::string run_id;  // the run-id segment, if the route has one
};

Matched MatchShape(const std::string& path) {
  static const auto* const kPatterns = [] {
    auto* v = new std::vector<std::regex>();
    for (const RouteShape& shape : kRouteShapes) v->emplace_back(shape.pattern);
    return v;
  }();
  for (size_t i = 0; i < kPatterns->size(); ++i) {
    std::smatch m;
    if (std::regex_match(path, m, (*kPatterns)[i])) {
      return {&kRouteShapes[i], m.size() > 1 ? m[1].str() : ""};
    }
  }
  return {};
}

bool AllowsMethod(const RouteShape& shape, const std::string& method) {
  for (absl::string_view m : absl::StrSplit(shape.allow, ", ")) {
    if (m == method) return true;
  }
  return false;
}

bool IsRunId(const std::string& id) {
  int64_t v = 0;
  return absl::SimpleAtoi(id, &v) && v > 0 && id.find_first_not_of("0123456789") == id.npos;
}

// What an unrouted request, or one httplib refused with `http_status`, is told.
absl::Status UnroutedStatus(const httplib::Request& req, int http_status, const Matched& match) {
  if (http_status == 413) {
    return wire::WithHttpStatus(
        absl::ResourceExhaustedError("body: the request is larger than the server accepts"), 413);
  }
  if (http_status == 400) return absl::InvalidArgumentError("malformed HTTP request");
  if (match.shape != nullptr && !match.run_id.empty() && !IsRunId(match.run_id)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "name: '", TruncateUtf8(match.run_id, 64),
        "' is not a run id: give a positive integer, as in /v1/runs/12"));
  }
  if (match.shape != nullptr && !AllowsMethod(*match.shape, req.method)) {
    return wire::WithHttpStatus(
        absl::UnimplementedError(absl::StrCat(req.method, " is not a method of ",
                                                match.shape->name, ": use ", match.shape->allow)),
        405);
  }
  return absl::NotFoundError(absl::StrCat("no such resource: ", req.method, " ", req.path));
}

// Unrouted requests and httplib's own refusals (413, 400) get JSON errors
// too, with the body's code the response's.
httplib::Server::HandlerResponse Unrouted(Metrics* metrics, const httplib::Request& req,
                                          httplib::Response& res) {
  if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
  const Matched match = MatchShape(req.path);
  const absl::Status st = UnroutedStatus(req, res.status, match);
  SendError(res, st);
  if (res.status == 405) res.set_header("Allow", match.shape->allow);
  // Counted under the route's path (a refused body, a bad id, a method it
  // does not take: httplib knows a fixed set of methods, so the labels stay
  // few); a path of no route under "unmatched".
  const std::string label = match.shape != nullptr
                                ? absl::StrCat(req.method, " ", match.shape->name)
                                : std::string("unmatched");
  if (metrics != nullptr) metrics->Record("http", label, absl::StrCat(res.status), {});
  return httplib::Server::HandlerResponse::Handled;
}

}  // namespace

RestServer::RestServer(ServiceCore* core, RestOptions options)
    : core_(core), options_(std::move(options)), watch_slots_(options_.max_watch_streams) {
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
  if (!s->options_.reports_dir.empty()) {
    absl::StatusOr<internal::ReportsDir> reports =
        internal::ReportsDir::Open(s->options_.reports_dir);
    if (!reports.ok()) return reports.status();
    s->reports_ = std::make_unique<internal::ReportsDir>(*std::move(reports));
  }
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
  const int watches = s->options_.max_watch_streams;
  const size_t threads = watches > 0 ? static_cast<size_t>(watches + kShortCallThreads) : 32;
  s->http_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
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
  AddRunRoutes(http, core_, options_.auth, metrics);
  AddResultRoutes(http, core_, options_.auth, metrics);
  const internal::SseWatch watch(core_, options_.auth, &stopping_, options_.watch_poll, metrics,
                                 &watch_slots_);
  http.Get(R"(/v1/runs/(\d+):watch)",
           [watch](const httplib::Request& req, httplib::Response& res) { watch.Serve(req, res); });
  AddServiceRoutes(http, core_, options_);
  AddSessionRoutes(http, options_);
  AddReportRoutes(http, reports_.get(), options_.auth, metrics);
  AddStaticFiles(http, options_.files);
  internal::HttpGuardOptions guard;
  guard.listen_host = ListenHost(options_.listen);
  guard.allowed_hosts = options_.allowed_hosts;
  guard.tls = !options_.tls_cert_file.empty();
  http.set_pre_routing_handler(
      [guard, metrics](const httplib::Request& req, httplib::Response& res) {
        return Guard(guard, metrics, req, res);
      });
  httplib::Headers security;
  for (const auto& [name, value] : internal::SecurityHeaders()) security.emplace(name, value);
  http.set_default_headers(std::move(security));
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [metrics](const httplib::Request& req, httplib::Response& res) {
        return Unrouted(metrics, req, res);
      }));
}

}  // namespace tapsim::server
