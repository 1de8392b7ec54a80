// The REST/JSON face end to end: a real tapsim-server (--http on 127.0.0.1,
// OS-chosen ports, a temporary database) driven with an HTTP client, every
// endpoint: submit, get, list with filters and paging, cancel, retry,
// points and samples as JSON and CSV, packings, plots, the server-sent-event
// watch until completion, health, metrics, and the error mapping.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "report/results_format.h"
#include "tests/testing/child_process.h"
#include "tests/testing/service_harness.h"
#include "tests/testing/subprocess.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim {
namespace {

using ::tapsim::testing::WaitForFile;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// A small model-C sweep (3 points, 6 samples each): a few seconds of work.
std::string SpecJson(int seed, const std::string& label = "", int particles = 40,
                     int average = 12) {
  return absl::StrCat(
      R"({"model":"C","dim":2,"particles":)", particles,
      R"(,"width":6,"boundary":"WALLS","intensityKind":"EPSILON","intensities":[0.5,1,2],)",
      R"("equilibrate":4,"average":)", average, R"(,"every":2,"seed":")", seed,
      R"(","protocol":"INDEPENDENT","label":")", label, R"("})");
}

google::protobuf::Struct ParseJson(const std::string& text) {
  google::protobuf::Struct s;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(text, &s).ok()) << text;
  return s;
}

const google::protobuf::Value& Field(const google::protobuf::Struct& s, const std::string& name) {
  static const google::protobuf::Value* const kNull = new google::protobuf::Value();
  auto it = s.fields().find(name);
  return it == s.fields().end() ? *kNull : it->second;
}

std::string Str(const google::protobuf::Struct& s, const std::string& name) {
  return Field(s, name).string_value();
}

// One server-sent event.
struct Event {
  int64_t id = 0;
  std::string name;
  google::protobuf::Struct data;
};

class RestTest : public ::tapsim::testing::ServiceHarness {
 protected:
  // The server stopped as an operator would: it must exit 0.
  void TearDown() override {
    if (server_ != nullptr) {
      server_->Signal(SIGTERM);
      EXPECT_EQ(server_->Wait(30), 0) << server_->err();
    }
    ServiceHarness::TearDown();
  }

  // The server with its REST face on 127.0.0.1 too (an OS-chosen port) and
  // `workers` embedded workers.
  void StartServer(int workers) {
    ServiceHarness::StartServer({"--http", "127.0.0.1:0", "--http-port-file", dir_ + "/http-port",
                                 "--embedded-workers", std::to_string(workers)});
    if (HasFatalFailure()) return;
    const std::string port = WaitForFile(dir_ + "/http-port", 30);
    ASSERT_FALSE(port.empty()) << "server did not start: " << server_->err();
    ASSERT_TRUE(absl::SimpleAtoi(absl::StripAsciiWhitespace(port), &http_port_));
    ASSERT_GT(http_port_, 0);
  }

  std::unique_ptr<httplib::Client> Client() {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", http_port_);
    c->set_read_timeout(60, 0);
    return c;
  }

  // (status, body) of a request.
  std::pair<int, std::string> Get(const std::string& path) {
    auto res = Client()->Get(path.c_str());
    if (!res) return {-1, httplib::to_string(res.error())};
    return {res->status, res->body};
  }
  std::pair<int, std::string> Post(const std::string& path, const std::string& body,
                                   httplib::Headers headers = {}) {
    auto res = Client()->Post(path.c_str(), headers, body, "application/json");
    if (!res) return {-1, httplib::to_string(res.error())};
    return {res->status, res->body};
  }

  // Submits and returns the run's name ("runs/N").
  std::string Submit(const std::string& spec_json, httplib::Headers headers = {}) {
    const auto [status, body] =
        Post("/v1/runs", absl::StrCat(R"({"spec":)", spec_json, "}"), std::move(headers));
    EXPECT_EQ(status, 200) << body;
    return Str(Field(ParseJson(body), "run").struct_value(), "name");
  }

