// A small RAII layer over the SQLite C API: a connection that closes itself, prepared statements
// that finalize themselves, binding by position, and errors as Status values. Nothing here knows
// the daemon's tables; sqlite_store.cpp does.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "pdsfem/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace pdsfem::service {

// A value bound to a statement parameter: NULL, integer, real or text.
using SqlValue = std::variant<std::monostate, std::int64_t, double, std::string>;

class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Binds parameter `index` (1-based).
  Statement& bind(int index, const SqlValue& value);
  Statement& bind_all(const std::vector<SqlValue>& values);
  // Advances one row: true while a row is available; errors go to status().
  bool step();
  // Runs to completion, discarding rows.
  Status run();
  const Status& status() const { return status_; }

  bool is_null(int column) const;
  std::int64_t integer(int column) const;
  double real(int column) const;
  std::string text(int column) const;
  std::optional<double> optional_real(int column) const;
  std::optional<std::int64_t> optional_integer(int column) const;
  SqlValue value(int column) const;
  int column_count() const;
  std::string column_name(int column) const;

 private:
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;
};

class Database {
 public:
  Database() = default;
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  // Opens (creating) the file; serialized threading mode, a busy timeout so that a second
  // connection waits rather than failing.
  static Result<Database> open(const std::string& path);

  Result<Statement> prepare(const std::string& sql);
  // Runs one or more statements without parameters.
  Status exec(const std::string& sql);
  // Runs one statement with parameters.
  Status exec(const std::string& sql, const std::vector<SqlValue>& values);
  std::int64_t last_insert_id() const;
  int changes() const;
  sqlite3* handle() { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back unless commit() succeeded.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  const Status& begin_status() const { return begin_; }
  Status commit();

 private:
  Database& db_;
  Status begin_;
  bool done_ = false;
};

}  // namespace pdsfem::service
