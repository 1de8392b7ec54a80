// One column list per record. Each record the store reads or writes lists
// its columns here once, in order, as a function object over a visitor:
//
//   struct SampleColumns {
//     template <typename V, typename S>  // S: sim::Sample or const sim::Sample
//     void operator()(V& v, S& s) const {
//       v("point", s.point);
//       v("tap", s.tap);
//       ...
//     }
//   };
//
// and the visitors below make of that one list the SQL column list
// (ColumnList), the bindings of an INSERT (BindColumns) and the reading of a
// result row (ReadColumns): the SQL text, the binding order and the reading
// order cannot drift apart.
//
//   Stmt q = ...Prepare(absl::StrCat("SELECT ", ColumnList<sim::Sample>(SampleColumns{}), ...));
//   sim::Sample s;
//   TAPSIM_RETURN_IF_ERROR(ReadColumns(q, 0, SampleColumns{}, s));
#ifndef TAPSIM_SERVER_STORE_RECORD_COLUMNS_H_
#define TAPSIM_SERVER_STORE_RECORD_COLUMNS_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "server/store/records.h"
#include "server/store/sqlite_db.h"
#include "sim/sweep/estimate.h"
#include "sim/sweep/sample.h"
#include "util/status_macros.h"

namespace tapsim::store::internal {

// --- The visitors ------------------------------------------------------------------
//
// Column types: int, int64_t, double (NULL: NaN), bool, std::string, the
// enums of records.h (as their integer), absl::Time (integer microseconds),
// std::optional of those (NULL: absent; read only), and an arch size
// distribution (its text, arch_sizes_column.h).

// Collects the names (or SQL expressions) of the columns.
class ColumnNames {
 public:
  template <typename T>
  void operator()(absl::string_view column, const T& /*field*/) {
    names_.emplace_back(column);
  }
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::string> names_;
};

// Binds the fields to consecutive parameters, from `first` on.
class ColumnBinder {
 public:
  ColumnBinder(Stmt& q, int first) : q_(q), next_(first) {}
  template <typename T>
  void operator()(absl::string_view /*column*/, const T& field) {
    q_.Bind(next_++, field);
  }
  void operator()(absl::string_view column, absl::Time field);
  void operator()(absl::string_view column, const std::map<int, int64_t>& arch_sizes);

 private:
  Stmt& q_;
  int next_;
};

// Reads the fields from consecutive columns of the current row, from `first`
// on. A column read only in part (an arch size text with entries that
// FormatArchSizes cannot have written) keeps what it could read; skipped()
// says what was left out, for a log line. status() is for a column that
// cannot be read at all (none of the current types).
class ColumnReader {
 public:
  ColumnReader(const Stmt& q, int first) : q_(q), next_(first) {}
  void operator()(absl::string_view column, int& field);
  void operator()(absl::string_view column, int64_t& field);
  void operator()(absl::string_view column, double& field);
  void operator()(absl::string_view column, bool& field);
  void operator()(absl::string_view column, std::string& field);
  void operator()(absl::string_view column, absl::Time& field);
  void operator()(absl::string_view column, std::map<int, int64_t>& arch_sizes);
  template <typename E>
    requires std::is_enum_v<E>
  void operator()(absl::string_view /*column*/, E& field) {
    field = static_cast<E>(q_.Int(next_++));
  }
  template <typename T>
  void operator()(absl::string_view column, std::optional<T>& field) {
    if (q_.IsNull(next_)) {
      field.reset();
      ++next_;
      return;
    }
    T value;
    (*this)(column, value);
    field = std::move(value);
  }
  const absl::Status& status() const { return status_; }
  // "<column>: <skipped entries>" for each column read in part; "" if none.
  const std::string& skipped() const { return skipped_; }