  // The watch stream of `run` until it ends (or `max_events`), optionally
  // resuming after `last_event_id`.
  std::vector<Event> Watch(const std::string& run, int64_t last_event_id = 0,
                           size_t max_events = 100000) {
    httplib::Headers headers;
    if (last_event_id > 0) headers.emplace("Last-Event-ID", std::to_string(last_event_id));
    std::vector<Event> events;
    std::string buffer;
    auto client = Client();
    auto res = client->Get(absl::StrCat("/v1/", run, ":watch").c_str(), headers,
                           [&](const char* data, size_t n) {
                             buffer.append(data, n);
                             size_t end;
                             while ((end = buffer.find("\n\n")) != std::string::npos) {
                               const std::string frame = buffer.substr(0, end);
                               buffer.erase(0, end + 2);
                               if (absl::StartsWith(frame, ":")) continue;  // keepalive
                               Event e;
                               for (absl::string_view line : absl::StrSplit(frame, '\n')) {
                                 if (absl::ConsumePrefix(&line, "id: ")) {
                                   EXPECT_TRUE(absl::SimpleAtoi(line, &e.id)) << line;
                                 } else if (absl::ConsumePrefix(&line, "event: ")) {
                                   e.name = std::string(line);
                                 } else if (absl::ConsumePrefix(&line, "data: ")) {
                                   e.data = ParseJson(std::string(line));
                                 }
                               }
                               events.push_back(std::move(e));
                               if (events.size() >= max_events) return false;
                             }
                             return true;
                           });
    if (events.size() < max_events) {
      EXPECT_TRUE(res) << httplib::to_string(res.error());
      if (res) {
        EXPECT_EQ(res->status, 200);
        EXPECT_THAT(res->get_header_value("Content-Type"), StartsWith("text/event-stream"));
      }
    }
    return events;
  }

  // Waits (by watching) until the run is final; its final state.
  std::string WaitFinal(const std::string& run) {
    const std::vector<Event> events = Watch(run);
    EXPECT_FALSE(events.empty());
    if (events.empty()) return "";
    EXPECT_EQ(events.back().name, "run");
    return Str(Field(events.back().data, "run").struct_value(), "state");
  }

  void ExpectError(const std::pair<int, std::string>& reply, int http, const std::string& status,
                   const std::string& field, const std::string& message_part = "") {
    SCOPED_TRACE(reply.second);
    EXPECT_EQ(reply.first, http);
    const google::protobuf::Struct error = Field(ParseJson(reply.second), "error").struct_value();
    EXPECT_EQ(Field(error, "code").number_value(), http);
    EXPECT_EQ(Str(error, "status"), status);
    EXPECT_EQ(Str(error, "field"), field);
    EXPECT_THAT(Str(error, "message"), HasSubstr(message_part));
  }

  int http_port_ = 0;
};

