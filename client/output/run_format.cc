#include "client/output/run_format.h"

#include <algorithm>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/output/progress.h"
#include "wire/spec_convert.h"
#include "wire/json.h"
#include "util/format.h"
#include "util/text.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;

std::string OrDash(const std::string& s) { return s.empty() ? "-" : s; }

// Line breaks and tabs as spaces, for one line of a table.
std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\t' || c == '\r') c = ' ';
  }
  return s;
}

std::string Age(const google::protobuf::Timestamp& t, absl::Time now) {
  if (!IsSet(t)) return "";
  return absl::StrCat(" (", Progress::FormatDuration(absl::ToDoubleSeconds(now - ToAbslTime(t))),
                      " ago)");
}

// "epsilon 0.1, 0.5, 1" or, for long lists, "epsilon 0.1 .. 3 (12 points)".
std::string Intensities(const v1::SweepSpec& s) {
  const std::string kind =
      absl::AsciiStrToLower(v1::SweepSpec::IntensityKind_Name(s.intensity_kind()));
  std::vector<std::string> values;
  for (double v : s.intensities()) values.push_back(ShortestDouble(v));
  if (values.size() <= 6) return absl::StrCat(kind, " ", absl::StrJoin(values, ", "));
  return absl::StrCat(kind, " ", values.front(), " .. ", values.back(), " (", values.size(),
                      " points)");
}

}  // namespace

std::string Count(int64_t n, absl::string_view noun) {
  return absl::StrCat(n, " ", noun, n == 1 ? "" : "s");
}

std::string SpecSummary(const v1::SweepSpec& s) {
  return absl::StrFormat(
      "model %s, %d %s, W=%s%s %s; %s; (%d + %d) taps per point, measured every %d, %s, seed %d",
      ModelName(s), s.particles(), s.dim() == 3 ? "spheres" : "disks", ShortestDouble(s.width()),
      s.dim() == 3 ? absl::StrCat(" D=", ShortestDouble(s.depth())) : "",
      absl::AsciiStrToLower(v1::SweepSpec::Boundary_Name(s.boundary())), Intensities(s),
      s.equilibrate(), s.average(), s.every(),
      absl::AsciiStrToLower(v1::SweepSpec::Protocol_Name(s.protocol())), s.seed());
}

