#include "server/store/schema.h"

#include "absl/strings/str_cat.h"
#include "server/store/records.h"
#include "util/status_macros.h"

namespace tapsim::store::internal {
namespace {

// Times are integer microseconds since the Unix epoch (UTC). Ids use
// AUTOINCREMENT so that a run id or event seq is never reused, even after the
// newest row is deleted.
constexpr char kSchemaV1[] = R"sql(
CREATE TABLE runs (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  spec          TEXT NOT NULL,
  spec_hash     TEXT NOT NULL,
  owner         TEXT NOT NULL,
  label         TEXT NOT NULL,
  request_id    TEXT NOT NULL,
  code_version  TEXT NOT NULL,
  state         INTEGER NOT NULL,
  created_us    INTEGER NOT NULL,
  started_us    INTEGER,
  finished_us   INTEGER,
  error         TEXT NOT NULL DEFAULT ''
);
CREATE UNIQUE INDEX runs_by_request ON runs(owner, request_id) WHERE request_id <> '';
CREATE INDEX runs_by_hash ON runs(spec_hash);
CREATE INDEX runs_by_created ON runs(created_us);

CREATE TABLE run_tags (
  run_id  INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  tag     TEXT NOT NULL,
  PRIMARY KEY (run_id, tag)
) WITHOUT ROWID;
CREATE INDEX run_tags_by_tag ON run_tags(tag, run_id);

CREATE TABLE tasks (
  run_id                INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  task_index            INTEGER NOT NULL,
  state                 INTEGER NOT NULL,
  attempt               INTEGER NOT NULL DEFAULT 0,
  failures              INTEGER NOT NULL DEFAULT 0,
  lease_owner           TEXT NOT NULL DEFAULT '',
  lease_ttl_us          INTEGER NOT NULL DEFAULT 0,
  lease_expires_us      INTEGER,
  last_heartbeat_us     INTEGER,
  cancel_requested      INTEGER NOT NULL DEFAULT 0,
  checkpoint_taps_done  INTEGER NOT NULL DEFAULT 0,
  taps_done             INTEGER NOT NULL DEFAULT 0,
  taps_total            INTEGER NOT NULL,
  error                 TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (run_id, task_index)
);
CREATE INDEX tasks_by_state ON tasks(state, run_id, task_index);
CREATE INDEX tasks_by_expiry ON tasks(state, lease_expires_us);

-- Kept apart from tasks so that heartbeats do not rewrite a large blob.
CREATE TABLE checkpoints (
  run_id      INTEGER NOT NULL,
  task_index  INTEGER NOT NULL,
  taps_done   INTEGER NOT NULL,
  blob        BLOB NOT NULL,
  PRIMARY KEY (run_id, task_index),
  FOREIGN KEY (run_id, task_index) REFERENCES tasks(run_id, task_index) ON DELETE CASCADE
) WITHOUT ROWID;

-- One row per measured tap; (run, point, tap) is the exactly-once key (a
-- point belongs to exactly one task of its run). NULL doubles are NaN.
CREATE TABLE samples (
  run_id             INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  point              INTEGER NOT NULL,
  tap                INTEGER NOT NULL,
  task_index         INTEGER NOT NULL,
  epsilon            REAL,
  expansion          REAL,
  phi                REAL,
  phi_half           REAL,
  bed_height         REAL,
  cm_height          REAL,
  arches             REAL,
  mean_arch_size     REAL,
  in_arches          REAL,
  deposition_sweeps  INTEGER NOT NULL,
  capped             INTEGER NOT NULL,
  PRIMARY KEY (run_id, point, tap)
) WITHOUT ROWID;

CREATE TABLE summaries (
  run_id               INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  point                INTEGER NOT NULL,
  task_index           INTEGER NOT NULL,
  epsilon_mean REAL, epsilon_err REAL, epsilon_n INTEGER NOT NULL,
  expansion REAL,
  gamma REAL,
  phi_mean REAL, phi_err REAL, phi_n INTEGER NOT NULL,
  phi_half_mean REAL, phi_half_err REAL, phi_half_n INTEGER NOT NULL,
  arches_mean REAL, arches_err REAL, arches_n INTEGER NOT NULL,
  mean_arch_size_mean REAL, mean_arch_size_err REAL, mean_arch_size_n INTEGER NOT NULL,
  in_arches_mean REAL, in_arches_err REAL, in_arches_n INTEGER NOT NULL,
  samples      INTEGER NOT NULL,
  capped_taps  INTEGER NOT NULL,
  PRIMARY KEY (run_id, point)
) WITHOUT ROWID;

CREATE TABLE events (
  seq         INTEGER PRIMARY KEY AUTOINCREMENT,
  run_id      INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  task_index  INTEGER NOT NULL,
  kind        INTEGER NOT NULL,
  payload     TEXT NOT NULL
);
CREATE INDEX events_by_run ON events(run_id, seq);
)sql";

// The model of a run, for filtering (runs made before it read as ''), and the
// arch size distribution n(s) of a point as "s:n s:n ..." (sizes ascending).
constexpr char kSchemaV2[] = R"sql(
ALTER TABLE runs ADD COLUMN model TEXT NOT NULL DEFAULT '';
CREATE INDEX runs_by_model ON runs(model, id);
ALTER TABLE summaries ADD COLUMN arch_sizes TEXT NOT NULL DEFAULT '';
)sql";

