// SqliteStore: reading results (samples, summaries) and the event log.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/store/arch_sizes_column.h"
#include "server/store/page_token.h"
#include "server/store/sqlite_store.h"

namespace tapsim::store {
namespace {

using internal::Stmt;

constexpr int kMaxEventsPerRead = 10000;

constexpr char kSampleColumns[] =
    "SELECT point, tap, epsilon, expansion, phi, phi_half, bed_height, cm_height, arches, "
    "mean_arch_size, in_arches, deposition_sweeps, capped FROM samples ";

sim::Sample SampleFromRow(const Stmt& q) {
  sim::Sample s;
  s.point = static_cast<int>(q.Int(0));
  s.tap = q.Int(1);
  s.epsilon = q.Double(2);
  s.expansion = q.Double(3);
  s.phi = q.Double(4);
  s.phi_half = q.Double(5);
  s.bed_height = q.Double(6);
  s.cm_height = q.Double(7);
  s.arches = q.Double(8);
  s.mean_arch_size = q.Double(9);
  s.in_arches = q.Double(10);
  s.deposition_sweeps = q.Int(11);
  s.capped = q.Int(12) != 0;
  return s;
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
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt q, db_->Prepare(absl::StrCat(kSampleColumns,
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
    out.samples.push_back(SampleFromRow(q));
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
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt q, db_->Prepare(absl::StrCat(kSampleColumns,
                                        "WHERE run_id = ? AND point = ? AND tap > ? "
                                        "ORDER BY tap LIMIT ?")));
  q.BindAll(run_id, static_cast<int64_t>(point), after_tap, static_cast<int64_t>(limit));
  std::vector<sim::Sample> out;
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    if (!row) break;
    out.push_back(SampleFromRow(q));
  }
  return out;
}

absl::StatusOr<std::vector<sim::PointSummary>> SqliteStore::GetSummaries(int64_t run_id) {
  absl::MutexLock lock(&mu_);
  TAPSIM_RETURN_IF_ERROR(CheckRunExists(run_id));
  TAPSIM_ASSIGN_OR_RETURN(
      Stmt q, db_->Prepare("SELECT point, epsilon_mean, epsilon_err, epsilon_n, expansion, gamma, "
                           "phi_mean, phi_err, phi_n, phi_half_mean, phi_half_err, phi_half_n, "
                           "arches_mean, arches_err, arches_n, mean_arch_size_mean, "
                           "mean_arch_size_err, mean_arch_size_n, in_arches_mean, in_arches_err, "
                           "in_arches_n, samples, capped_taps, arch_sizes FROM summaries WHERE "
                           "run_id = ? ORDER BY point"));
  q.Bind(1, run_id);
  std::vector<sim::PointSummary> out;
  auto estimate = [&q](int col) {
    return sim::Estimate{q.Double(col), q.Double(col + 1), static_cast<int>(q.Int(col + 2))};
  };
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    if (!row) break;
    sim::PointSummary s;
    s.point = static_cast<int>(q.Int(0));
    s.epsilon = estimate(1);
    s.expansion = q.Double(4);
    s.gamma = q.Double(5);
    s.phi = estimate(6);
    s.phi_half = estimate(9);
    s.arches = estimate(12);
    s.mean_arch_size = estimate(15);
    s.in_arches = estimate(18);
    s.samples = static_cast<int>(q.Int(21));
    s.capped_taps = static_cast<int>(q.Int(22));
    TAPSIM_ASSIGN_OR_RETURN(s.arch_sizes, internal::ParseArchSizes(q.Text(23)));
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
  constexpr char kAll[] =
      "SELECT seq, run_id, task_index, kind, payload FROM events WHERE seq > ?2 "
      "ORDER BY seq LIMIT ?3";
  constexpr char kOfRun[] =
      "SELECT seq, run_id, task_index, kind, payload FROM events WHERE run_id = ?1 AND "
      "seq > ?2 ORDER BY seq LIMIT ?3";
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db_->Prepare(run_id == 0 ? kAll : kOfRun));
  if (run_id != 0) q.Bind(1, run_id);
  q.Bind(2, after_seq).Bind(3, limit);
  std::vector<Event> out;
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    if (!row) break;
    out.push_back(Event{q.Int(0), q.Int(1), static_cast<int>(q.Int(2)),
                        static_cast<EventKind>(q.Int(3)), q.Text(4)});
  }
  return out;
}

}  // namespace tapsim::store
