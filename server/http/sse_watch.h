// GET /v1/runs/{id}:watch: a run's watch (ServiceCore::Watch) as a stream of
// server-sent events, one per update:
//   id: SEQ
//   event: snapshot|progress|samples|summary|run
//   data: the WatchRunEvent in protobuf's JSON mapping
// Query: ?afterSeq=&includeSamples=; an EventSource that reconnects sends
// Last-Event-ID instead. A stream with nothing to say sends a comment now and
// then; one that fails, or whose server stops or drains, ends with an
// "event: error" whose data is the REST error body.
//
// Each open stream holds a thread of the REST face's pool for as long as it
// lasts, so at most WatchSlots::max() are open at once (RestOptions::
// max_watch_streams, well below the pool): one more is answered 429 with a
// JSON error and Retry-After, and the short calls always find a thread. A
// stream whose client went away gives its place back at its next write (a
// keepalive at the latest).
#ifndef TAPSIM_SERVER_HTTP_SSE_WATCH_H_
#define TAPSIM_SERVER_HTTP_SSE_WATCH_H_

#include <atomic>
#include <cstdint>
#include <memory>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "server/auth.h"
#include "server/metrics.h"
#include "server/service_core.h"
#include "server/watch_slots.h"

namespace httplib {
struct Request;
struct Response;
class DataSink;
}  // namespace httplib

namespace tapsim::server::internal {

// The watch route's handler; a small value, copied into every stream it opens.
class SseWatch {
 public:
  // `core` and `stopping` (true once the server stops) must outlive every
  // stream; `poll`: how often a stream checks for events and for the server
  // stopping; `metrics` may be null.
  // `auth` (null: no tokens, --no-auth) names the caller, who needs the
  // WatchRun right. `slots` (must outlive every stream too) caps the streams
  // open at once.
  SseWatch(ServiceCore* core, const Authenticator* auth, const std::atomic<bool>* stopping,
           absl::Duration poll, Metrics* metrics, WatchSlots* slots)
      : core_(core),
        auth_(auth),
        stopping_(stopping),
        poll_(poll),
        metrics_(metrics),
        slots_(slots) {}

  // Opens the watch and hands httplib the stream, or answers a JSON error.
  void Serve(const httplib::Request& req, httplib::Response& res) const;

 private:
  absl::Status Open(const httplib::Request& req, httplib::Response& res,
                    std::shared_ptr<Metrics::Timer> timer) const;
  // One call of httplib's content provider: the events that came within
  // poll_, or a keepalive. False when the client went away.
  bool Pump(RunWatch& watch, int64_t id, absl::Time* last_write, httplib::DataSink& sink) const;

  ServiceCore* const core_;
  const Authenticator* const auth_;
  const std::atomic<bool>* const stopping_;
  const absl::Duration poll_;
  Metrics* const metrics_;
  WatchSlots* const slots_;
};

}  // namespace tapsim::server::internal

#endif  // TAPSIM_SERVER_HTTP_SSE_WATCH_H_
