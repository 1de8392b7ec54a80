# tapsim_store: the service's durable state behind RunStore; the only place
# with SQL (SQLite, sqlite3 C API).
tapsim_cc_library(NAME tapsim_store
  SRCS
    arch_sizes_column.cc
    backup.cc
    page_token.cc
    record_columns.cc
    records.cc
    schema.cc
    sqlite_db.cc
    sqlite_queue.cc
    sqlite_results.cc
    sqlite_run_quota.cc
    sqlite_store.cc
    sqlite_tokens.cc
  HDRS
    arch_sizes_column.h
    backup.h
    page_token.h
    record_columns.h
    records.h
    run_store.h
    schema.h
    sqlite_db.h
    sqlite_store.h
    token_store.h
  DEPS tapsim_sim_records absl::status absl::statusor absl::time absl::span
  PRIVATE_DEPS tapsim_util SQLite::SQLite3 absl::strings absl::str_format absl::synchronization
    absl::flat_hash_map)

if(TAPSIM_BUILD_TESTS)
  tapsim_cc_test(NAME tapsim_store_test
    SRCS
      backup_test.cc
      sqlite_store_test.cc
      sqlite_queue_test.cc
      sqlite_run_quota_test.cc
      schema_test.cc
      sqlite_db_test.cc
    DEPS tapsim_store tapsim_sim SQLite::SQLite3 absl::strings absl::str_format)
endif()
