#include "tests/common/storage/sql/backends.h"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>

#include "common/strings/str_cat.h"

namespace gtbench::sql::testing {
namespace {

std::atomic<int> counter{0};

std::string NewUniqueName() {
  return StrCat("gtbt_", static_cast<int>(getpid()), "_", counter.fetch_add(1));
}

}  // namespace

std::string BackendName(const ::testing::TestParamInfo<Dialect>& info) {
  return info.param == Dialect::kSqlite ? "Sqlite" : "Postgres";
}

void SqlBackendTest::SetUp() {
  unique_ = NewUniqueName();
  if (!postgres()) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / unique_;
    std::filesystem::create_directories(dir);
    temp_dir_ = dir.string();
    url_ = StrCat("sqlite:", (dir / "test.sqlite").string());
    return;
  }
  const char* server = std::getenv("GTBENCH_TEST_PG_URL");
  if (server == nullptr || server[0] == '\0') {
    GTEST_SKIP() << "GTBENCH_TEST_PG_URL is not set; run under scripts/with-postgres.sh to "
                    "test the PostgreSQL backend";
  }
  admin_url_ = server;
  auto admin = OpenConnection(admin_url_);
  ASSERT_TRUE(admin.ok()) << admin.status();
  ASSERT_TRUE((*admin)->ExecuteScript(StrCat("CREATE SCHEMA ", unique_)).ok());
  // Every connection of this test starts in its own schema.
  const char separator = admin_url_.find('?') == std::string::npos ? '?' : '&';
  url_ = StrCat(admin_url_, separator, "options=-csearch_path%3D", unique_);
}

void SqlBackendTest::TearDown() {
  if (!temp_dir_.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(temp_dir_, ignored);
  }
  if (!admin_url_.empty()) {
    auto admin = OpenConnection(admin_url_);
    if (admin.ok()) {
      (*admin)->ExecuteScript(StrCat("DROP SCHEMA IF EXISTS ", unique_, " CASCADE")).IgnoreError();
    }
  }
}

std::unique_ptr<Connection> SqlBackendTest::Connect(const PoolOptions& options) {
  auto connection = OpenConnection(url_, options);
  EXPECT_TRUE(connection.ok()) << connection.status();
  return connection.ok() ? std::move(*connection) : nullptr;
}

std::unique_ptr<ConnectionPool> SqlBackendTest::OpenPool(int size) {
  PoolOptions options;
  options.size = size;
  auto pool = OpenDatabase(url_, options);
  EXPECT_TRUE(pool.ok()) << pool.status();
  return pool.ok() ? std::move(*pool) : nullptr;
}

}  // namespace gtbench::sql::testing
