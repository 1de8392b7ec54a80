#include "client/commands/list.h"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "client/output/run_format.h"
#include "wire/status_mapping.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;

// The largest page ListRuns serves (tapsim.proto).
constexpr int kMaxPageSize = 1000;
constexpr int kMaxLimit = 100000;

absl::Status Bad(absl::string_view option, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("--", option, ": ", what));
}

absl::StatusOr<std::string> FilterTime(absl::string_view option, const std::string& text) {
  absl::Time t;
  std::string err;
  if (!absl::ParseTime(absl::RFC3339_full, text, &t, &err) &&
      !absl::ParseTime("%Y-%m-%d", text, absl::UTCTimeZone(), &t, &err)) {
    return Bad(option, absl::StrCat("'", text,
                                    "' is not a time: give RFC 3339 (2026-01-31T17:00:00Z, "
                                    "2026-01-31T18:00:00+01:00) or a date (2026-01-31, UTC)"));
  }
  return absl::FormatTime("%Y-%m-%dT%H:%M:%E*SZ", t, absl::UTCTimeZone());
}

std::string Quoted(absl::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

absl::StatusOr<std::string> BuildListFilter(const ListFilter& f) {
  std::vector<std::string> terms;
  if (!f.model.empty()) {
    const std::string model = absl::AsciiStrToUpper(f.model);
    v1::SweepSpec::Model m;
    if (!v1::SweepSpec::Model_Parse(model, &m) || m == v1::SweepSpec::MODEL_UNSPECIFIED) {
      return Bad("model", absl::StrCat("'", f.model, "' is not one of A, B, C, D"));
    }
    terms.push_back(absl::StrCat("model=", model));
  }
  if (!f.state.empty()) {
    const std::string state = absl::AsciiStrToUpper(f.state);
    v1::Run::State s;
    if (!v1::Run::State_Parse(state, &s) || s == v1::Run::STATE_UNSPECIFIED) {
      return Bad("state", absl::StrCat("'", f.state,
                                       "' is not one of QUEUED, RUNNING, SUCCEEDED, FAILED, "
                                       "CANCELLED"));
    }
    terms.push_back(absl::StrCat("state=", state));
  }
  if (!f.label.empty()) terms.push_back(absl::StrCat("label=", Quoted(f.label)));
  for (const auto& [key, value] : {std::pair{"tag", &f.tag}, std::pair{"owner", &f.owner}}) {
    if (value->empty()) continue;
    if (std::any_of(value->begin(), value->end(),
                    [](char c) { return absl::ascii_isspace(c) || c == '"'; })) {
      return Bad(key, absl::StrCat("'", *value, "' may hold no spaces or quotes"));
    }
    terms.push_back(absl::StrCat(key, "=", *value));
  }
  if (!f.created_after.empty()) {
    auto t = FilterTime("created-after", f.created_after);
    if (!t.ok()) return t.status();
    terms.push_back(absl::StrCat("created>", *t));
  }
  if (!f.created_before.empty()) {
    auto t = FilterTime("created-before", f.created_before);
    if (!t.ok()) return t.status();
    terms.push_back(absl::StrCat("created<", *t));
  }
  return absl::StrJoin(terms, " ");
}

absl::StatusOr<ListedRuns> ListAllRuns(v1::TapSim::StubInterface& stub, const std::string& filter,
                                       int limit, const std::string& page_token,
                                       const CallOptions& call) {
  ListedRuns listed;
  listed.next_page_token = page_token;
  do {
    v1::ListRunsRequest request;
    request.set_filter(filter);
    request.set_page_token(listed.next_page_token);
    request.set_page_size(std::min<int>(kMaxPageSize, limit - listed.runs.size()));
    v1::ListRunsResponse response;
    auto context = NewCallContext(call);
    const grpc::Status st = stub.ListRuns(context.get(), request, &response);
    if (!st.ok()) return wire::FromGrpcStatus(st);
    if (!response.next_page_token().empty() &&
        response.next_page_token() == listed.next_page_token) {
      return absl::InternalError("the server returned the same page token twice");
    }
    for (v1::Run& run : *response.mutable_runs()) {
      if (static_cast<int>(listed.runs.size()) < limit) listed.runs.push_back(std::move(run));
    }
    listed.next_page_token = response.next_page_token();
  } while (!listed.next_page_token.empty() && static_cast<int>(listed.runs.size()) < limit);
  return listed;
}

int ListCommand(const ListOptions& o, v1::TapSim::StubInterface& stub) {
  for (const absl::Status& st : {CheckFormat(o.format), CheckCallOptions(o.call)}) {
    if (!st.ok()) return ReportBadInput("list", st.message());
  }
  if (o.limit < 1 || o.limit > kMaxLimit) {
    return ReportBadInput("list", absl::StrCat("--limit: must be from 1 to ", kMaxLimit));
  }
  auto filter = BuildListFilter(o.filter);
  if (!filter.ok()) return ReportBadInput("list", filter.status().message());
  auto listed = ListAllRuns(stub, *filter, o.limit, o.page_token, o.call);
  if (!listed.ok()) return ReportError("list", listed.status(), o.call);
  if (o.format == "json") {
    v1::ListRunsResponse all;
    for (const v1::Run& run : listed->runs) *all.add_runs() = run;
    all.set_next_page_token(listed->next_page_token);
    std::fputs(ProtoJson(all).c_str(), stdout);
  } else {
    std::fputs((o.format == "csv" ? RunsCsv(listed->runs) : RunsTable(listed->runs)).c_str(),
               stdout);
  }
  if (!listed->next_page_token.empty()) {
    absl::FPrintF(stderr, "tapsim list: more runs match; the next page: --page-token %s\n",
                  listed->next_page_token);
  } else if (listed->runs.empty() && o.format == "table") {
    absl::FPrintF(stderr, "tapsim list: no runs%s\n", filter->empty() ? "" : " match the filter");
  }
  return 0;
}

int ListCommand(const ListOptions& o) {
  auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
  return ListCommand(o, *stub);
}

}  // namespace tapsim::client
