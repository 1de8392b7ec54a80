// Opening database files: pragmas, numbered migrations, reopening, refusing
// a newer schema, and rollback of a failed migration.
#include "server/store/schema.h"

#include <sqlite3.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/store/sqlite_store.h"
#include "server/store/testing/store_test_util.h"
#include "util/sha256.h"

namespace tapsim::store {
namespace {

using ::tapsim::store::internal::Migration;
using ::tapsim::store::testing::FakeClock;
using ::tapsim::store::testing::LeaseFor;
using ::tapsim::store::testing::MakeRun;
using ::tapsim::store::testing::MakeSamples;
using ::tapsim::store::testing::StatusIs;
using ::tapsim::store::testing::StatusIsWithMessage;
using ::tapsim::store::testing::TempDbPath;
using ::tapsim::store::testing::ValueOrDie;

// Reads one integer or text with a second, raw connection to the file.
std::string QueryOne(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  std::string out = "<error>";
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK) {
    int rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) {
      const unsigned char* text = sqlite3_column_text(stmt, 0);
      out = text ? reinterpret_cast<const char*>(text) : "<null>";
      while (rc == SQLITE_ROW) rc = sqlite3_step(stmt);
    } else if (rc == SQLITE_DONE) {
      out = "<none>";
    }
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

// The newest schema version this build knows, and the one a test adds on top.
const int kLatest = static_cast<int>(internal::Migrations().size());
const int kNext = kLatest + 1;
const std::string kLatestText = std::to_string(kLatest);
const std::string kNextText = std::to_string(kNext);

std::vector<Migration> WithNext(const char* sql) {
  std::vector<Migration> m(internal::Migrations().begin(), internal::Migrations().end());
  m.push_back(Migration{kNext, "runs.priority", sql});
  return m;
}

// Creates the database file at `path` with the schema of version `version`
// (the migrations up to it), and no rows.
void CreateFileOfVersion(const std::string& path, int version) {
  auto old = ValueOrDie(
      SqliteStore::OpenWithMigrations(path, {}, internal::Migrations().subspan(0, version)));
  EXPECT_EQ(old->schema_version(), version);
}

// Writes, with a raw connection, run `id` of two tasks with task 0 leased to
// worker "w" at attempt 1, as a version-2 (or later) server wrote them (its
// event log aside); returns that lease.
Lease WriteLeasedRunAsOfVersionTwo(const std::string& path, int64_t id) {
  EXPECT_EQ(QueryOne(path, absl::StrCat("INSERT INTO runs(id, spec, spec_hash, owner, label, "
                                        "request_id, code_version, state, created_us, model) "
                                        "VALUES (",
                                        id, ", '{}', 'h', 'alice', 'lab', '', '0.1.0', ",
                                        static_cast<int>(RunState::kRunning), ", 0, 'C')")),
            "<none>");
  EXPECT_EQ(QueryOne(path, absl::StrCat("INSERT INTO tasks(run_id, task_index, state, attempt, "
                                        "lease_owner, lease_ttl_us, lease_expires_us, "
                                        "taps_total) VALUES (",
                                        id, ", 0, ", static_cast<int>(TaskState::kLeased),
                                        ", 1, 'w', 30000000, 30000000, 100), (", id, ", 1, ",
                                        static_cast<int>(TaskState::kQueued),
                                        ", 0, '', 0, NULL, 100)")),
            "<none>");
  Lease lease;
  lease.token = LeaseToken{id, 0, 1, "", ""};  // no secret: before migration 7
  lease.worker = "w";
  return lease;
}

// A lease that a server before migration 7 granted has no secret: after the
// upgrade it can only expire (LeaseTakenBeforeLeaseSecretsIsRefusedAndExpires)
// and be leased again. This does both for task 0 of
// WriteLeasedRunAsOfVersionTwo and returns the new lease.
Lease LeaseAgainAfterUpgrade(SqliteStore& store) {
  const absl::Time later = absl::FromUnixSeconds(31);  // past the old lease's 30 s
  EXPECT_EQ(ValueOrDie(store.ExpireLeases(later)).size(), 1u);
  std::optional<Lease> l = ValueOrDie(store.LeaseTask(LeaseFor("w"), absl::Seconds(30), later));
  EXPECT_TRUE(l.has_value());
  EXPECT_EQ(l.value_or(Lease{}).token.task_index, 0);
  return l.value_or(Lease{});
}

TEST(SchemaTest, NewFileIsMigratedInWalModeWithForeignKeys) {
  TempDbPath db;
  auto store = ValueOrDie(SqliteStore::Open(db.path()));
  EXPECT_EQ(store->schema_version(), kLatest);
  EXPECT_EQ(QueryOne(db.path(), "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(QueryOne(db.path(), "SELECT COUNT(*) FROM schema_migrations"), kLatestText);
  EXPECT_EQ(QueryOne(db.path(), "SELECT description FROM schema_migrations WHERE version = 1"),
            internal::Migrations()[0].description);
}

TEST(SchemaTest, MemoryDatabaseWorks) {
  auto store = ValueOrDie(SqliteStore::Open(":memory:"));
  EXPECT_EQ(store->schema_version(), kLatest);
}

TEST(SchemaTest, ReopeningKeepsDataAndDoesNotRerunMigrations) {
  TempDbPath db;
  FakeClock clock;
  int64_t id;
  std::string applied_at;
  {
    auto store = ValueOrDie(SqliteStore::Open(db.path()));
    id = ValueOrDie(store->CreateRun(MakeRun("h", 2), {}, clock.Now())).run_id;
    Lease l = *ValueOrDie(store->LeaseTask(LeaseFor("w"), absl::Seconds(30), clock.Now()));
    TAPSIM_ASSERT_OK(store->AppendSamples(l.token, MakeSamples(0, 1, 25)));
    TAPSIM_ASSERT_OK(store->SaveCheckpoint(l.token, "blob", 25));
    applied_at = QueryOne(db.path(), "SELECT applied_at FROM schema_migrations");
  }
  // Migration 1 creates tables without IF NOT EXISTS: re-running it would fail.
  auto store = ValueOrDie(SqliteStore::Open(db.path()));
  EXPECT_EQ(store->schema_version(), kLatest);
  EXPECT_EQ(QueryOne(db.path(), "SELECT COUNT(*) FROM schema_migrations"), kLatestText);
  EXPECT_EQ(QueryOne(db.path(), "SELECT applied_at FROM schema_migrations"), applied_at);
  RunRecord r = ValueOrDie(store->GetRun(id));
  EXPECT_EQ(r.state, RunState::kRunning);
  EXPECT_EQ(ValueOrDie(store->GetSamples(id, {})).samples.size(), 25u);
  // The lease survived the restart; once it expires the checkpoint is there.
  clock.Advance(absl::Seconds(30));
  ASSERT_EQ(ValueOrDie(store->ExpireLeases(clock.Now())).size(), 1u);
  Lease again = *ValueOrDie(store->LeaseTask(LeaseFor("w2"), absl::Seconds(30), clock.Now()));
  EXPECT_EQ(again.token.attempt, 2);
  EXPECT_EQ(again.checkpoint, "blob");
  // Event seqs continue after the restart.
  std::vector<Event> ev = ValueOrDie(store->EventsAfter(0, 0, 1000));
  for (size_t i = 1; i < ev.size(); ++i) EXPECT_EQ(ev[i].seq, ev[i - 1].seq + 1);
}

TEST(SchemaTest, NewerSchemaIsRefusedWithAClearError) {
  TempDbPath db;
  { ValueOrDie(SqliteStore::Open(db.path())); }
  // One version past this build's newest, whatever that is.
  EXPECT_EQ(QueryOne(db.path(), absl::StrCat("INSERT INTO schema_migrations(version, description) "
                                             "VALUES (",
                                             kNext, ", 'from the future') RETURNING version")),
            kNextText);
  absl::Status st = SqliteStore::Open(db.path()).status();
  EXPECT_THAT(st, StatusIs(absl::StatusCode::kFailedPrecondition));
  EXPECT_NE(st.message().find(absl::StrCat("schema version ", kNext, " is newer")),
            std::string::npos)
      << st;
  EXPECT_NE(st.message().find(db.path()), std::string::npos) << st;
  EXPECT_NE(st.message().find("upgrade tapsim"), std::string::npos) << st;
}

TEST(SchemaTest, LaterMigrationIsAppliedOnceOnTopOfExistingData) {
  TempDbPath db;
  int64_t id;
  {
    auto store = ValueOrDie(SqliteStore::Open(db.path()));
    id = ValueOrDie(store->CreateRun(MakeRun("h"), {}, absl::UnixEpoch())).run_id;
  }
  const std::vector<Migration> v2 =
      WithNext("ALTER TABLE runs ADD COLUMN priority INTEGER NOT NULL DEFAULT 0;");
  {
    auto store = ValueOrDie(SqliteStore::OpenWithMigrations(db.path(), {}, v2));
    EXPECT_EQ(store->schema_version(), kNext);
    EXPECT_EQ(ValueOrDie(store->GetRun(id)).spec_hash, "h");
  }
  EXPECT_EQ(QueryOne(db.path(), "SELECT priority FROM runs"), "0");
  // Again: ALTER TABLE would fail on the second run, so success means skipped.
  auto store = ValueOrDie(SqliteStore::OpenWithMigrations(db.path(), {}, v2));
  EXPECT_EQ(store->schema_version(), kNext);
  EXPECT_EQ(QueryOne(db.path(), "SELECT COUNT(*) FROM schema_migrations"), kNextText);
  store.reset();
  // A build that knows only the migrations before it now refuses the file.
  EXPECT_THAT(SqliteStore::Open(db.path()).status(),
              StatusIsWithMessage(absl::StatusCode::kFailedPrecondition,
                                  "version " + kNextText + " is newer"));
}

TEST(SchemaTest, VersionOneFileUpgradesKeepingItsRuns) {
  TempDbPath db;
  {
    auto v1 = ValueOrDie(
        SqliteStore::OpenWithMigrations(db.path(), {}, internal::Migrations().subspan(0, 1)));
    EXPECT_EQ(v1->schema_version(), 1);
  }
  // A run as a version-1 server wrote it (no model column then).
  EXPECT_EQ(QueryOne(db.path(),
                     "INSERT INTO runs(spec, spec_hash, owner, label, request_id, code_version, "
                     "state, created_us) VALUES ('{}', 'old', 'bob', '', '', '0.1.0', 1, 0)"),
            "<none>");
  auto store = ValueOrDie(SqliteStore::Open(db.path()));
  EXPECT_EQ(store->schema_version(), kLatest);
  RunRecord r = ValueOrDie(store->GetRun(1));
  EXPECT_EQ(r.spec_hash, "old");
  EXPECT_EQ(r.owner, "bob");
  EXPECT_EQ(r.model, "");
}

// A version-2 file (no packings) takes migration 3 with its summaries kept;
// packings are stored and read on it afterwards.
TEST(SchemaTest, VersionTwoFileUpgradesToPackingsKeepingItsSummaries) {
  TempDbPath db;
  CreateFileOfVersion(db.path(), 2);
  // A run with a leased task and a point's summary as a version-2 server
  // wrote them (this build's store writes events.point and reads
  // tasks.lease_losses, which a version-2 file does not have yet).
  const int64_t id = 1;
  WriteLeasedRunAsOfVersionTwo(db.path(), id);
  EXPECT_EQ(QueryOne(db.path(),
                     absl::StrCat("INSERT INTO summaries(run_id, point, task_index, epsilon_n, "
                                  "phi_mean, phi_err, phi_n, phi_half_n, arches_n, "
                                  "mean_arch_size_n, in_arches_n, samples, capped_taps, "
                                  "arch_sizes) VALUES (",
                                  id, ", 0, 0, 0, 0.8125, 0.001, 50, 0, 0, 0, 0, 0, 0, '2:7')")),
            "<none>");
  EXPECT_EQ(QueryOne(db.path(), "SELECT name FROM sqlite_master WHERE name = 'packings'"),
            "<none>");
  auto store = ValueOrDie(SqliteStore::Open(db.path()));
  EXPECT_EQ(store->schema_version(), kLatest);
  EXPECT_EQ(QueryOne(db.path(), "SELECT description FROM schema_migrations WHERE version = 3"),
            "packings");
  std::vector<sim::PointSummary> kept = ValueOrDie(store->GetSummaries(id));
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].phi.mean, 0.8125);
  EXPECT_EQ(kept[0].arch_sizes, (std::map<int, int64_t>{{2, 7}}));
  EXPECT_THAT(store->GetPacking(id, 0).status(), StatusIs(absl::StatusCode::kNotFound));

  const Lease lease = LeaseAgainAfterUpgrade(*store);
  sim::PointSummary s = kept[0];
  s.final_packing = "1\ncomment\nP 0.5 0 0.5 0.5\n";
  TAPSIM_ASSERT_OK(store->PutSummary(lease.token, s));
  EXPECT_EQ(ValueOrDie(store->GetPacking(id, 0)).data, s.final_packing);
  EXPECT_EQ(QueryOne(db.path(), "SELECT COUNT(*) FROM packings"), "1");
}

// A version-4 file's summary events carry their point in the payload
// ("point=P"); migration 5 copies it into events.point, where readers take
// it, and keeps the payloads. Summary events written afterwards carry the
// point alone.
TEST(SchemaTest, VersionFourFileUpgradesGivingItsSummaryEventsTheirPoint) {
  TempDbPath db;
  CreateFileOfVersion(db.path(), 4);
  const int64_t id = 1;
  WriteLeasedRunAsOfVersionTwo(db.path(), id);
  // Its event log as a version-4 server wrote it.
  const std::vector<std::pair<EventKind, std::string>> old_events = {
      {EventKind::kRunCreated, "state=QUEUED"},
      {EventKind::kTaskState, "state=LEASED attempt=1 worker=w"},
      {EventKind::kSummary, "point=0"},
      {EventKind::kProgress, "taps_done=5"},
      {EventKind::kSummary, "point=12"},
  };
  for (const auto& [kind, payload] : old_events) {
    EXPECT_EQ(QueryOne(db.path(),
                       absl::StrCat("INSERT INTO events(run_id, task_index, kind, "
                                    "payload) VALUES (",
                                    id, ", 0, ", static_cast<int>(kind), ", '", payload, "')")),
              "<none>");
  }
  auto store = ValueOrDie(SqliteStore::Open(db.path()));
  EXPECT_EQ(store->schema_version(), kLatest);
  EXPECT_EQ(QueryOne(db.path(), "SELECT description FROM schema_migrations WHERE version = 5"),
            "events.point");
  std::vector<Event> ev = ValueOrDie(store->EventsAfter(id, 0, 100));
  ASSERT_EQ(ev.size(), old_events.size());
  for (size_t i = 0; i < ev.size(); ++i) {
    EXPECT_EQ(ev[i].kind, old_events[i].first) << i;
    EXPECT_EQ(ev[i].payload, old_events[i].second) << i;
  }
  EXPECT_EQ(ev[0].point, std::nullopt);
  EXPECT_EQ(ev[1].point, std::nullopt);
  EXPECT_EQ(ev[2].point, 0);
  EXPECT_EQ(ev[3].point, std::nullopt);
  EXPECT_EQ(ev[4].point, 12);

  const Lease lease = LeaseAgainAfterUpgrade(*store);
  const int64_t seq = ValueOrDie(store->GetRun(id)).last_event_seq;
  sim::PointSummary s;
  s.point = 1;
  s.phi = {0.8125, 0.001, 50};
  TAPSIM_ASSERT_OK(store->PutSummary(lease.token, s));
  std::vector<Event> fresh = ValueOrDie(store->EventsAfter(id, seq, 100));
  ASSERT_EQ(fresh.size(), 1u);
  EXPECT_EQ(fresh[0].kind, EventKind::kSummary);
  EXPECT_EQ(fresh[0].point, 1);
  EXPECT_EQ(fresh[0].payload, "");
}

// The store keeps the SHA-256 of a lease's secret, never the secret: not in
// the tasks table, not in an event.
TEST(SchemaTest, OnlyTheHashOfALeaseSecretIsStored) {
  TempDbPath db;
  auto store = ValueOrDie(SqliteStore::Open(db.path()));
  ValueOrDie(store->CreateRun(MakeRun("h", 1), {}, absl::UnixEpoch()));
  const Lease l = *ValueOrDie(store->LeaseTask(LeaseFor("w"), absl::Seconds(30), absl::UnixEpoch()));
  TAPSIM_ASSERT_OK(store->Heartbeat(l.token, absl::UnixEpoch(), 3));
  EXPECT_EQ(QueryOne(db.path(), "SELECT lease_secret_hash FROM tasks"), Sha256Hex(l.token.secret));
  EXPECT_EQ(QueryOne(db.path(), "SELECT lease_identity FROM tasks"), l.token.identity);
  const std::string like = absl::StrCat("'%", l.token.secret, "%'");
  EXPECT_EQ(QueryOne(db.path(), absl::StrCat("SELECT COUNT(*) FROM tasks WHERE lease_owner LIKE ",
                                             like, " OR error LIKE ", like)),
            "0");
  EXPECT_EQ(QueryOne(db.path(), absl::StrCat("SELECT COUNT(*) FROM events WHERE payload LIKE ",
                                             like)),
            "0");
  // A finished lease forgets both.
  TAPSIM_ASSERT_OK(store->ReleaseTask(l.token, absl::UnixEpoch()));
  EXPECT_EQ(QueryOne(db.path(), "SELECT lease_secret_hash || lease_identity FROM tasks"), "");
}

// A lease a version-6 server granted (before lease secrets) has no secret's
// hash and no identity: every write under it is refused as stale, whatever
// identity and secret it names, and it expires back to the queue as any lost
// lease does.
TEST(SchemaTest, LeaseTakenBeforeLeaseSecretsIsRefusedAndExpires) {
  TempDbPath db;
  CreateFileOfVersion(db.path(), 6);
  const int64_t id = 1;
  const Lease old = WriteLeasedRunAsOfVersionTwo(db.path(), id);
  auto store = ValueOrDie(SqliteStore::Open(db.path()));
  EXPECT_EQ(store->schema_version(), kLatest);
  EXPECT_EQ(QueryOne(db.path(), "SELECT description FROM schema_migrations WHERE version = 7"),
            "tasks.lease_secret_hash, tasks.lease_identity");
  for (const char* identity : {"", "alice"}) {
    for (const char* secret : {"", "anything"}) {
      LeaseToken t = old.token;
      t.identity = identity;
      t.secret = secret;
      EXPECT_THAT(store->AppendSamples(t, MakeSamples(0, 1, 2)).status(),
                  StatusIsWithMessage(absl::StatusCode::kAborted, "before lease secrets"));
      EXPECT_THAT(store->Heartbeat(t, absl::UnixEpoch(), 1).status(),
                  StatusIs(absl::StatusCode::kAborted));
    }
  }
  EXPECT_TRUE(ValueOrDie(store->GetSamples(id, {})).samples.empty());
  const Lease fresh = LeaseAgainAfterUpgrade(*store);
  EXPECT_EQ(fresh.token.attempt, 2);
  TAPSIM_EXPECT_OK(store->AppendSamples(fresh.token, MakeSamples(0, 1, 2)));
}

TEST(SchemaTest, FailedMigrationRollsBackWhole) {
  TempDbPath db;
  { ValueOrDie(SqliteStore::Open(db.path())); }
  const std::vector<Migration> bad =
      WithNext("CREATE TABLE half_done (a INTEGER); INSERT INTO no_such_table VALUES (1);");
  absl::Status st = SqliteStore::OpenWithMigrations(db.path(), {}, bad).status();
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("schema migration " + kNextText), std::string::npos) << st;
  EXPECT_EQ(QueryOne(db.path(), "SELECT MAX(version) FROM schema_migrations"), kLatestText);
  EXPECT_EQ(QueryOne(db.path(), "SELECT name FROM sqlite_master WHERE name = 'half_done'"),
            "<none>");
  EXPECT_EQ(ValueOrDie(SqliteStore::Open(db.path()))->schema_version(), kLatest);
}

TEST(SchemaTest, LockedDatabaseIsUnavailableThenRecovers) {
  TempDbPath db;
  SqliteStore::Options opt;
  opt.busy_timeout = absl::Milliseconds(50);
  auto store = ValueOrDie(SqliteStore::Open(db.path(), opt));
  TAPSIM_ASSERT_OK(store->CheckWritable());
  // Another process holds the write lock (only the server should open the
  // file; this is what happens when something else does).
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(db.path().c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  EXPECT_THAT(store->CheckWritable(), StatusIs(absl::StatusCode::kUnavailable));
  const absl::Status refused = store->CreateRun(MakeRun("h"), {}, absl::UnixEpoch()).status();
  EXPECT_THAT(refused, StatusIsWithMessage(absl::StatusCode::kUnavailable,
                                           "database " + db.path() + ": "));
  EXPECT_THAT(refused, StatusIsWithMessage(absl::StatusCode::kUnavailable, "database is locked"));
  EXPECT_THAT(store->WriteError(), StatusIs(absl::StatusCode::kUnavailable));
  ASSERT_EQ(sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  EXPECT_THAT(store->WriteError(), StatusIs(absl::StatusCode::kUnavailable));  // until checked
  TAPSIM_EXPECT_OK(store->CheckWritable());
  TAPSIM_EXPECT_OK(store->WriteError());
  // The refused submit left nothing behind; a retry works.
  EXPECT_TRUE(ValueOrDie(store->ListRuns({}, {})).runs.empty());
  TAPSIM_EXPECT_OK(store->CreateRun(MakeRun("h"), {}, absl::UnixEpoch()));
}

// A database at its size limit (max_bytes: a lab's quota, or a full disk):
// the write that does not fit is refused whole, RESOURCE_EXHAUSTED naming the
// file, and the store reports it (WriteError, CheckWritable) until a write
// fits again; reopened without the limit, everything stored is there.
TEST(SchemaTest, FullDatabaseRefusesWholeWritesUntilThereIsRoom) {
  TempDbPath db;
  Lease lease;
  int64_t run = 0, stored = 0;
  {
    SqliteStore::Options opt;
    opt.max_bytes = 256 << 10;
    auto store = ValueOrDie(SqliteStore::Open(db.path(), opt));
    run = ValueOrDie(store->CreateRun(MakeRun("h", 1, 1000000), {}, absl::UnixEpoch())).run_id;
    lease = *ValueOrDie(store->LeaseTask(LeaseFor("w"), absl::Seconds(30), absl::UnixEpoch()));
    absl::Status full;
    for (int64_t first = 1; first < 1000000; first += 500) {
      absl::StatusOr<AppendResult> r = store->AppendSamples(lease.token, MakeSamples(0, first, 500));
      if (!r.ok()) {
        full = r.status();
        break;
      }
      stored += r->inserted;
    }
    ASSERT_THAT(full, StatusIsWithMessage(absl::StatusCode::kResourceExhausted,
                                          "database " + db.path() + ": "));
    EXPECT_THAT(full, StatusIsWithMessage(absl::StatusCode::kResourceExhausted,
                                          "database or disk is full"));
    EXPECT_GT(stored, 0);
    EXPECT_THAT(store->WriteError(), StatusIs(absl::StatusCode::kResourceExhausted));
    EXPECT_THAT(store->CheckWritable(), StatusIs(absl::StatusCode::kResourceExhausted));
    EXPECT_EQ(ValueOrDie(store->GetSamples(run, {10000, ""})).samples.size(),
              static_cast<size_t>(std::min<int64_t>(stored, 10000)));
  }
  auto store = ValueOrDie(SqliteStore::Open(db.path()));  // the limit raised
  TAPSIM_EXPECT_OK(store->CheckWritable());
  EXPECT_EQ(QueryOne(db.path(), "SELECT COUNT(*) FROM samples"), std::to_string(stored));
  // The refused batch was not half stored: it goes in whole now.
  const AppendResult again =
      ValueOrDie(store->AppendSamples(lease.token, MakeSamples(0, stored + 1, 500)));
  EXPECT_EQ(again.inserted, 500);
  EXPECT_EQ(again.duplicates, 0);
}

TEST(SchemaTest, MisnumberedMigrationsAreRefused) {
  std::vector<Migration> gap = WithNext("SELECT 1;");
  gap.back().version = kNext + 1;
  EXPECT_THAT(SqliteStore::OpenWithMigrations(":memory:", {}, gap).status(),
              StatusIsWithMessage(absl::StatusCode::kFailedPrecondition, "numbered"));
}

TEST(SchemaTest, FileThatIsNotADatabaseIsRefused) {
  TempDbPath db;
  { std::ofstream(db.path()) << "this is not an SQLite database, just some text to fill a page"; }
  absl::Status st = SqliteStore::Open(db.path()).status();
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find(db.path()), std::string::npos) << st;
}

TEST(SchemaTest, BadOptionsAreRefused) {
  SqliteStore::Options opt;
  opt.max_attempts = 0;
  EXPECT_THAT(SqliteStore::Open(":memory:", opt).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "max_attempts"));
  opt.max_attempts = 3;
  opt.max_lease_losses = 0;
  EXPECT_THAT(SqliteStore::Open(":memory:", opt).status(),
              StatusIsWithMessage(absl::StatusCode::kInvalidArgument, "max_lease_losses"));
}

// Many threads on one store: the mutex serialises them, nothing is lost.
TEST(SchemaTest, ConcurrentWorkersOnOneFileStore) {
  TempDbPath db;
  auto store = ValueOrDie(SqliteStore::Open(db.path()));
  const int64_t id =
      ValueOrDie(store->CreateRun(MakeRun("h", 8, 200), {}, absl::UnixEpoch())).run_id;
  std::vector<std::thread> workers;
  for (int w = 0; w < 4; ++w) {
    workers.emplace_back([&store, w] {
      const std::string name = absl::StrCat("w", w);
      while (true) {
        auto lease = store->LeaseTask(LeaseFor(name), absl::Seconds(30), absl::UnixEpoch());
        ASSERT_TRUE(lease.ok()) << lease.status();
        if (!lease->has_value()) return;
        const Lease& l = **lease;
        for (int64_t first = 1; first <= 200; first += 50) {
          ASSERT_TRUE(
              store->AppendSamples(l.token, MakeSamples(l.token.task_index, first, 50)).ok());
          ASSERT_TRUE(store->Heartbeat(l.token, absl::UnixEpoch(), first + 49).ok());
        }
        ASSERT_TRUE(store->CompleteTask(l.token, {}, absl::UnixEpoch()).ok());
      }
    });
  }
  for (std::thread& t : workers) t.join();
  RunRecord r = ValueOrDie(store->GetRun(id));
  EXPECT_EQ(r.state, RunState::kSucceeded);
  EXPECT_EQ(r.tasks_succeeded, 8);
  EXPECT_EQ(ValueOrDie(store->GetSamples(id, {10000, ""})).samples.size(), 1600u);
}

}  // namespace
}  // namespace tapsim::store
