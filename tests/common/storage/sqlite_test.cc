#include "common/storage/sqlite.h"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/child_process.h"

namespace gtbench {
namespace {

namespace fs = std::filesystem;

class SqliteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("gtb_sqlite_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string DbPath() const { return (dir_ / "meta.db").string(); }

  Database OpenOrDie(const DatabaseOptions& options = {}) {
    absl::StatusOr<Database> db = Database::Open(DbPath(), options);
    EXPECT_TRUE(db.ok()) << db.status();
    return std::move(db).value();
  }

  // The single integer a query returns.
  static int64_t QueryInt(Database& db, std::string_view sql) {
    absl::StatusOr<Statement> statement = db.Prepare(sql);
    EXPECT_TRUE(statement.ok()) << statement.status();
    absl::StatusOr<bool> row = statement->Step();
    EXPECT_TRUE(row.ok() && *row) << row.status();
    return statement->ColumnInt64(0);
  }

  static std::string QueryText(Database& db, std::string_view sql) {
    absl::StatusOr<Statement> statement = db.Prepare(sql);
    EXPECT_TRUE(statement.ok()) << statement.status();
    absl::StatusOr<bool> row = statement->Step();
    EXPECT_TRUE(row.ok() && *row) << row.status();
    return statement->ColumnText(0);
  }

  fs::path dir_;
};

TEST_F(SqliteTest, OpenTurnsOnWalForeignKeysAndNormalSync) {
  Database db = OpenOrDie();
  EXPECT_EQ(QueryText(db, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(QueryInt(db, "PRAGMA foreign_keys"), 1);
  EXPECT_EQ(QueryInt(db, "PRAGMA synchronous"), 1);  // NORMAL
  EXPECT_EQ(QueryInt(db, "PRAGMA busy_timeout"), 5000);

  ASSERT_TRUE(db.Exec("CREATE TABLE t(x INTEGER)").ok());
  EXPECT_TRUE(fs::exists(DbPath() + "-wal"));
}

// Processes opening one fresh file at once all get it in WAL mode, as two
// servers started together on a new database. The switch takes the file's
// exclusive lock; when two openers have both read the fresh header, SQLite
// answers one of them SQLITE_BUSY at once, without the busy handler (a
// wait there could deadlock), and Open retries it within the busy timeout.
TEST_F(SqliteTest, ProcessesOpeningOneFreshFileAtOnceAllGetWal) {
  const std::string path = DbPath();
  for (int round = 0; round < 30; ++round) {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix);
    const auto start = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
    std::vector<pid_t> children;
    for (int c = 0; c < 4; ++c) {
      children.push_back(testing::StartChild([&path, start] {
        while (std::chrono::steady_clock::now() < start) {
        }  // a spin starts them closer together than a sleep
        absl::StatusOr<Database> db = Database::Open(path);
        return db.ok() && QueryText(*db, "PRAGMA journal_mode") == "wal";
      }));
    }
    for (pid_t child : children) ASSERT_EQ(testing::WaitChild(child), 0) << "round " << round;
  }
}

TEST_F(SqliteTest, InMemoryDatabaseOpensWithoutWal) {
  absl::StatusOr<Database> db = Database::Open(":memory:");
  ASSERT_TRUE(db.ok()) << db.status();
  EXPECT_TRUE(db->Exec("CREATE TABLE t(x)").ok());
}

TEST_F(SqliteTest, OpenFailsForAPathInAMissingDirectory) {
  absl::StatusOr<Database> db = Database::Open((dir_ / "absent" / "meta.db").string());
  EXPECT_FALSE(db.ok());
  EXPECT_NE(db.status().message().find("absent"), std::string::npos) << db.status();
}

TEST_F(SqliteTest, ForeignKeyViolationIsFailedPrecondition) {
  Database db = OpenOrDie();
  ASSERT_TRUE(db.Exec("CREATE TABLE benchmarks(id INTEGER PRIMARY KEY);"
                      "CREATE TABLE sequences(id INTEGER PRIMARY KEY,"
                      "  benchmark_id INTEGER NOT NULL REFERENCES benchmarks(id));")
                  .ok());
  absl::Status status = db.Exec("INSERT INTO sequences(id, benchmark_id) VALUES (1, 42)");
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_EQ(QueryInt(db, "SELECT COUNT(*) FROM sequences"), 0);
}

TEST_F(SqliteTest, UniqueViolationIsAlreadyExistsAndNamesTheStatement) {
  Database db = OpenOrDie();
  ASSERT_TRUE(db.Exec("CREATE TABLE users(id INTEGER PRIMARY KEY, name TEXT UNIQUE)").ok());
  ASSERT_TRUE(db.Exec("INSERT INTO users(id, name) VALUES (1, 'ada')").ok());

  absl::Status unique = db.Exec("INSERT INTO users(id, name) VALUES (2, 'ada')");
  EXPECT_EQ(unique.code(), absl::StatusCode::kAlreadyExists) << unique;
  EXPECT_NE(unique.message().find("INSERT INTO users(id,"), std::string::npos) << unique;
  EXPECT_NE(unique.message().find("UNIQUE constraint failed: users.name"), std::string::npos)
      << unique;

  absl::Status primary_key = db.Exec("INSERT INTO users(id, name) VALUES (1, 'bob')");
  EXPECT_EQ(primary_key.code(), absl::StatusCode::kAlreadyExists) << primary_key;
}

TEST_F(SqliteTest, OtherErrorsAreInternal) {
  Database db = OpenOrDie();
  absl::Status status = db.Exec("SELECT * FROM no_such_table");
  EXPECT_EQ(status.code(), absl::StatusCode::kInternal) << status;
  EXPECT_NE(status.message().find("no such table: no_such_table"), std::string::npos) << status;
}

TEST_F(SqliteTest, BlobsWithNulBytesRoundTrip) {
  Database db = OpenOrDie();
  ASSERT_TRUE(db.Exec("CREATE TABLE blobs(id INTEGER PRIMARY KEY, data BLOB)").ok());
  const std::string bytes("\0gt\0bench\0\xff", 12);
  const std::vector<uint8_t> raw = {0x00, 0x01, 0x00, 0xfe};

  absl::StatusOr<Statement> insert = db.Prepare("INSERT INTO blobs(id, data) VALUES (?1, ?2)");
  ASSERT_TRUE(insert.ok()) << insert.status();
  ASSERT_TRUE(insert->BindInt64(1, 1).BindBlob(2, bytes).Step().ok());
  insert->Reset();
  ASSERT_TRUE(insert->BindInt64(1, 2).BindBlob(2, std::span<const uint8_t>(raw)).Step().ok());
  insert->Reset();
  ASSERT_TRUE(insert->BindInt64(1, 3).BindBlob(2, std::string_view()).Step().ok());

  absl::StatusOr<Statement> select = db.Prepare("SELECT data, typeof(data) FROM blobs ORDER BY id");
  ASSERT_TRUE(select.ok()) << select.status();
  ASSERT_TRUE(*select->Step());
  EXPECT_EQ(select->ColumnBlob(0), bytes);
  EXPECT_EQ(select->ColumnText(1), "blob");
  ASSERT_TRUE(*select->Step());
  EXPECT_EQ(select->ColumnBlob(0), std::string(raw.begin(), raw.end()));
  ASSERT_TRUE(*select->Step());
  // An empty blob stays an empty BLOB, not NULL.
  EXPECT_FALSE(select->ColumnIsNull(0));
  EXPECT_EQ(select->ColumnText(1), "blob");
  EXPECT_EQ(select->ColumnBlob(0), "");
  EXPECT_FALSE(*select->Step());
}

TEST_F(SqliteTest, TypedAndOptionalBindsRoundTrip) {
  Database db = OpenOrDie();
  ASSERT_TRUE(
      db.Exec("CREATE TABLE runs(stamp_ns INTEGER, rmse_m REAL, name TEXT, note TEXT)").ok());
  absl::StatusOr<Statement> insert = db.Prepare("INSERT INTO runs VALUES (?, ?, ?, ?)");
  ASSERT_TRUE(insert.ok()) << insert.status();
  const std::optional<std::string> no_note;
  ASSERT_TRUE(
      insert->BindAll(int64_t{1'700'000'000'123'456'789}, 0.125, "fr1/desk", no_note).Step().ok());
  insert->Reset();
  const std::optional<int64_t> no_stamp;
  const std::optional<double> rmse = 2.5;
  ASSERT_TRUE(insert->Bind(1, no_stamp)
                  .Bind(2, rmse)
                  .Bind(3, std::string("kitti/00"))
                  .Bind(4, std::optional<std::string_view>("late"))
                  .Step()
                  .ok());
  EXPECT_EQ(db.Changes(), 1);
  EXPECT_EQ(db.LastInsertRowId(), 2);

  absl::StatusOr<Statement> select = db.Prepare("SELECT * FROM runs ORDER BY rowid");
  ASSERT_TRUE(select.ok()) << select.status();
  ASSERT_EQ(select->ColumnCount(), 4);
  ASSERT_TRUE(*select->Step());
  EXPECT_EQ(select->ColumnInt64(0), 1'700'000'000'123'456'789);
  EXPECT_EQ(select->ColumnDouble(1), 0.125);
  EXPECT_EQ(select->ColumnText(2), "fr1/desk");
  EXPECT_TRUE(select->ColumnIsNull(3));
  ASSERT_TRUE(*select->Step());
  EXPECT_TRUE(select->ColumnIsNull(0));
  EXPECT_EQ(select->ColumnDouble(1), 2.5);
  EXPECT_EQ(select->ColumnText(2), "kitti/00");
  EXPECT_EQ(select->ColumnText(3), "late");
  EXPECT_FALSE(*select->Step());
}

TEST_F(SqliteTest, EmptyTextIsNotNull) {
  Database db = OpenOrDie();
  absl::StatusOr<Statement> select = db.Prepare("SELECT ?1 IS NULL, length(?1)");
  ASSERT_TRUE(select.ok()) << select.status();
  ASSERT_TRUE(*select->BindText(1, std::string_view()).Step());
  EXPECT_EQ(select->ColumnInt64(0), 0);
  EXPECT_EQ(select->ColumnInt64(1), 0);
}

TEST_F(SqliteTest, BindOutOfRangeIsReportedByStep) {
  Database db = OpenOrDie();
  absl::StatusOr<Statement> select = db.Prepare("SELECT ?1");
  ASSERT_TRUE(select.ok()) << select.status();
  absl::StatusOr<bool> row = select->BindInt64(1, 7).BindInt64(2, 8).Step();
  EXPECT_FALSE(row.ok());
  EXPECT_NE(row.status().message().find("parameter 2"), std::string::npos) << row.status();
  // Reset clears the kept error.
  select->Reset();
  row = select->BindInt64(1, 7).Step();
  ASSERT_TRUE(row.ok() && *row) << row.status();
  EXPECT_EQ(select->ColumnInt64(0), 7);
}

TEST_F(SqliteTest, PrepareTakesExactlyOneStatement) {
  Database db = OpenOrDie();
  EXPECT_TRUE(db.Prepare("SELECT 1;  -- trailing comment\n").ok());
  EXPECT_EQ(db.Prepare("SELECT 1; SELECT 2").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(db.Prepare("  ").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(db.Prepare("SELEKT 1").status().code(), absl::StatusCode::kInternal);
}

TEST_F(SqliteTest, StatementMayOutliveItsClosedDatabase) {
  Database db = OpenOrDie();
  absl::StatusOr<Statement> select = db.Prepare("SELECT 1");
  ASSERT_TRUE(select.ok()) << select.status();
  EXPECT_TRUE(db.Close().ok());
  EXPECT_TRUE(db.Close().ok());
  EXPECT_FALSE(db.is_open());
  EXPECT_EQ(db.Exec("SELECT 1").code(), absl::StatusCode::kFailedPrecondition);
  // `select` is finalized after the close; SQLite then frees the connection.
}

}  // namespace
}  // namespace gtbench
