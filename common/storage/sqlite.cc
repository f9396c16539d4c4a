#include "common/storage/sqlite.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status/status_macros.h"
#include "common/storage/sql_head.h"

namespace gtbench {
namespace {

absl::StatusCode CodeFor(int rc) {
  switch (rc) {
    case SQLITE_CONSTRAINT_UNIQUE:
    case SQLITE_CONSTRAINT_PRIMARYKEY:
    case SQLITE_CONSTRAINT_ROWID:
      return absl::StatusCode::kAlreadyExists;
    case SQLITE_CONSTRAINT_FOREIGNKEY:
      return absl::StatusCode::kFailedPrecondition;
    default:
      break;
  }
  // The primary code is the low byte of an extended one (SQLITE_BUSY_SNAPSHOT, ...).
  if ((rc & 0xff) == SQLITE_BUSY) return absl::StatusCode::kUnavailable;
  return absl::StatusCode::kInternal;
}

absl::Status SqliteError(int rc, sqlite3* db, std::string_view sql) {
  // sqlite3_errmsg describes the most recent failure on the connection, which
  // is this one as long as the connection is used from one thread at a time.
  const char* message = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  return absl::Status(CodeFor(rc), absl::StrFormat("sqlite: \"%s\": %s", SqlHead(sql), message));
}

bool IsBlank(std::string_view text) {
  for (char c : text) {
    if (!absl::ascii_isspace(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

}  // namespace

// --- Statement --------------------------------------------------------------

Statement::Statement(sqlite3_stmt* stmt) : stmt_(stmt) {}

Statement::Statement(Statement&& other) noexcept
    : stmt_(std::exchange(other.stmt_, nullptr)), bind_status_(std::move(other.bind_status_)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    stmt_ = std::exchange(other.stmt_, nullptr);
    bind_status_ = std::move(other.bind_status_);
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }  // a no-op on nullptr

Statement& Statement::KeepBindResult(int rc, int index) {
  if (rc != SQLITE_OK && bind_status_.ok()) {
    absl::Status error = SqliteError(rc, sqlite3_db_handle(stmt_), sql());
    bind_status_ = absl::Status(error.code(),
                                absl::StrCat(error.message(), " (binding parameter ", index, ")"));
  }
  return *this;
}

Statement& Statement::BindInt64(int index, int64_t value) {
  return KeepBindResult(sqlite3_bind_int64(stmt_, index, value), index);
}

Statement& Statement::BindDouble(int index, double value) {
  return KeepBindResult(sqlite3_bind_double(stmt_, index, value), index);
}

Statement& Statement::BindText(int index, std::string_view value) {
  // A null data pointer would bind NULL instead of an empty string.
  const char* data = value.data() != nullptr ? value.data() : "";
  return KeepBindResult(
      sqlite3_bind_text64(stmt_, index, data, value.size(), SQLITE_TRANSIENT, SQLITE_UTF8), index);
}

Statement& Statement::BindBlob(int index, std::span<const uint8_t> bytes) {
  // Likewise sqlite3_bind_blob(nullptr) means NULL; an empty BLOB is a zeroblob.
  if (bytes.empty()) return KeepBindResult(sqlite3_bind_zeroblob(stmt_, index, 0), index);
  return KeepBindResult(
      sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT), index);
}

Statement& Statement::BindBlob(int index, std::string_view bytes) {
  return BindBlob(index, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(bytes.data()),
                                                  bytes.size()));
}

Statement& Statement::BindNull(int index) {
  return KeepBindResult(sqlite3_bind_null(stmt_, index), index);
}

absl::StatusOr<bool> Statement::Step() {
  if (stmt_ == nullptr) {
    return absl::FailedPreconditionError("sqlite: Step on a moved-from Statement");
  }
  if (!bind_status_.ok()) return bind_status_;
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return SqliteError(rc, sqlite3_db_handle(stmt_), sql());
}

void Statement::Reset() {
  // sqlite3_reset repeats the last step's error code; Step already reported it.
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bind_status_ = absl::OkStatus();
}

int Statement::ColumnCount() const { return sqlite3_column_count(stmt_); }

int64_t Statement::ColumnInt64(int i) const { return sqlite3_column_int64(stmt_, i); }

double Statement::ColumnDouble(int i) const { return sqlite3_column_double(stmt_, i); }

std::string Statement::ColumnText(int i) const {
  // Pointer first, then length: the documented order for a stable answer.
  const unsigned char* text = sqlite3_column_text(stmt_, i);
  const int size = sqlite3_column_bytes(stmt_, i);
  if (text == nullptr) return std::string();
  return std::string(reinterpret_cast<const char*>(text), static_cast<size_t>(size));
}

std::string Statement::ColumnBlob(int i) const {
  const void* blob = sqlite3_column_blob(stmt_, i);
  const int size = sqlite3_column_bytes(stmt_, i);
  if (blob == nullptr) return std::string();
  return std::string(static_cast<const char*>(blob), static_cast<size_t>(size));
}

bool Statement::ColumnIsNull(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }

std::string_view Statement::sql() const {
  const char* text = stmt_ != nullptr ? sqlite3_sql(stmt_) : nullptr;
  return text != nullptr ? std::string_view(text) : std::string_view();
}

// --- Database ---------------------------------------------------------------

namespace {

// The journal mode after asking for WAL. Switching a file to WAL takes its
// exclusive lock; connections opening a fresh file at once can each hold
// the shared lock while wanting that one, and SQLite then answers
// SQLITE_BUSY at once, without the busy handler (waiting could only
// deadlock). So the switch is retried here, within the busy timeout.
// Without it, two processes migrating a fresh file at once failed 27 runs
// of 60 (SqlMigrationsTest), and every run of the 4-process test failed.
absl::StatusOr<std::string> EnableWal(Database& db, int busy_timeout_ms) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(busy_timeout_ms);
  for (int wait_ms = 1;; wait_ms = std::min(2 * wait_ms, 50)) {
    absl::StatusOr<std::string> mode = [&db]() -> absl::StatusOr<std::string> {
      GTB_ASSIGN_OR_RETURN(Statement wal, db.Prepare("PRAGMA journal_mode=WAL"));
      GTB_ASSIGN_OR_RETURN(bool has_row, wal.Step());
      return has_row ? absl::AsciiStrToLower(wal.ColumnText(0)) : std::string();
    }();
    if (!absl::IsUnavailable(mode.status()) || std::chrono::steady_clock::now() >= deadline) {
      return mode;
    }
    sqlite3_sleep(wait_ms);
  }
}

}  // namespace

absl::StatusOr<Database> Database::Open(const std::string& path, const DatabaseOptions& options) {
  sqlite3* raw = nullptr;
  const int flags = options.read_only
                        ? SQLITE_OPEN_READONLY | SQLITE_OPEN_FULLMUTEX
                        : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  // Owning from here on: even a failed open returns a handle to close.
  Database db(raw);
  if (rc != SQLITE_OK) {
    absl::Status error = SqliteError(rc, raw, "open");
    return absl::Status(error.code(), absl::StrCat(path, ": ", error.message()));
  }
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);
  if (options.read_only) {
    GTB_RETURN_IF_ERROR(db.Exec("PRAGMA foreign_keys=ON;"));
    return db;
  }