namespace {

std::string TaskLines(const v1::RunSnapshot& snapshot, absl::Time now) {
  std::string out =
      absl::StrFormat("  %-6s  %-10s  %-9s  %7s  %-21s  %10s  %-24s  %s\n", "task", "points",
                      "state", "attempt", "taps", "taps/s", "worker", "heartbeat");
  for (const v1::TaskProgress& t : snapshot.tasks()) {
    std::string task = t.task();
    if (const size_t slash = task.rfind('/'); slash != std::string::npos)
      task = task.substr(slash + 1);
    std::vector<int> points(t.points().begin(), t.points().end());
    std::string pts = points.size() <= 3 ? absl::StrJoin(points, ",")
                                         : absl::StrCat(points.front(), "-", points.back());
    const std::string taps = absl::StrFormat("%d/%d (%.0f%%)", t.taps_done(), t.taps_total(),
                                             ProgressPercent(t.taps_done(), t.taps_total()));
    const std::string rate =
        t.taps_per_second() > 0 ? absl::StrFormat("%.3g", t.taps_per_second()) : "-";
    const std::string beat =
        IsSet(t.last_heartbeat_time())
            ? absl::StrCat(
                  Progress::FormatDuration(std::max(
                      0.0, absl::ToDoubleSeconds(now - ToAbslTime(t.last_heartbeat_time())))),
                  " ago")
            : "-";
    absl::StrAppendFormat(&out, "  %-6s  %-10s  %-9s  %7d  %-21s  %10s  %-24s  %s\n", task, pts,
                          TaskStateName(t.state()), t.attempt(), taps, rate, OrDash(TerminalSafe(t.worker())),
                          beat);
    if (!t.error().empty()) {
      absl::StrAppend(&out, "          last error: ", OneLine(TerminalSafe(t.error())), "\n");
    }
  }
  return out;
}

// "3" of "runs/12/tasks/3".
std::string TaskIndexOf(const std::string& name) {
  const size_t slash = name.rfind('/');
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

}  // namespace

const char kRunsCsvHeader[] =
    "run,model,state,taps_done,taps_total,progress,label,tags,owner,created,started,finished,"
    "spec_hash,code_version,error";

bool IsSet(const google::protobuf::Timestamp& t) { return t.seconds() != 0 || t.nanos() != 0; }

absl::Time ToAbslTime(const google::protobuf::Timestamp& t) {
  return absl::FromUnixSeconds(t.seconds()) + absl::Nanoseconds(t.nanos());
}

std::string FormatTimestamp(const google::protobuf::Timestamp& t) {
  if (!IsSet(t)) return "";
  return absl::FormatTime("%Y-%m-%dT%H:%M:%SZ", ToAbslTime(t), absl::UTCTimeZone());
}

std::string StateName(v1::Run::State state) {
  return state == v1::Run::STATE_UNSPECIFIED ? "?" : v1::Run::State_Name(state);
}

std::string TaskStateName(v1::Task::State state) {
  return state == v1::Task::STATE_UNSPECIFIED ? "?" : v1::Task::State_Name(state);
}

std::string ModelName(const v1::SweepSpec& spec) {
  return spec.model() == v1::SweepSpec::MODEL_UNSPECIFIED ? "?"
                                                          : v1::SweepSpec::Model_Name(spec.model());
}

bool IsFinal(v1::Run::State state) {
  return state == v1::Run::SUCCEEDED || state == v1::Run::FAILED || state == v1::Run::CANCELLED;
}

double ProgressPercent(int64_t done, int64_t total) {
  if (total <= 0) return 0;
  return std::clamp(100.0 * static_cast<double>(done) / static_cast<double>(total), 0.0, 100.0);
}

std::string ProtoJson(const google::protobuf::Message& message) {
  std::string json = wire::MessageToJson(message);
  if (json.empty() || json.back() != '\n') json += '\n';
  return json;
}

std::string CsvField(absl::string_view text) {
  if (text.find_first_of(",\"\r\n") == absl::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string RunsCsv(const std::vector<v1::Run>& runs) {
  std::string out = absl::StrCat(kRunsCsvHeader, "\n");
  for (const v1::Run& r : runs) {
    const std::vector<std::string> fields = {
        CsvField(r.name()),
        ModelName(r.spec()),
        StateName(r.state()),
        absl::StrCat(r.taps_done()),
        absl::StrCat(r.taps_total()),
        ShortestDouble(ProgressPercent(r.taps_done(), r.taps_total())),
        CsvField(TerminalSafe(r.label())),
        CsvField(TerminalSafe(absl::StrJoin(r.tags(), ";"))),
        CsvField(TerminalSafe(r.owner())),
        FormatTimestamp(r.create_time()),
        FormatTimestamp(r.start_time()),
        FormatTimestamp(r.finish_time()),
        r.spec_hash(),
        CsvField(r.code_version()),
        CsvField(TerminalSafe(r.error()))};
    absl::StrAppend(&out, absl::StrJoin(fields, ","), "\n");
  }
  return out;
}

std::string RunsTable(const std::vector<v1::Run>& runs) {
  constexpr size_t kLabelWidth = 32;
  std::string out = absl::StrFormat("%-10s  %-5s  %-9s  %8s  %-*s  %-20s  %s\n", "run", "model",
                                    "state", "progress", kLabelWidth, "label", "created", "owner");
  for (const v1::Run& r : runs) {
    std::string label = TerminalSafe(r.label());
    for (char& c : label) {
      if (c == '\n' || c == '\t' || c == '\r') c = ' ';
    }
    if (label.size() > kLabelWidth) label = label.substr(0, kLabelWidth - 3) + "...";
    absl::StrAppendFormat(
        &out, "%-10s  %-5s  %-9s  %7.1f%%  %-*s  %-20s  %s\n", r.name(), ModelName(r.spec()),
        StateName(r.state()), ProgressPercent(r.taps_done(), r.taps_total()), kLabelWidth,
        OrDash(label), OrDash(FormatTimestamp(r.create_time())), OrDash(TerminalSafe(r.owner())));
  }
  return out;
}

std::string RunDetails(const v1::Run& run, const v1::RunSnapshot* snapshot, absl::Time now) {
  std::string out = absl::StrCat(run.name(), ": ", StateName(run.state()), "\n");
  absl::StrAppend(&out, "  spec      ", SpecSummary(run.spec()), "\n");
  if (!run.spec().preset().empty())
    absl::StrAppend(&out, "  preset    ", run.spec().preset(), "\n");
  if (!run.label().empty()) absl::StrAppend(&out, "  label     ", TerminalSafe(run.label()), "\n");
  if (!run.tags().empty())
    absl::StrAppend(&out, "  tags      ", TerminalSafe(absl::StrJoin(run.tags(), " ")), "\n");
  absl::StrAppend(&out, "  owner     ", OrDash(TerminalSafe(run.owner())), "\n");
  absl::StrAppend(&out, "  created   ", OrDash(FormatTimestamp(run.create_time())),
                  Age(run.create_time(), now), "\n");
  absl::StrAppend(&out, "  started   ", OrDash(FormatTimestamp(run.start_time())),
                  Age(run.start_time(), now), "\n");
  absl::StrAppend(&out, "  finished  ", OrDash(FormatTimestamp(run.finish_time())),
                  Age(run.finish_time(), now), "\n");
  absl::StrAppendFormat(&out, "  progress  %d/%d taps (%.1f%%)\n", run.taps_done(),
                        run.taps_total(), ProgressPercent(run.taps_done(), run.taps_total()));
  if (!run.code_version().empty()) absl::StrAppend(&out, "  code      ", run.code_version(), "\n");
  absl::StrAppend(&out, "  spec hash ", OrDash(run.spec_hash()), "\n");
  if (!run.error().empty()) absl::StrAppend(&out, "  error     ", TerminalSafe(run.error(), true), "\n");
  if (snapshot != nullptr && snapshot->tasks_size() > 0) {
    absl::StrAppendFormat(&out, "  %d of %s finished\n", snapshot->summaries_size(),
                          Count(run.spec().intensities_size(), "point"));
    absl::StrAppend(&out, TaskLines(*snapshot, now));
  }
  return out;
}

const char kStatusCsvExtraColumns[] = "task_attempts,task_errors";

std::string StatusCsv(const v1::Run& run, const v1::RunSnapshot* snapshot) {
  std::string csv = RunsCsv({run});
  // The header and the row, each with the task columns appended.
  const size_t header_end = csv.find('\n');
  std::vector<std::string> attempts, errors;
  if (snapshot != nullptr) {
    for (const v1::TaskProgress& t : snapshot->tasks()) {
      attempts.push_back(absl::StrCat(t.attempt()));
      if (!t.error().empty()) {
        errors.push_back(absl::StrCat("task ", TaskIndexOf(t.task()), ": ", OneLine(TerminalSafe(t.error()))));
      }
    }
  }
  std::string out = absl::StrCat(csv.substr(0, header_end), ",", kStatusCsvExtraColumns, "\n");
  std::string row = csv.substr(header_end + 1);
  if (!row.empty() && row.back() == '\n') row.pop_back();
  absl::StrAppend(&out, row, ",", absl::StrJoin(attempts, ";"), ",",
                  CsvField(absl::StrJoin(errors, "; ")), "\n");
  return out;
}

std::string StatusJson(const v1::Run& run, const v1::RunSnapshot* snapshot) {
  std::string json = ProtoJson(run);
  // Appended as the object's last member: "tasks", each a TaskProgress.
  const size_t close = json.rfind('}');
  std::string tasks = "[";
  if (snapshot != nullptr) {
    for (int i = 0; i < snapshot->tasks_size(); ++i) {
      std::string task = ProtoJson(snapshot->tasks(i));
      while (!task.empty() && task.back() == '\n') task.pop_back();
      // Indented one level further, inside the array.
      std::string indented = "\n    ";
      for (char c : task) {
        indented += c;
        if (c == '\n') indented += "    ";
      }
      absl::StrAppend(&tasks, i == 0 ? "" : ",", indented);
    }
    if (snapshot->tasks_size() > 0) tasks += "\n  ";
  }
  tasks += "]";
  std::string head = json.substr(0, close);
  while (!head.empty() && (head.back() == '\n' || head.back() == ' ')) head.pop_back();
  return absl::StrCat(head, ",\n  \"tasks\": ", tasks, "\n}\n");
}

std::string RunChange(const tapsim::v1::Run& run, const std::string& format) {
  if (format == "json") return ProtoJson(run);
  if (format == "csv") return RunsCsv({run});
  return absl::StrFormat("%s: %s (%d/%d taps done)\n", run.name(), StateName(run.state()),
                         run.taps_done(), run.taps_total());
}

}  // namespace tapsim::client