// The final packing of each finished point, written in the transaction of
// its summary and keyed like it. Apart from summaries because a packing is
// large (~70 bytes a particle) and read one at a time, never with results;
// a rowid table, since its rows are far larger than a page.
constexpr char kSchemaV3[] = R"sql(
CREATE TABLE packings (
  run_id      INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  point       INTEGER NOT NULL,
  task_index  INTEGER NOT NULL,
  format      TEXT NOT NULL,
  data        TEXT NOT NULL,
  PRIMARY KEY (run_id, point)
);
)sql";

// Lost leases (expired, not released) counted apart from reported failures,
// since the task last checkpointed progress: a separate, larger limit.
constexpr char kSchemaV4[] = R"sql(
ALTER TABLE tasks ADD COLUMN lease_losses INTEGER NOT NULL DEFAULT 0;
)sql";

// The point of an event about one intensity point (a summary event), as a
// column rather than inside the payload. The summary events of earlier
// versions carried it as the payload "point=P": it is copied into the column
// (their payload stays as it was); later ones leave the payload empty.
// kind 7 is EventKind::kSummary (asserted below).
constexpr char kSchemaV5[] = R"sql(
ALTER TABLE events ADD COLUMN point INTEGER;
UPDATE events SET point = CAST(substr(payload, 7) AS INTEGER)
  WHERE kind = 7 AND payload GLOB 'point=[0-9]*' AND substr(payload, 7) NOT GLOB '*[^0-9]*';
)sql";
static_assert(static_cast<int>(EventKind::kSummary) == 7, "kSchemaV5 names kSummary as 7");

// Access tokens (server/auth.h): the secret is kept only as its SHA-256.
constexpr char kSchemaV6[] = R"sql(
CREATE TABLE tokens (
  id           INTEGER PRIMARY KEY AUTOINCREMENT,
  user         TEXT NOT NULL,
  role         INTEGER NOT NULL,
  secret_hash  TEXT NOT NULL,
  created_us   INTEGER NOT NULL,
  revoked_us   INTEGER
);
)sql";

// The fencing secret of the live lease, kept only as its SHA-256 (hex), and
// the authenticated identity that took the lease; both '' unless LEASED. A
// lease taken before this migration has no hash, so every write under it is
// refused and it expires back to the queue. The index serves the count of
// an identity's live leases that every LeaseTask makes.
constexpr char kSchemaV7[] = R"sql(
ALTER TABLE tasks ADD COLUMN lease_secret_hash TEXT NOT NULL DEFAULT '';
ALTER TABLE tasks ADD COLUMN lease_identity TEXT NOT NULL DEFAULT '';
CREATE INDEX tasks_by_lease_identity ON tasks(lease_identity, state);
)sql";