TEST_F(RestTest, SubmitWatchUntilDoneAndFetchEverything) {
  StartServer(/*workers=*/2);
  const std::string run = Submit(SpecJson(5, "rest e2e"), {{"X-Tapsim-Owner", "alice@lab"}});
  ASSERT_THAT(run, StartsWith("runs/"));

  // The same spec again is the stored run.
  const auto again = Post("/v1/runs", absl::StrCat(R"({"spec":)", SpecJson(5, "rest e2e"), "}"));
  ASSERT_EQ(again.first, 200);
  EXPECT_TRUE(Field(ParseJson(again.second), "existing").bool_value());

  // The watch: a snapshot first, ids increasing, one summary per point, then
  // the final run.
  const std::vector<Event> events = Watch(run);
  ASSERT_GE(events.size(), 5u);
  EXPECT_EQ(events.front().name, "snapshot");
  std::set<int> summarized;
  for (size_t i = 0; i < events.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(events[i].id, events[i - 1].id);
    }
    EXPECT_EQ(static_cast<int64_t>(std::stoll(Str(events[i].data, "seq"))), events[i].id);
    if (events[i].name == "summary") {
      summarized.insert(static_cast<int>(
          Field(Field(events[i].data, "summary").struct_value(), "point").number_value()));
    }
    EXPECT_TRUE(events[i].name == "snapshot" || events[i].name == "progress" ||
                events[i].name == "summary" || events[i].name == "run")
        << events[i].name;
  }
  EXPECT_EQ(summarized, (std::set<int>{0, 1, 2}));
  ASSERT_EQ(events.back().name, "run");
  EXPECT_EQ(Str(Field(events.back().data, "run").struct_value(), "state"), "SUCCEEDED");

  // The run, by id.
  const auto got = Get(absl::StrCat("/v1/", run));
  ASSERT_EQ(got.first, 200) << got.second;
  const google::protobuf::Struct r = ParseJson(got.second);
  EXPECT_EQ(Str(r, "name"), run);
  EXPECT_EQ(Str(r, "state"), "SUCCEEDED");
  // Issue 15: the owner is the token's user, never a header (this server
  // runs --no-auth, so every caller is "anonymous").
  EXPECT_EQ(Str(r, "owner"), "anonymous");
  EXPECT_EQ(Str(r, "label"), "rest e2e");
  EXPECT_EQ(Str(r, "tapsDone"), Str(r, "tapsTotal"));

  // Points: JSON and the contract CSV.
  const auto points = Get(absl::StrCat("/v1/", run, "/points"));
  ASSERT_EQ(points.first, 200);
  EXPECT_EQ(Field(ParseJson(points.second), "summaries").list_value().values_size(), 3);
  const auto csv = Get(absl::StrCat("/v1/", run, "/points?format=csv"));
  ASSERT_EQ(csv.first, 200);
  std::vector<std::string> rows = absl::StrSplit(csv.second, '\n', absl::SkipEmpty());
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], report::kSummaryCsvHeader);

  // Samples, paged: 3 points x 6 samples, each (point, tap) once.
  std::set<std::pair<int, std::string>> seen;
  std::string token;
  int pages = 0;
  do {
    const auto page = Get(absl::StrCat("/v1/", run, "/samples?pageSize=5&pageToken=", token));
    ASSERT_EQ(page.first, 200) << page.second;
    const google::protobuf::Struct p = ParseJson(page.second);
    EXPECT_FALSE(p.fields().contains("summaries") &&
                 Field(p, "summaries").list_value().values_size() > 0);
    const auto& samples = Field(p, "samples").list_value();
    EXPECT_LE(samples.values_size(), 5);
    for (const auto& s : samples.values()) {
      const auto& f = s.struct_value();
      EXPECT_TRUE(
          seen.insert({static_cast<int>(Field(f, "point").number_value()), Str(f, "tap")}).second);
    }
    token = Str(p, "nextPageToken");
    ++pages;
  } while (!token.empty() && pages < 100);
  EXPECT_EQ(seen.size(), 18u);
  EXPECT_EQ(pages, 4);
  const auto one_point = Get(absl::StrCat("/v1/", run, "/samples?point=2"));
  ASSERT_EQ(one_point.first, 200);
  EXPECT_EQ(Field(ParseJson(one_point.second), "samples").list_value().values_size(), 6);
  const auto samples_csv = Get(absl::StrCat("/v1/", run, "/samples?format=csv"));
  ASSERT_EQ(samples_csv.first, 200);
  rows = absl::StrSplit(samples_csv.second, '\n', absl::SkipEmpty());
  ASSERT_EQ(rows.size(), 19u);
  EXPECT_EQ(rows[0], report::kSamplesCsvHeader);

  // A final packing, as extended XYZ: the particle count, then the header.
  const auto xyz = Get(absl::StrCat("/v1/", run, "/packings/1"));
  ASSERT_EQ(xyz.first, 200) << xyz.second;
  EXPECT_THAT(xyz.second, StartsWith("40\n"));
  EXPECT_THAT(xyz.second, HasSubstr("point=1"));
  ExpectError(Get(absl::StrCat("/v1/", run, "/packings/7")), 400, "INVALID_ARGUMENT", "point");

  // Plots.
  const auto svg = Get(absl::StrCat("/v1/", run, "/plot.svg"));
  ASSERT_EQ(svg.first, 200);
  EXPECT_THAT(svg.second, HasSubstr("<svg"));
  const auto png = Get(absl::StrCat("/v1/", run, "/plot.png"));
  ASSERT_EQ(png.first, 200);
  EXPECT_THAT(png.second, StartsWith("\x89PNG"));

  // Metrics: this face's requests, the queue, the samples stored.
  const auto metrics = Get("/metrics");
  ASSERT_EQ(metrics.first, 200);
  EXPECT_THAT(
      metrics.second,
      HasSubstr(R"(tapsim_requests_total{face="http",method="POST /v1/runs",code="200"} 2)"));
  EXPECT_THAT(
      metrics.second,
      HasSubstr(
          R"(tapsim_request_duration_seconds_count{face="http",method="GET /v1/runs/{id}/samples",code="200"})"));
  EXPECT_THAT(metrics.second, HasSubstr(R"(tapsim_tasks{state="SUCCEEDED"} 3)"));
  EXPECT_THAT(metrics.second, HasSubstr("tapsim_samples_stored_total 18"));
  EXPECT_THAT(metrics.second, HasSubstr("tapsim_serving 1"));
  EXPECT_THAT(metrics.second, HasSubstr("# TYPE tapsim_worker_heartbeat_age_seconds gauge"));
}

