// Reading a tapsim database beside a running server, for tests: one query on
// a read-only connection (WAL mode lets it read while the server writes).
#ifndef TAPSIM_TESTS_TESTING_DB_QUERY_H_
#define TAPSIM_TESTS_TESTING_DB_QUERY_H_

#include <cstdint>
#include <string>
#include <vector>

namespace tapsim::testing {

// The rows `sql` returns, each row's columns joined by '|' (NULL as "NULL").
// A file that cannot be opened or a query that does not prepare is a test
// failure (ADD_FAILURE / EXPECT) and gives no rows.
std::vector<std::string> Query(const std::string& db_path, const std::string& sql);

// The single integer `sql` returns, or -1 (no row, more than one, not an
// integer).
int64_t QueryInt(const std::string& db_path, const std::string& sql);

}  // namespace tapsim::testing

#endif  // TAPSIM_TESTS_TESTING_DB_QUERY_H_