// The blocking of each estimate: the blocks of the level whose error is
// reported, and whether that error reached its plateau (sim/sweep/
// statistics.h). Summaries stored before read as 0 blocks (not known), not
// converged.
constexpr char kSchemaV8[] = R"sql(
ALTER TABLE summaries ADD COLUMN epsilon_blocks INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN epsilon_converged INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN phi_blocks INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN phi_converged INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN phi_half_blocks INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN phi_half_converged INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN arches_blocks INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN arches_converged INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN mean_arch_size_blocks INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN mean_arch_size_converged INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN in_arches_blocks INTEGER NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN in_arches_converged INTEGER NOT NULL DEFAULT 0;
)sql";

constexpr Migration kMigrationList[] = {
    {1, "runs, tasks, checkpoints, samples, summaries, events", kSchemaV1},
    {2, "runs.model, summaries.arch_sizes", kSchemaV2},
    {3, "packings", kSchemaV3},
    {4, "tasks.lease_losses", kSchemaV4},
    {5, "events.point", kSchemaV5},
    {6, "tokens", kSchemaV6},
    {7, "tasks.lease_secret_hash, tasks.lease_identity", kSchemaV7},
    {8, "summaries.<estimate>_blocks, summaries.<estimate>_converged", kSchemaV8},
};

constexpr char kCreateMigrationsTable[] = R"sql(
CREATE TABLE IF NOT EXISTS schema_migrations (
  version      INTEGER PRIMARY KEY,
  description  TEXT NOT NULL,
  applied_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
);
)sql";

absl::StatusOr<int> CurrentVersion(Db* db) {
  TAPSIM_ASSIGN_OR_RETURN(Stmt q, db->Prepare("SELECT COALESCE(MAX(version), 0) FROM "
                                              "schema_migrations"));
  TAPSIM_ASSIGN_OR_RETURN(bool row, q.Step());
  return row ? static_cast<int>(q.Int(0)) : 0;
}

absl::Status ApplyOne(Db* db, const Migration& m) {
  Transaction txn(db);
  TAPSIM_RETURN_IF_ERROR(txn.Begin());
  // Re-checked inside the write lock: another process may have migrated.
  TAPSIM_ASSIGN_OR_RETURN(int current, CurrentVersion(db));
  if (current >= m.version) return absl::OkStatus();
  absl::Status st = db->Exec(m.sql);
  if (!st.ok()) {
    return absl::Status(st.code(), absl::StrCat("schema migration ", m.version, " (", m.description,
                                                ") failed: ", st.message()));
  }
  {
    TAPSIM_ASSIGN_OR_RETURN(
        Stmt ins, db->Prepare("INSERT INTO schema_migrations(version, description) VALUES (?, ?)"));
    TAPSIM_RETURN_IF_ERROR(ins.BindAll(m.version, m.description).Run());
  }
  return txn.Commit();
}

}  // namespace

absl::Span<const Migration> Migrations() { return kMigrationList; }

absl::StatusOr<int> ApplyMigrations(Db* db, absl::Span<const Migration> migrations) {
  for (size_t i = 0; i < migrations.size(); ++i) {
    if (migrations[i].version != static_cast<int>(i) + 1) {
      return absl::FailedPreconditionError(
          absl::StrCat("schema migrations must be numbered 1, 2, 3, ...: entry ", i,
                       " has version ", migrations[i].version));
    }
  }
  const int known = static_cast<int>(migrations.size());
  TAPSIM_RETURN_IF_ERROR(db->Exec(kCreateMigrationsTable));
  TAPSIM_ASSIGN_OR_RETURN(int current, CurrentVersion(db));
  if (current > known) {
    return absl::FailedPreconditionError(absl::StrCat(
        "database schema version ", current, " is newer than this tapsim knows (", known,
        "): it was written by a newer tapsim; upgrade tapsim or use another --db file"));
  }
  for (const Migration& m : migrations) {
    if (m.version > current) TAPSIM_RETURN_IF_ERROR(ApplyOne(db, m));
  }
  return CurrentVersion(db);
}

}  // namespace tapsim::store::internal