TEST_F(RestTest, ListFiltersPagesCancelsAndRetries) {
  StartServer(/*workers=*/0);  // nothing runs: states stay as set here
  const std::string a = Submit(SpecJson(1, "alpha"));
  const std::string b = Submit(SpecJson(2, "beta"));
  const std::string c = Submit(SpecJson(3, "alpha"));

  // Paging, newest first, every run once.
  std::vector<std::string> names;
  std::string token;
  int pages = 0;
  do {
    const auto page = Get(absl::StrCat("/v1/runs?pageSize=2&pageToken=", token));
    ASSERT_EQ(page.first, 200) << page.second;
    const google::protobuf::Struct p = ParseJson(page.second);
    for (const auto& r : Field(p, "runs").list_value().values()) {
      names.push_back(Str(r.struct_value(), "name"));
    }
    token = Str(p, "nextPageToken");
    ++pages;
  } while (!token.empty() && pages < 10);
  EXPECT_EQ(pages, 2);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()), (std::set<std::string>{a, b, c}));
  EXPECT_EQ(names.size(), 3u);

  // Filters in the gRPC language, URL-encoded.
  auto filtered = [&](const std::string& filter) {
    const auto page =
        Get(absl::StrCat("/v1/runs?filter=", httplib::detail::encode_query_param(filter)));
    EXPECT_EQ(page.first, 200) << page.second;
    std::set<std::string> out;
    const google::protobuf::Struct reply = ParseJson(page.second);
    for (const auto& r : Field(reply, "runs").list_value().values()) {
      out.insert(Str(r.struct_value(), "name"));
    }
    return out;
  };
  EXPECT_EQ(filtered(R"(label="alpha")"), (std::set<std::string>{a, c}));
  EXPECT_EQ(filtered("state=QUEUED model=C"), (std::set<std::string>{a, b, c}));
  EXPECT_TRUE(filtered("model=B").empty());

  // Cancel, then retry, as actions on the run.
  const auto cancelled = Post(absl::StrCat("/v1/", b, ":cancel"), "");
  ASSERT_EQ(cancelled.first, 200) << cancelled.second;
  EXPECT_EQ(Str(ParseJson(cancelled.second), "state"), "CANCELLED");
  EXPECT_EQ(filtered("state=CANCELLED"), (std::set<std::string>{b}));
  const auto retried = Post(absl::StrCat("/v1/", b, ":retry"), "{}");
  ASSERT_EQ(retried.first, 200) << retried.second;
  EXPECT_EQ(Str(ParseJson(retried.second), "state"), "QUEUED");
  ExpectError(Post(absl::StrCat("/v1/", a, ":retry"), ""), 400, "FAILED_PRECONDITION", "");

  // A packing not made yet, a bad filter.
  ExpectError(Get(absl::StrCat("/v1/", a, "/packings/0")), 404, "NOT_FOUND", "");
  const auto bad_filter = Get("/v1/runs?filter=colour%3Dred");
  EXPECT_EQ(bad_filter.first, 400) << bad_filter.second;
}

