// The RAII layer over sqlite3: transactions roll back unless committed,
// cached statements are reused and never shared, NaN is stored as NULL.
#include "server/store/sqlite_db.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "server/store/testing/store_test_util.h"

namespace tapsim::store::internal {
namespace {

using ::tapsim::store::testing::StatusIs;
using ::tapsim::store::testing::ValueOrDie;

class SqliteDbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = ValueOrDie(Db::Open(":memory:"));
    ASSERT_TRUE(db_->Exec("CREATE TABLE t (k INTEGER PRIMARY KEY, v REAL, s TEXT)").ok());
  }
  int64_t Count() {
    Stmt q = ValueOrDie(db_->Prepare("SELECT COUNT(*) FROM t"));
    EXPECT_TRUE(ValueOrDie(q.Step()));
    return q.Int(0);
  }
  std::unique_ptr<Db> db_;
};

TEST_F(SqliteDbTest, TransactionRollsBackUnlessCommitted) {
  {
    Transaction txn(db_.get());
    TAPSIM_ASSERT_OK(txn.Begin());
    TAPSIM_ASSERT_OK(db_->Exec("INSERT INTO t(k) VALUES (1)"));
  }  // an early return: no Commit
  EXPECT_EQ(Count(), 0);
  {
    Transaction txn(db_.get());
    TAPSIM_ASSERT_OK(txn.Begin());
    TAPSIM_ASSERT_OK(db_->Exec("INSERT INTO t(k) VALUES (1)"));
    TAPSIM_ASSERT_OK(txn.Commit());
  }
  EXPECT_EQ(Count(), 1);
}

TEST_F(SqliteDbTest, StatementIsReusedAfterRunAndRefusedWhileInUse) {
  {
    Stmt ins = ValueOrDie(db_->Prepare("INSERT INTO t(k, s) VALUES (?, ?)"));
    for (int k = 0; k < 3; ++k) TAPSIM_ASSERT_OK(ins.BindAll(k, "x").Run());
    EXPECT_THAT(db_->Prepare("INSERT INTO t(k, s) VALUES (?, ?)").status(),
                StatusIs(absl::StatusCode::kInternal));
    // A constraint violation maps to ALREADY_EXISTS and leaves it reusable.
    EXPECT_THAT(ins.BindAll(0, "dup").Run(), StatusIs(absl::StatusCode::kAlreadyExists));
    TAPSIM_ASSERT_OK(ins.BindAll(3, "y").Run());
  }
  EXPECT_EQ(Count(), 4);
  TAPSIM_EXPECT_OK(db_->Prepare("INSERT INTO t(k, s) VALUES (?, ?)"));  // free again
}

TEST_F(SqliteDbTest, NanIsStoredAsNullAndReadBackAsNan) {
  {
    Stmt ins = ValueOrDie(db_->Prepare("INSERT INTO t(k, v) VALUES (?, ?)"));
    TAPSIM_ASSERT_OK(ins.BindAll(1, std::numeric_limits<double>::quiet_NaN()).Run());
    TAPSIM_ASSERT_OK(ins.BindAll(2, 0.1 + 0.2).Run());
  }
  Stmt q = ValueOrDie(db_->Prepare("SELECT v, v IS NULL FROM t ORDER BY k"));
  ASSERT_TRUE(ValueOrDie(q.Step()));
  EXPECT_TRUE(std::isnan(q.Double(0)));
  EXPECT_EQ(q.Int(1), 1);
  ASSERT_TRUE(ValueOrDie(q.Step()));
  EXPECT_EQ(q.Double(0), 0.1 + 0.2);  // bit for bit
  EXPECT_FALSE(ValueOrDie(q.Step()));
}

TEST_F(SqliteDbTest, SyntaxErrorNamesTheStatement) {
  absl::Status st = db_->Prepare("SELEC nonsense").status();
  EXPECT_THAT(st, StatusIs(absl::StatusCode::kInternal));
  EXPECT_NE(st.message().find("SELEC nonsense"), std::string::npos) << st;
}

}  // namespace
}  // namespace tapsim::store::internal
