// One fixture for every seam test, parameterised over the backends so the
// same test code runs on SQLite (a temp file) and PostgreSQL (a fresh schema
// of the server in GTBENCH_TEST_PG_URL; skipped when it is not set).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "common/storage/sql/connection.h"
#include "common/storage/sql/pool.h"
#include "tests/support/child_process.h"

namespace gtbench::sql::testing {

class SqlBackendTest : public ::testing::TestWithParam<Dialect> {
 protected:
  void SetUp() override;
  void TearDown() override;

  Dialect dialect() const { return GetParam(); }
  bool postgres() const { return dialect() == Dialect::kPostgres; }
  // A URL for OpenDatabase / OpenConnection / OpenNotifier, private to this test.
  const std::string& url() const { return url_; }
  // A name unique to this test (PostgreSQL notification channels are
  // server-wide).
  const std::string& unique_name() const { return unique_; }
  // The column type for bytes: BLOB or BYTEA.
  std::string_view BlobType() const { return postgres() ? "BYTEA" : "BLOB"; }

  std::unique_ptr<Connection> Connect(const PoolOptions& options = {});
  std::unique_ptr<ConnectionPool> OpenPool(int size);

 private:
  std::string url_;
  std::string unique_;
  std::string temp_dir_;
  std::string admin_url_;  // PostgreSQL: the server URL without the schema
};

// Test names read `.../Sqlite` and `.../Postgres`.
std::string BackendName(const ::testing::TestParamInfo<Dialect>& info);

#define GTB_INSTANTIATE_FOR_BACKENDS(suite)                                                  \
  INSTANTIATE_TEST_SUITE_P(Backends, suite,                                                   \
                           ::testing::Values(::gtbench::sql::Dialect::kSqlite,               \
                                             ::gtbench::sql::Dialect::kPostgres),            \
                           ::gtbench::sql::testing::BackendName)

// "Another process" tests fork a child that shares only the database URL.
using ::gtbench::testing::StartChild;
using ::gtbench::testing::WaitChild;

}  // namespace gtbench::sql::testing
