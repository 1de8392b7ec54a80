// Request counts and latencies of the server's faces, by method and code,
// rendered in Prometheus's text exposition format (version 0.0.4) together
// with gauges the caller samples at scrape time. Streams (a watch over SSE or
// gRPC, a worker's task stream) last minutes: they are counted apart, with
// durations in a histogram of their own, so the request-latency histogram
// holds requests only.
//
//   Metrics m;
//   { Metrics::Timer t(&m, "grpc", "SubmitSweep"); ...; t.Done("OK"); }
//   { Metrics::Timer t(&m, "grpc", "WatchRun", Metrics::kStream); ...; t.Done("OK"); }
//   std::string text = m.Render({{"tapsim_tasks", "Tasks by state.", {{{"state", "QUEUED"}}, 3}}});
//
// Thread-safe.
#ifndef TAPSIM_SERVER_METRICS_H_
#define TAPSIM_SERVER_METRICS_H_

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace tapsim::server {

// One sampled value of a gauge family: its labels and value.
struct GaugeSample {
  std::vector<std::pair<std::string, std::string>> labels;
  double value = 0;
};

struct GaugeFamily {
  std::string name;  // e.g. "tapsim_tasks"
  std::string help;
  std::string type = "gauge";  // or "counter" (a total sampled from elsewhere)
  std::vector<GaugeSample> samples;
};

class Metrics {
 public:
  // Upper bounds of the latency histogram's buckets, in seconds (+Inf after).
  static constexpr std::array<double, 12> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                      0.1,   0.25,   0.5,   1,    2.5,   10};
  // Those of the stream-duration histogram: a second to a day.
  static constexpr std::array<double, 12> kStreamBuckets = {
      1, 5, 10, 30, 60, 120, 300, 600, 1800, 3600, 4 * 3600, 24 * 3600};

  // What a Record is of: a request (tapsim_requests_total,
  // tapsim_request_duration_seconds) or a stream (tapsim_streams_total,
  // tapsim_stream_duration_seconds).
  enum Kind { kRequest, kStream };

  // One request: `face` "grpc" or "http", `method` the RPC or route,
  // `code` the status name ("OK", "NOT_FOUND") or the HTTP status ("200").
  void Record(absl::string_view face, absl::string_view method, absl::string_view code,
              absl::Duration latency, Kind kind = kRequest);

  // Times one request from construction to Done().
  class Timer {
   public:
    Timer(Metrics* metrics, absl::string_view face, absl::string_view method,
          Kind kind = kRequest)
        : metrics_(metrics), face_(face), method_(method), kind_(kind), start_(absl::Now()) {}
    void Done(absl::string_view code) {
      if (metrics_ != nullptr) metrics_->Record(face_, method_, code, absl::Now() - start_, kind_);
    }

   private:
    Metrics* const metrics_;
    const std::string face_, method_;
    const Kind kind_;
    const absl::Time start_;
  };

  // The request counters and histograms, then `gauges`.
  std::string Render(const std::vector<GaugeFamily>& gauges) const;

 private:
  struct Series {
    int64_t count = 0;
    double sum_seconds = 0;
    std::array<int64_t, kBuckets.size()> buckets{};  // cumulative at render
  };
  static_assert(kBuckets.size() == kStreamBuckets.size(), "Series holds either histogram");
  using Key = std::tuple<std::string, std::string, std::string>;  // face, method, code
  using SeriesMap = std::map<Key, Series>;
  static void Add(SeriesMap& map, const std::array<double, 12>& bounds, absl::string_view face,
                  absl::string_view method, absl::string_view code, double seconds);
  static void RenderFamily(const SeriesMap& map, const std::array<double, 12>& bounds,
                           absl::string_view counter, absl::string_view counter_help,
                           absl::string_view histogram, absl::string_view histogram_help,
                           std::string& out);
  mutable absl::Mutex mu_;
  SeriesMap series_ ABSL_GUARDED_BY(mu_);
  SeriesMap streams_ ABSL_GUARDED_BY(mu_);
};

// A Prometheus label value with \, " and newlines escaped.
std::string PrometheusLabelValue(absl::string_view value);

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_METRICS_H_