TEST_F(RestTest, ErrorsAreJsonWithCodeStatusMessageAndField) {
  StartServer(/*workers=*/0);
  // Malformed JSON, an unknown field, a wrong type, a value out of range.
  ExpectError(Post("/v1/runs", R"({"spec":)"), 400, "INVALID_ARGUMENT", "", "body JSON");
  ExpectError(Post("/v1/runs", R"({"spec":{"particlez":3}})"), 400, "INVALID_ARGUMENT",
              "spec.particlez");
  ExpectError(Post("/v1/runs", R"({"spec":{"particles":"many"}})"), 400, "INVALID_ARGUMENT",
              "spec.particles");
  ExpectError(Post("/v1/runs", R"({"sepc":{}})"), 400, "INVALID_ARGUMENT", "sepc");
  std::string bad = SpecJson(1);
  bad.replace(bad.find("\"particles\":40"), 14, "\"particles\":0");
  // The field is the request's JSON path, the message the domain's.
  ExpectError(Post("/v1/runs", absl::StrCat(R"({"spec":)", bad, "}")), 400, "INVALID_ARGUMENT",
              "spec.particles", "must be between 1");
  std::string eps = SpecJson(1);
  eps.replace(eps.find("[0.5,1,2]"), 9, "[0.5,-1]");
  ExpectError(Post("/v1/runs", absl::StrCat(R"({"spec":)", eps, "}")), 400, "INVALID_ARGUMENT",
              "spec.intensities");
  ExpectError(Post("/v1/runs", ""), 400, "INVALID_ARGUMENT", "body");
  // Nothing was stored by any of them.
  const auto none = Get("/v1/runs");
  ASSERT_EQ(none.first, 200);
  EXPECT_EQ(Field(ParseJson(none.second), "runs").list_value().values_size(), 0);

  // Unknown resources and runs, bad parameters.
  ExpectError(Get("/v1/runs/99"), 404, "NOT_FOUND", "");
  ExpectError(Get("/v1/nothing"), 404, "NOT_FOUND", "", "no such resource: GET /v1/nothing");
  ExpectError(Get("/v1/runs?pageSize=lots"), 400, "INVALID_ARGUMENT", "pageSize");
  ExpectError(Get("/v1/runs?pageSize=5000"), 400, "INVALID_ARGUMENT", "page_size");
  ExpectError(Get("/v1/runs?colour=red"), 400, "INVALID_ARGUMENT", "colour");
  ExpectError(Get("/v1/runs/99/points?format=xml"), 400, "INVALID_ARGUMENT", "format");
  ExpectError(Get("/v1/runs/99:watch"), 404, "NOT_FOUND", "");
  ExpectError(Post("/v1/runs/99:cancel", ""), 404, "NOT_FOUND", "");
  ExpectError(Post("/v1/runs/99:cancel", "[1]"), 400, "INVALID_ARGUMENT", "", "body JSON");

  // A body over the limit (1 MiB) is refused before it is parsed.
  const auto huge = Post("/v1/runs", std::string(2 << 20, ' '));
  EXPECT_EQ(huge.first, 413) << huge.second.substr(0, 200);

  // Health.
  const auto health = Get("/healthz");
  EXPECT_EQ(health.first, 200);
  EXPECT_EQ(Str(ParseJson(health.second), "status"), "SERVING");
}

// A request as curl sends it: no Content-Length for `curl -X POST URL`. The
// whole response, read until the server has sent it all (Content-Length) or
// `seconds` pass; empty if nothing came.
std::string RawRequest(int port, const std::string& request, int seconds = 10) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
    const absl::Time deadline = absl::Now() + absl::Seconds(seconds);
    while (absl::Now() < deadline) {
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char buf[4096];
      const ssize_t n = recv(fd, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.append(buf, static_cast<size_t>(n));
      const size_t head = out.find("\r\n\r\n");
      if (head == std::string::npos) continue;
      const size_t at = absl::AsciiStrToLower(out.substr(0, head)).find("content-length: ");
      size_t length = 0;
      if (at != std::string::npos &&
          absl::SimpleAtoi(out.substr(at + 16, out.find("\r\n", at) - at - 16), &length) &&
          out.size() >= head + 4 + length) {
        break;
      }
    }
  }
  close(fd);
  return out;
}

