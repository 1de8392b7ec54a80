#include "server/http/sse_watch.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "server/http/http_auth.h"
#include "server/http/query.h"
#include "server/http/rest_reply.h"
#include "server/record_convert.h"
#include "util/status_macros.h"
#include "wire/json.h"
// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

namespace tapsim::server::internal {
namespace pb = ::tapsim::v1;
namespace {

// A watch stream with nothing to say sends a comment this often, so proxies
// keep it open and a gone client is noticed.
constexpr absl::Duration kKeepalive = absl::Seconds(15);

// What a watch refused for want of a free stream is told to wait, in seconds.
constexpr const char* kRetryAfterSeconds = "5";

// The client reconnects (Last-Event-ID) to the restarted server.
constexpr const char* kShuttingDown =
    "event: error\ndata: {\"error\":{\"code\":503,\"status\":"
    "\"UNAVAILABLE\",\"message\":\"the server is shutting down; watch "
    "again\"}}\n\n";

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

// Where a watch starts and what it sends.
struct WatchFrom {
  int64_t after_seq = 0;
  bool samples = false;
};

absl::StatusOr<WatchFrom> ParseWatchRequest(const httplib::Request& req) {
  const Query q(req);
  TAPSIM_RETURN_IF_ERROR(q.Only({"afterSeq", "includeSamples"}));
  TAPSIM_ASSIGN_OR_RETURN(std::optional<int64_t> after, q.Int("afterSeq"));
  WatchFrom from;
  TAPSIM_ASSIGN_OR_RETURN(from.samples, q.Bool("includeSamples"));
  // An EventSource that reconnects says where it stopped.
  const std::string last = req.get_header_value("Last-Event-ID");
  from.after_seq = after.value_or(0);
  if (!last.empty() && !absl::SimpleAtoi(last, &from.after_seq)) {
    return absl::InvalidArgumentError(
        absl::StrCat("Last-Event-ID: '", last, "' is not an event id"));
  }
  if (from.after_seq < 0) return absl::InvalidArgumentError("afterSeq: must be >= 0");
  return from;
}

bool Send(httplib::DataSink& sink, absl::Time* last_write, const std::string& frame) {
  *last_write = absl::Now();
  return sink.write(frame.data(), frame.size());
}

// Ends the stream after `frame` (whether or not it could be written).
bool EndWith(httplib::DataSink& sink, absl::Time* last_write, const std::string& frame) {
  Send(sink, last_write, frame);
  sink.done();
  return true;
}

std::string ErrorFrame(const absl::Status& status) {
  httplib::Response error;
  SendError(error, status);
  return absl::StrCat("event: error\ndata: ", error.body, "\n\n");
}

std::string EventFrame(const pb::WatchRunEvent& event) {
  return absl::StrCat("id: ", event.seq(), "\nevent: ", EventName(event),
                      "\ndata: ", wire::MessageToJson(event, false), "\n\n");
}

}  // namespace

void SseWatch::Serve(const httplib::Request& req, httplib::Response& res) const {
  auto timer = std::make_shared<Metrics::Timer>(metrics_, "http", "GET /v1/runs/{id}:watch",
                                                Metrics::kStream);
  const absl::Status st = Open(req, res, timer);
  if (!st.ok()) {
    SendError(res, st);
    if (absl::IsResourceExhausted(st)) res.set_header("Retry-After", kRetryAfterSeconds);
    timer->Done(absl::StrCat(res.status));
  }
}

absl::Status SseWatch::Open(const httplib::Request& req, httplib::Response& res,
                            std::shared_ptr<Metrics::Timer> timer) const {
  TAPSIM_ASSIGN_OR_RETURN(const Principal who, HttpCaller(auth_, req));
  TAPSIM_RETURN_IF_ERROR(Authorize(who, Method::kWatchRun));
  TAPSIM_ASSIGN_OR_RETURN(const WatchFrom from, ParseWatchRequest(req));
  TAPSIM_ASSIGN_OR_RETURN(int64_t id, ParseRunName(RunPath(req)));
  // The stream's place, held by the content provider until httplib drops it.
  TAPSIM_ASSIGN_OR_RETURN(WatchSlots::Slot acquired, slots_->Acquire("--max-sse-watches"));
  auto slot = std::make_shared<WatchSlots::Slot>(std::move(acquired));
  TAPSIM_ASSIGN_OR_RETURN(std::unique_ptr<RunWatch> w,
                          core_->Watch(id, from.after_seq, from.samples));
  std::shared_ptr<RunWatch> watch(std::move(w));
  auto last_write = std::make_shared<absl::Time>(absl::Now());
  res.set_header("Cache-Control", "no-cache");
  res.set_chunked_content_provider(
      "text/event-stream",
      [self = *this, watch, id, last_write, slot](size_t, httplib::DataSink& sink) {
        return self.Pump(*watch, id, last_write.get(), sink);
      },
      [timer, slot](bool) { timer->Done("200"); });
  return absl::OkStatus();
}

bool SseWatch::Pump(RunWatch& watch, int64_t id, absl::Time* last_write,
                    httplib::DataSink& sink) const {
  if (watch.done()) {
    sink.done();
    return true;
  }
  if (stopping_->load() || core_->draining()) return EndWith(sink, last_write, kShuttingDown);
  absl::StatusOr<std::vector<WatchUpdate>> updates = watch.Next(absl::Now() + poll_);
  if (!updates.ok()) return EndWith(sink, last_write, ErrorFrame(updates.status()));
  for (const WatchUpdate& u : *updates) {
    absl::StatusOr<pb::WatchRunEvent> event = WatchUpdateToProto(*core_, id, u);
    if (!event.ok()) return EndWith(sink, last_write, ErrorFrame(event.status()));
    if (!Send(sink, last_write, EventFrame(*event))) return false;  // the client went away
  }
  if (updates->empty() && absl::Now() - *last_write > kKeepalive) {
    return Send(sink, last_write, ": keepalive\n\n");
  }
  return true;
}

}  // namespace tapsim::server::internal