  GTB_ASSIGN_OR_RETURN(const std::string mode, EnableWal(db, options.busy_timeout_ms));
  const bool in_memory = path.empty() || path == ":memory:" || mode == "memory";
  if (mode != "wal" && !in_memory) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, ": cannot enable WAL (journal_mode is '", mode, "')"));
  }
  GTB_RETURN_IF_ERROR(db.Exec("PRAGMA foreign_keys=ON; PRAGMA synchronous=NORMAL;"));
  return db;
}

Database::Database(Database&& other) noexcept : db_(std::exchange(other.db_, nullptr)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    Close().IgnoreError();
    db_ = std::exchange(other.db_, nullptr);
  }
  return *this;
}

Database::~Database() { Close().IgnoreError(); }

absl::Status Database::Close() {
  if (db_ == nullptr) return absl::OkStatus();
  sqlite3* db = std::exchange(db_, nullptr);
  // close_v2 defers the real close until live statements are finalized.
  const int rc = sqlite3_close_v2(db);
  if (rc != SQLITE_OK) return SqliteError(rc, nullptr, "close");
  return absl::OkStatus();
}

absl::Status Database::Exec(std::string_view sql) {
  if (db_ == nullptr) return absl::FailedPreconditionError("sqlite: Exec on a closed Database");
  std::string_view rest = sql;
  while (!IsBlank(rest)) {
    sqlite3_stmt* raw = nullptr;
    const char* tail = nullptr;
    const int rc = sqlite3_prepare_v2(db_, rest.data(), static_cast<int>(rest.size()), &raw, &tail);
    if (rc != SQLITE_OK) return SqliteError(rc, db_, rest);
    rest.remove_prefix(static_cast<size_t>(tail - rest.data()));
    if (raw == nullptr) continue;  // only a comment or a stray ';'
    Statement statement(raw);
    bool has_row = true;
    while (has_row) {
      GTB_ASSIGN_OR_RETURN(has_row, statement.Step());
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<Statement> Database::Prepare(std::string_view sql) {
  if (db_ == nullptr) return absl::FailedPreconditionError("sqlite: Prepare on a closed Database");
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  int rc = IsBlank(sql)
               ? SQLITE_OK
               : sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &raw, &tail);
  if (rc != SQLITE_OK) return SqliteError(rc, db_, sql);
  if (raw == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("sqlite: \"", SqlHead(sql), "\": no statement"));
  }
  Statement statement(raw);
  // Anything after the first statement must be blank or comments: a second
  // statement would silently never run.
  std::string_view rest = sql.substr(static_cast<size_t>(tail - sql.data()));
  if (!IsBlank(rest)) {
    sqlite3_stmt* extra = nullptr;
    rc = sqlite3_prepare_v2(db_, rest.data(), static_cast<int>(rest.size()), &extra, nullptr);
    const bool has_extra = rc != SQLITE_OK || extra != nullptr;
    sqlite3_finalize(extra);
    if (has_extra) {
      return absl::InvalidArgumentError(
          absl::StrCat("sqlite: \"", SqlHead(sql),
                       "\": Prepare takes one statement; more follow: \"", SqlHead(rest), "\""));
    }
  }
  return statement;
}

int64_t Database::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }

int64_t Database::Changes() const { return sqlite3_changes64(db_); }

}  // namespace gtbench