TEST_F(RestTest, CurlStyleRequestsGetTheirAnswersAndHonestCodes) {
  StartServer(/*workers=*/0);  // nothing runs: the run stays queued until cancelled
  const std::string run = Submit(SpecJson(7));
  const std::string host = absl::StrCat("Host: 127.0.0.1:", http_port_, "\r\n");
  // `curl -X POST .../runs/N:cancel`: no body, no Content-Length.
  const absl::Time start = absl::Now();
  const std::string cancel =
      RawRequest(http_port_, absl::StrCat("POST /v1/", run, ":cancel HTTP/1.1\r\n", host,
                                          "User-Agent: curl/7.88.1\r\nAccept: */*\r\n\r\n"));
  EXPECT_THAT(cancel, StartsWith("HTTP/1.1 200")) << cancel;
  EXPECT_THAT(cancel, HasSubstr("\"state\":\"CANCELLED\""));
  EXPECT_LT(absl::Now() - start, absl::Seconds(3));  // answered, not timed out
  const std::string retry =
      RawRequest(http_port_, absl::StrCat("POST /v1/", run, ":retry HTTP/1.1\r\n", host,
                                          "Accept: */*\r\n\r\n"));
  EXPECT_THAT(retry, StartsWith("HTTP/1.1 200")) << retry;
  EXPECT_THAT(retry, HasSubstr("\"state\":\"QUEUED\""));

  // A malformed run id is bad input, as over gRPC; not a missing resource.
  ExpectError(Get("/v1/runs/abc"), 400, "INVALID_ARGUMENT", "name", "is not a run id");
  ExpectError(Post("/v1/runs/x1:cancel", ""), 400, "INVALID_ARGUMENT", "name");
  ExpectError(Get("/v1/runs/abc/points"), 400, "INVALID_ARGUMENT", "name");
  ExpectError(Get("/v1/nothing"), 404, "NOT_FOUND", "");

  // A method a resource does not take: 405, and Allow says which it does.
  auto del = Client()->Delete(absl::StrCat("/v1/", run).c_str());
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 405) << del->body;
  EXPECT_EQ(del->get_header_value("Allow"), "GET, HEAD");
  ExpectError({del->status, del->body}, 405, "UNIMPLEMENTED", "", "use GET, HEAD");
  auto put = Client()->Put("/v1/runs", "{}", "application/json");
  ASSERT_TRUE(put);
  EXPECT_EQ(put->status, 405);
  EXPECT_EQ(put->get_header_value("Allow"), "GET, HEAD, POST");
  const std::string get_cancel = RawRequest(
      http_port_, absl::StrCat("GET /v1/", run, ":cancel HTTP/1.1\r\n", host, "\r\n"));
  EXPECT_THAT(get_cancel, StartsWith("HTTP/1.1 405"));
  EXPECT_THAT(get_cancel, HasSubstr("Allow: POST\r\n"));

  // A body over the limit: the body's code is the response's.
  const auto huge = Post("/v1/runs", std::string(2 << 20, ' '));
  EXPECT_EQ(huge.first, 413);
  EXPECT_EQ(Field(Field(ParseJson(huge.second), "error").struct_value(), "code").number_value(),
            413)
      << huge.second;

  // Responses that only set content (CSV, a plot) count as what was sent.
  EXPECT_EQ(Get(absl::StrCat("/v1/", run, "/points?format=csv")).first, 200);
  const auto metrics = Get("/metrics");
  ASSERT_EQ(metrics.first, 200);
  EXPECT_FALSE(absl::StrContains(metrics.second, "code=\"-1\"")) << metrics.second;
  EXPECT_THAT(metrics.second,
              HasSubstr(R"(tapsim_requests_total{face="http",method="GET /v1/runs/{id}/points",code="200"} 1)"));
  EXPECT_THAT(metrics.second,
              HasSubstr(R"(tapsim_requests_total{face="http",method="POST /v1/runs",code="413"} 1)"));
  EXPECT_THAT(metrics.second,
              HasSubstr(R"(tapsim_requests_total{face="http",method="DELETE /v1/runs/{id}",code="405"} 1)")
              ) << "a 405 is its path's, under the method asked";
}

