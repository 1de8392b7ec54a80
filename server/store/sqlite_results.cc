// SqliteStore: reading results (samples, summaries) and the event log.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/store/page_token.h"
#include "server/store/record_columns.h"
#include "server/store/sqlite_store.h"

namespace tapsim::store {
namespace {

using internal::Stmt;

constexpr int kMaxEventsPerRead = 10000;

const std::string& SampleSelect() {
  static const std::string* const kSql = new std::string(absl::StrCat(
      "SELECT ", internal::ColumnList<sim::Sample>(internal::SampleColumns{}), " FROM samples "));
  return *kSql;
}

}  // namespace

absl::StatusOr<SamplePage> SqliteStore::GetSamples(int64_t run_id, const PageRequest& page) {
  TAPSIM_ASSIGN_OR_RETURN(int size, internal::PageSize(page.page_size, kMaxSamplePageSize));
  int64_t after_point = -1, after_tap = -1;
  if (!page.page_token.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(std::vector<int64_t> t,
                            internal::ParsePageToken(page.page_token, "samples", 3));
    if (t[0] != run_id) {
      return absl::InvalidArgumentError("page_token: it was issued for another run");
    }
    after_point = t[1];
    after_tap = t[2];
  }
  absl::MutexLock lock(&mu_);
  TAPSIM_RETURN_IF_ERROR(CheckRunExists(run_id));
  TAPSIM_ASSIGN_OR_RETURN(Stmt q,
                          db_->Prepare(absl::StrCat(SampleSelect(),
                                                    "WHERE run_id = ? AND (point, tap) > (?, ?) "
                                                    "ORDER BY point, tap LIMIT ?")));
  q.BindAll(run_id, after_point, after_tap, static_cast<int64_t>(size) + 1);
  SamplePage out;
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    if (!row) break;
    if (out.samples.size() == static_cast<size_t>(size)) {
      const sim::Sample& last = out.samples.back();
      out.next_page_token = internal::MakePageToken("samples", {run_id, last.point, last.tap});
      break;
    }
    sim::Sample sample;
    TAPSIM_RETURN_IF_ERROR(internal::ReadColumns(q, 0, internal::SampleColumns{}, sample));
    out.samples.push_back(sample);
  }
  return out;
}

absl::StatusOr<std::vector<sim::Sample>> SqliteStore::SamplesAfter(int64_t run_id, int point,
                                                                    int64_t after_tap,
                                                                    int limit) {
  if (limit < 1)
    return absl::InvalidArgumentError(absl::StrCat("limit: must be >= 1, got ", limit));
  limit = std::min(limit, kMaxSamplePageSize);
  absl::MutexLock lock(&mu_);
  TAPSIM_RETURN_IF_ERROR(CheckRunExists(run_id));
  TAPSIM_ASSIGN_OR_RETURN(Stmt q,
                          db_->Prepare(absl::StrCat(SampleSelect(),
                                                    "WHERE run_id = ? AND point = ? AND tap > ? "
                                                    "ORDER BY tap LIMIT ?")));
  q.BindAll(run_id, static_cast<int64_t>(point), after_tap, static_cast<int64_t>(limit));
  std::vector<sim::Sample> out;
  TAPSIM_RETURN_IF_ERROR(internal::ReadRows(q, internal::SampleColumns{}, out));
  return out;
}

absl::StatusOr<std::vector<sim::PointSummary>> SqliteStore::GetSummaries(int64_t run_id) {
  absl::MutexLock lock(&mu_);
  TAPSIM_RETURN_IF_ERROR(CheckRunExists(run_id));
  static const std::string* const kSql = new std::string(absl::StrCat(
      "SELECT point, ", internal::ColumnList<sim::PointSummary>(internal::SummaryColumns{}),
      " FROM summaries WHERE run_id = ? ORDER BY point"));
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(*kSql));
  q.Bind(1, run_id);
  std::vector<sim::PointSummary> out;
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    if (!row) break;
    sim::PointSummary s;
    s.point = static_cast<int>(q.Int(0));
    // An entry of n(s) this build cannot read is skipped, never the run's
    // results: one bad row (written before n(s) was checked on write) must
    // not make a run unreadable.
    std::string skipped;
    TAPSIM_RETURN_IF_ERROR(internal::ReadColumns(q, 1, internal::SummaryColumns{}, s, &skipped));
    if (!skipped.empty() && options_.log) {
      options_.log(absl::StrCat("run ", run_id, " point ", s.point,
                                ": skipped unreadable entries of ", skipped));
    }
    out.push_back(s);
  }
  return out;
}

absl::StatusOr<PackingRecord> SqliteStore::GetPacking(int64_t run_id, int point) {
  absl::MutexLock lock(&mu_);
  TAPSIM_RETURN_IF_ERROR(CheckRunExists(run_id));
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare("SELECT task_index, format, data FROM packings "
                                               "WHERE run_id = ? AND point = ?"));
  TAPSIM_ASSIGN_OR_RETURN(bool row, q.BindAll(run_id, static_cast<int64_t>(point)).Step());
  if (!row) {
    return absl::NotFoundError(
        absl::StrCat("run ", run_id, " has no packing of point ", point, " (yet)"));
  }
  return PackingRecord{point, static_cast<int>(q.Int(0)), q.Text(1), q.Text(2)};
}

absl::StatusOr<std::vector<Event>> SqliteStore::EventsAfter(int64_t run_id, int64_t after_seq,
                                                            int limit) {
  if (limit < 1)
    return absl::InvalidArgumentError(absl::StrCat("limit: must be >= 1, got ", limit));
  limit = std::min(limit, kMaxEventsPerRead);
  absl::MutexLock lock(&mu_);
  if (run_id != 0) TAPSIM_RETURN_IF_ERROR(CheckRunExists(run_id));
  // Two texts rather than "(? = 0 OR run_id = ?)", so that the per-run read
  // uses the (run_id, seq) index.
  static const std::string* const kAll =
      new std::string(absl::StrCat("SELECT ", internal::ColumnList<Event>(internal::EventColumns{}),
                                   " FROM events WHERE seq > ?2 ORDER BY seq LIMIT ?3"));
  static const std::string* const kOfRun = new std::string(
      absl::StrCat("SELECT ", internal::ColumnList<Event>(internal::EventColumns{}),
                   " FROM events WHERE run_id = ?1 AND seq > ?2 ORDER BY seq LIMIT ?3"));
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(run_id == 0 ? *kAll : *kOfRun));
  if (run_id != 0) q.Bind(1, run_id);
  q.Bind(2, after_seq).Bind(3, limit);
  std::vector<Event> out;
  TAPSIM_RETURN_IF_ERROR(internal::ReadRows(q, internal::EventColumns{}, out));
  return out;
}

}  // namespace tapsim::store
