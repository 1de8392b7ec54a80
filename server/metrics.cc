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

void Metrics::Record(absl::string_view face, absl::string_view method, absl::string_view code,
                     absl::Duration latency) {
  const double seconds = absl::ToDoubleSeconds(latency);
  absl::MutexLock lock(&mu_);
  Series& s = series_[Key(std::string(face), std::string(method), std::string(code))];
  ++s.count;
  s.sum_seconds += seconds;
  for (size_t b = 0; b < kBuckets.size(); ++b) {
    if (seconds <= kBuckets[b]) {
      ++s.buckets[b];
      break;
    }
  }
}

std::string Metrics::Render(const std::vector<GaugeFamily>& gauges) const {
  std::string out;
  {
    absl::MutexLock lock(&mu_);
    absl::StrAppend(&out,
                    "# HELP tapsim_requests_total Requests served, by face (grpc, http), method "
                    "and status code.\n# TYPE tapsim_requests_total counter\n");
    for (const auto& [key, s] : series_) {
      const auto& [face, method, code] = key;
      absl::StrAppend(&out, "tapsim_requests_total",
                      Labels({{"face", face}, {"method", method}, {"code", code}}), " ", s.count,
                      "\n");
    }
    absl::StrAppend(&out,
                    "# HELP tapsim_request_duration_seconds Time to serve a request (a watch: "
                    "until its stream ends), by face, method and status code.\n"
                    "# TYPE tapsim_request_duration_seconds histogram\n");
    for (const auto& [key, s] : series_) {
      const auto& [face, method, code] = key;
      const std::vector<std::pair<std::string, std::string>> base = {
          {"face", face}, {"method", method}, {"code", code}};
      int64_t cumulative = 0;
      for (size_t b = 0; b < kBuckets.size(); ++b) {
        cumulative += s.buckets[b];
        auto labels = base;
        labels.emplace_back("le", Number(kBuckets[b]));
        absl::StrAppend(&out, "tapsim_request_duration_seconds_bucket", Labels(labels), " ",
                        cumulative, "\n");
      }
      auto labels = base;
      labels.emplace_back("le", "+Inf");
      absl::StrAppend(&out, "tapsim_request_duration_seconds_bucket", Labels(labels), " ", s.count,
                      "\n");
      absl::StrAppend(&out, "tapsim_request_duration_seconds_sum", Labels(base), " ",
                      Number(s.sum_seconds), "\n");
      absl::StrAppend(&out, "tapsim_request_duration_seconds_count", Labels(base), " ", s.count,
                      "\n");
    }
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