TEST_F(RestTest, StreamsAndWorkerCallsAreCountedApartFromRequests) {
  StartServer(/*workers=*/1);
  const std::string run = Submit(SpecJson(8));
  EXPECT_EQ(WaitFinal(run), "SUCCEEDED");
  // A stream is counted when the server lets it go, just after its last
  // bytes reached the client: wait (up to 10 s) for that.
  const std::string watch_line =
      R"(tapsim_streams_total{face="http",method="GET /v1/runs/{id}:watch",code="200"} 1)";
  std::pair<int, std::string> metrics;
  for (int i = 0; i < 100; ++i) {
    metrics = Get("/metrics");
    if (metrics.first != 200 ||
        (absl::StrContains(metrics.second, watch_line) &&
         absl::StrContains(metrics.second, R"(method="TaskStream",code="OK")"))) {
      break;
    }
    absl::SleepFor(absl::Milliseconds(100));
  }
  ASSERT_EQ(metrics.first, 200);
  const std::string& m = metrics.second;
  // The SSE watch is a stream: in its own family, not the request histogram.
  EXPECT_THAT(m, HasSubstr("# TYPE tapsim_streams_total counter"));
  EXPECT_THAT(m, HasSubstr("# TYPE tapsim_stream_duration_seconds histogram"));
  EXPECT_THAT(m, HasSubstr(R"(tapsim_streams_total{face="http",method="GET /v1/runs/{id}:watch",code="200"} 1)"));
  EXPECT_FALSE(absl::StrContains(
      m, R"(tapsim_request_duration_seconds_count{face="http",method="GET /v1/runs/{id}:watch")"));
  // The embedded worker's WorkerQueue calls, counted (issue 8 left them out).
  EXPECT_THAT(m, HasSubstr(R"(tapsim_requests_total{face="grpc",method="LeaseTask",code="OK"})"));
  EXPECT_THAT(m, HasSubstr(R"(tapsim_requests_total{face="grpc",method="CompleteTask",code="OK"})"));
  EXPECT_THAT(m, HasSubstr(R"(tapsim_streams_total{face="grpc",method="TaskStream",code="OK"})"));
  EXPECT_FALSE(absl::StrContains(m, R"(tapsim_request_duration_seconds_count{face="grpc",method="TaskStream")"));
}

TEST_F(RestTest, WatchResumesAfterLastEventId) {
  StartServer(/*workers=*/1);
  const std::string run = Submit(SpecJson(9));
  // Read the first two events, hang up, then come back after the second.
  const std::vector<Event> first = Watch(run, 0, 2);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first[0].name, "snapshot");
  const std::vector<Event> rest = Watch(run, first[1].id);
  ASSERT_FALSE(rest.empty());
  EXPECT_NE(rest.front().name, "snapshot");  // a resumed watch gets no snapshot
  EXPECT_GT(rest.front().id, first[1].id);
  EXPECT_EQ(rest.back().name, "run");
  EXPECT_EQ(Str(Field(rest.back().data, "run").struct_value(), "state"), "SUCCEEDED");
  // A watch of a finished run: its snapshot, then the final run at once.
  const std::vector<Event> done = Watch(run);
  ASSERT_GE(done.size(), 1u);
  EXPECT_EQ(done.front().name, "snapshot");
}

// examples/rest_sweep.py, the Python (standard library) client of the README.
TEST_F(RestTest, PythonExampleSubmitsWatchesAndFetchesASweep) {
  if (::tapsim::testing::RunProcess({"/usr/bin/env", "python3", "--version"}, 30).exit_code != 0) {
    GTEST_SKIP() << "python3 is not installed";
  }
  StartServer(/*workers=*/2);
  const std::string out = dir_ + "/example";
  const ::tapsim::testing::ProcessResult r = ::tapsim::testing::RunProcess(
      {"/usr/bin/env", "python3", TAPSIM_SOURCE_DIR "/examples/rest_sweep.py", "--url",
       absl::StrCat("http://127.0.0.1:", http_port_), "--particles", "40", "--eps", "0.5,2",
       "--equilibrate", "2", "--average", "6", "--out", out},
      300);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("runs/1: SUCCEEDED"));
  EXPECT_THAT(r.out, HasSubstr("epsilon"));
  for (const char* file : {"points.csv", "samples.csv", "run.json", "point-0.xyz", "point-1.xyz"}) {
    const std::string text = ::tapsim::testing::ReadFileOrEmpty(absl::StrCat(out, "/", file));
    EXPECT_FALSE(text.empty()) << file;
  }
  std::vector<std::string> samples = absl::StrSplit(
      ::tapsim::testing::ReadFileOrEmpty(out + "/samples.csv"), '\n', absl::SkipEmpty());
  EXPECT_EQ(samples.size(), 13u);  // the header and 2 x 6 taps
  const google::protobuf::Struct run =
      ParseJson(::tapsim::testing::ReadFileOrEmpty(out + "/run.json"));
  // The owner is the caller's token's user (with --no-auth: "anonymous").
  EXPECT_EQ(Str(run, "owner"), "anonymous");
  EXPECT_EQ(Str(run, "state"), "SUCCEEDED");
}

}  // namespace
}  // namespace tapsim
