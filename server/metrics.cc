#include "server/metrics.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "util/format.h"

namespace tapsim::server {
namespace {

std::string Labels(const std::vector<std::pair<std::string, std::string>>& labels) {
  if (labels.empty()) return "";
  std::vector<std::string> parts;
  for (const auto& [k, v] : labels)
    parts.push_back(absl::StrCat(k, "=\"", PrometheusLabelValue(v), "\""));
  return absl::StrCat("{", absl::StrJoin(parts, ","), "}");
}

std::string Number(double v) { return ShortestDouble(v); }

}  // namespace

std::string PrometheusLabelValue(absl::string_view value) {
  std::string out;
  for (char c : value) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

void Metrics::Add(SeriesMap& map, const std::array<double, 12>& bounds, absl::string_view face,
                  absl::string_view method, absl::string_view code, double seconds) {
  Series& s = map[Key(std::string(face), std::string(method), std::string(code))];
  ++s.count;
  s.sum_seconds += seconds;
  for (size_t b = 0; b < bounds.size(); ++b) {
    if (seconds <= bounds[b]) {
      ++s.buckets[b];
      break;
    }
  }
}

void Metrics::Record(absl::string_view face, absl::string_view method, absl::string_view code,
                     absl::Duration latency, Kind kind) {
  const double seconds = absl::ToDoubleSeconds(latency);
  absl::MutexLock lock(&mu_);
  if (kind == kStream) {
    Add(streams_, kStreamBuckets, face, method, code, seconds);
  } else {
    Add(series_, kBuckets, face, method, code, seconds);
  }
}

void Metrics::RenderFamily(const SeriesMap& map, const std::array<double, 12>& bounds,
                           absl::string_view counter, absl::string_view counter_help,
                           absl::string_view histogram, absl::string_view histogram_help,
                           std::string& out) {
  absl::StrAppend(&out, "# HELP ", counter, " ", counter_help, "\n# TYPE ", counter,
                  " counter\n");
  for (const auto& [key, s] : map) {
    const auto& [face, method, code] = key;
    absl::StrAppend(&out, counter, Labels({{"face", face}, {"method", method}, {"code", code}}),
                    " ", s.count, "\n");
  }
  absl::StrAppend(&out, "# HELP ", histogram, " ", histogram_help, "\n# TYPE ", histogram,
                  " histogram\n");
  for (const auto& [key, s] : map) {
    const auto& [face, method, code] = key;
    const std::vector<std::pair<std::string, std::string>> base = {
        {"face", face}, {"method", method}, {"code", code}};
    int64_t cumulative = 0;
    for (size_t b = 0; b < bounds.size(); ++b) {
      cumulative += s.buckets[b];
      auto labels = base;
      labels.emplace_back("le", Number(bounds[b]));
      absl::StrAppend(&out, histogram, "_bucket", Labels(labels), " ", cumulative, "\n");
    }
    auto labels = base;
    labels.emplace_back("le", "+Inf");
    absl::StrAppend(&out, histogram, "_bucket", Labels(labels), " ", s.count, "\n");
    absl::StrAppend(&out, histogram, "_sum", Labels(base), " ", Number(s.sum_seconds), "\n");
    absl::StrAppend(&out, histogram, "_count", Labels(base), " ", s.count, "\n");
  }
}

std::string Metrics::Render(const std::vector<GaugeFamily>& gauges) const {
  std::string out;
  {
    absl::MutexLock lock(&mu_);
    RenderFamily(series_, kBuckets, "tapsim_requests_total",
                 "Requests served, by face (grpc, http), method and status code.",
                 "tapsim_request_duration_seconds",
                 "Time to serve a request (streams apart), by face, method and status code.", out);
    RenderFamily(streams_, kStreamBuckets, "tapsim_streams_total",
                 "Streams ended (watches over gRPC and SSE, workers' task streams), by face, "
                 "method and status code.",
                 "tapsim_stream_duration_seconds",
                 "How long a stream stayed open, by face, method and status code.", out);
  }
  for (const GaugeFamily& g : gauges) {
    absl::StrAppend(&out, "# HELP ", g.name, " ", g.help, "\n# TYPE ", g.name, " ", g.type, "\n");
    for (const GaugeSample& s : g.samples) {
      absl::StrAppend(&out, g.name, Labels(s.labels), " ", Number(s.value), "\n");
    }
  }
  return out;
}

}  // namespace tapsim::server