 private:
  const Stmt& q_;
  int next_;
  absl::Status status_;
  std::string skipped_;
};

// The names of the columns of `list` (a record's column list below).
template <typename Record, typename List>
std::vector<std::string> ColumnNamesOf(List list) {
  ColumnNames names;
  Record unused;
  list(names, unused);
  return names.names();
}

// "a, b, c": the columns of `list`, for a SELECT or an INSERT.
template <typename Record, typename List>
std::string ColumnList(List list) {
  return absl::StrJoin(ColumnNamesOf<Record>(list), ", ");
}

// "?, ?, ?": a parameter for each column of `list`, for an INSERT.
template <typename Record, typename List>
std::string ColumnParameters(List list) {
  const std::vector<std::string> names = ColumnNamesOf<Record>(list);
  return absl::StrJoin(std::vector<absl::string_view>(names.size(), "?"), ", ");
}

template <typename Record, typename List>
void BindColumns(Stmt& q, int first, List list, const Record& record) {
  ColumnBinder binder(q, first);
  list(binder, record);
}

// `skipped`, if given, gets ColumnReader::skipped() of the row.
template <typename Record, typename List>
absl::Status ReadColumns(const Stmt& q, int first, List list, Record& record,
                         std::string* skipped = nullptr) {
  ColumnReader reader(q, first);
  list(reader, record);
  if (skipped != nullptr) *skipped = reader.skipped();
  return reader.status();
}

// Steps `q` to its end, each row read into a record of `list` appended to `out`.
template <typename Record, typename List>
absl::Status ReadRows(Stmt& q, List list, std::vector<Record>& out) {
  while (true) {
    TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
    if (!row) return absl::OkStatus();
    Record record;
    TAPSIM_RETURN_IF_ERROR(ReadColumns(q, 0, list, record));
    out.push_back(std::move(record));
  }
}

// The columns of an estimate: <name>_mean, <name>_err, <name>_n,
// <name>_blocks, <name>_converged.
template <typename V, typename E>
void EstimateColumns(V& v, absl::string_view name, E& e) {
  v(absl::StrCat(name, "_mean"), e.mean);
  v(absl::StrCat(name, "_err"), e.err);
  v(absl::StrCat(name, "_n"), e.n);
  v(absl::StrCat(name, "_blocks"), e.blocks);
  v(absl::StrCat(name, "_converged"), e.converged);
}

// --- The records' column lists ----------------------------------------------------------

// A RunRecord, "FROM runs r" (tags come from run_tags apart). The sums over
// the tasks and the newest event are computed where they are read.
struct RunColumns {
  template <typename V, typename R>
  void operator()(V& v, R& r) const {
    v("r.id", r.id);
    v("r.spec", r.spec);
    v("r.spec_hash", r.spec_hash);
    v("r.model", r.model);
    v("r.owner", r.owner);
    v("r.label", r.label);
    v("r.request_id", r.request_id);
    v("r.code_version", r.code_version);
    v("r.state", r.state);
    v("r.created_us", r.created);
    v("r.started_us", r.started);
    v("r.finished_us", r.finished);
    v("r.error", r.error);
    v("(SELECT COALESCE(SUM(taps_done), 0) FROM tasks t WHERE t.run_id = r.id)", r.taps_done);
    v("(SELECT COALESCE(SUM(taps_total), 0) FROM tasks t WHERE t.run_id = r.id)", r.taps_total);
    v("(SELECT COUNT(*) FROM tasks t WHERE t.run_id = r.id)", r.tasks_total);
    // A column expression, not a condition: the one state spelled as SQL text,
    // made from the enum (everywhere else states are bound).
    v(absl::StrCat("(SELECT COUNT(*) FROM tasks t WHERE t.run_id = r.id AND t.state = ",
                   static_cast<int>(TaskState::kSucceeded), ")"),
      r.tasks_succeeded);
    v("(SELECT COALESCE(MAX(seq), 0) FROM events e WHERE e.run_id = r.id)", r.last_event_seq);
  }
};

// A TaskRecord, "FROM tasks t LEFT JOIN checkpoints c" on the task's key.
struct TaskColumns {
  template <typename V, typename T>
  void operator()(V& v, T& t) const {
    v("t.run_id", t.run_id);
    v("t.task_index", t.task_index);
    v("t.state", t.state);
    v("t.attempt", t.attempt);
    v("t.failures", t.failures);
    v("t.lease_losses", t.lease_losses);
    v("t.lease_owner", t.lease_owner);
    v("t.lease_expires_us", t.lease_expires);
    v("t.last_heartbeat_us", t.last_heartbeat);
    v("t.cancel_requested", t.cancel_requested);
    v("COALESCE(LENGTH(c.blob), 0)", t.checkpoint_bytes);
    v("t.checkpoint_taps_done", t.checkpoint_taps_done);
    v("t.taps_done", t.taps_done);
    v("t.taps_total", t.taps_total);
    v("t.error", t.error);
  }
};

// A sim::Sample, "FROM samples" (which adds run_id and task_index).
struct SampleColumns {
  template <typename V, typename S>
  void operator()(V& v, S& s) const {
    v("point", s.point);
    v("tap", s.tap);
    v("epsilon", s.epsilon);
    v("expansion", s.expansion);
    v("phi", s.phi);
    v("phi_half", s.phi_half);
    v("bed_height", s.bed_height);
    v("cm_height", s.cm_height);
    v("arches", s.arches);
    v("mean_arch_size", s.mean_arch_size);
    v("in_arches", s.in_arches);
    v("deposition_sweeps", s.deposition_sweeps);
    v("capped", s.capped);
  }
};

// The values of a sim::PointSummary, "FROM summaries", whose key (run_id,
// point) and task_index come apart. final_packing is kept in packings.
struct SummaryColumns {
  template <typename V, typename S>
  void operator()(V& v, S& s) const {
    EstimateColumns(v, "epsilon", s.epsilon);
    v("expansion", s.expansion);
    v("gamma", s.gamma);
    EstimateColumns(v, "phi", s.phi);
    EstimateColumns(v, "phi_half", s.phi_half);
    EstimateColumns(v, "arches", s.arches);
    EstimateColumns(v, "mean_arch_size", s.mean_arch_size);
    EstimateColumns(v, "in_arches", s.in_arches);
    v("samples", s.samples);
    v("capped_taps", s.capped_taps);
    v("arch_sizes", s.arch_sizes);
  }
};

// An Event, "FROM events".
struct EventColumns {
  template <typename V, typename E>
  void operator()(V& v, E& e) const {
    v("seq", e.seq);
    v("run_id", e.run_id);
    v("task_index", e.task_index);
    v("kind", e.kind);
    v("payload", e.payload);
    v("point", e.point);
  }
};

}  // namespace tapsim::store::internal

#endif  // TAPSIM_SERVER_STORE_RECORD_COLUMNS_H_
