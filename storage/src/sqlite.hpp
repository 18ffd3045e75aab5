#pragma once
/// @file
/// Private RAII wrappers of the SQLite C API: a connection, a prepared statement and a
/// transaction. Not part of the public headers (sqlite3.h stays out of them).
/// Thread safety: one object is used by one thread at a time; SQLite itself is built serialized.

#include <tnav/storage/project.hpp>

#include <sqlite3.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace tnav::storage::detail
{

/// Throws StorageError naming `file` and what was being done, with SQLite's message and code.
[[noreturn]] void fail(sqlite3* db, int rc, std::string_view file, std::string_view doing);

class Statement;

/// One open SQLite connection. Move-only; closes in the destructor.
class Connection
{
public:
  Connection(const std::string& file, int flags);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;

  [[nodiscard]] sqlite3* handle() const noexcept { return db_; }
  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  /// Runs one or more statements without parameters.
  void exec(const std::string& sql, std::string_view doing = "running SQL");
  [[nodiscard]] Statement prepare(std::string_view sql) const;
  /// The first column of the first row of a query without parameters, or nullopt.
  [[nodiscard]] std::optional<std::int64_t> query_int(std::string_view sql) const;
  [[nodiscard]] std::optional<std::string> query_text(std::string_view sql) const;
  [[nodiscard]] std::int64_t last_insert_rowid() const noexcept;

private:
  sqlite3* db_ = nullptr;
  std::string file_;
};

/// A prepared statement. Bind parameters are 1-based; text is copied (SQLITE_TRANSIENT).
class Statement
{
public:
  Statement(const Connection& db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;

  Statement& bind(int index, double value);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, const std::string& value) { return bind(index, std::string_view(value)); }
  /// Text bound without a copy: it must stay alive and unchanged until the statement is reset.
  Statement& bind_static(int index, std::string_view value);
  Statement& bind_blob(int index, const void* data, int size);
  Statement& bind_null(int index);
  template <typename T>
  Statement& bind(int index, const std::optional<T>& value)
  {
    return value ? bind(index, *value) : bind_null(index);
  }

  /// Steps once: true when a row is available, false when done.
  bool step();
  /// Steps to completion, expecting no rows (INSERT, UPDATE, DDL).
  void run();
  /// Resets for new bindings (bindings are cleared).
  void reset();
  /// As run, but keeps the bindings: for a statement whose every parameter is bound again before
  /// it runs next (a BatchInsert's), which then does not clear hundreds of them each time.
  void run_and_rebind();

  [[nodiscard]] bool is_null(int column) const;
  /// SQLITE_INTEGER, SQLITE_FLOAT, SQLITE_TEXT, SQLITE_BLOB or SQLITE_NULL.
  [[nodiscard]] int column_type(int column) const;
  /// A blob column's bytes (valid until the next step or reset) and their count.
  [[nodiscard]] const unsigned char* column_blob(int column, int& size) const;
  [[nodiscard]] double column_double(int column) const;
  [[nodiscard]] std::int64_t column_int(int column) const;
  [[nodiscard]] std::string column_text(int column) const;
  [[nodiscard]] std::optional<double> column_optional_double(int column) const;
  [[nodiscard]] std::optional<std::int64_t> column_optional_int(int column) const;
  [[nodiscard]] std::optional<std::string> column_optional_text(int column) const;

private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string file_;
};

/// A multi-row INSERT of a known number of rows: `INSERT ... VALUES (?, ...), (?, ...), ...` with
/// `kRows` rows a statement and one shorter statement for the last rows. SQLite's work per
/// statement (opening the table's and indexes' cursors, the AUTOINCREMENT sequence, the foreign
/// key counters) is then paid once per `kRows` rows instead of once a row.
///
/// Bind a row's columns (1-based, as in the column list of `head`), then `next()`; the statement
/// is stepped when its last row is bound, so after `total` rows everything is written.
class BatchInsert
{
public:
  static constexpr std::size_t kRows = 32;

  /// `head` is `INSERT INTO table (a, b, ...)`, with `columns` names.
  BatchInsert(const Connection& db, std::string_view head, int columns, std::size_t total);

  template <typename T>
  BatchInsert& bind(int column, const T& value)
  {
    current().bind(offset_ + column, value);
    return *this;
  }
  /// Text bound without a copy: it must outlive this object's next step (the end of the batch).
  BatchInsert& bind_static(int column, std::string_view value);
  BatchInsert& bind_blob(int column, const void* data, int size);
  BatchInsert& bind_null(int column);
  /// Ends the row; runs the statement when it is the last row of its batch.
  void next();

private:
  Statement& current() noexcept { return done_ < full_rows_ ? *full_ : *tail_; }

  int columns_;
  std::size_t total_;
  std::size_t full_rows_;
  std::optional<Statement> full_;
  std::optional<Statement> tail_;
  std::size_t done_ = 0;
  std::size_t in_batch_ = 0;
  int offset_ = 0;
};

/// For a bulk write whose rows refer to one another by construction (an import: the ids it assigns,
/// its session, the active calibration): the connection's foreign-key checks off while it lives,
/// back on in the destructor. SQLite changes the setting only outside a transaction, so make it
/// before the Transaction and let it outlive it. With the checks off, a multi-row INSERT that
/// resolves its conflicts by `OR ROLLBACK` cannot abort one statement alone, so SQLite keeps no
/// statement journal for it (with them, every page a 32-row INSERT touches was copied to a
/// temporary file first: 1e5 page copies for an import of 2e5 observations).
class ForeignKeysOff
{
public:
  explicit ForeignKeysOff(Connection& db);
  ~ForeignKeysOff();
  ForeignKeysOff(const ForeignKeysOff&) = delete;
  ForeignKeysOff& operator=(const ForeignKeysOff&) = delete;

private:
  Connection& db_;
};

/// The connection's page cache grown to `kib` KiB while it lives, back to what it was in the
/// destructor (for a bulk write whose index and R-tree pages are touched again and again).
class PageCache
{
public:
  PageCache(Connection& db, std::int64_t kib);
  ~PageCache();
  PageCache(const PageCache&) = delete;
  PageCache& operator=(const PageCache&) = delete;

private:
  Connection& db_;
  std::int64_t was_ = -2000;
};

/// `BEGIN IMMEDIATE` (or `BEGIN` for reads) in the constructor; `ROLLBACK` in the destructor unless
/// `commit()` ran.
class Transaction
{
public:
  enum class Kind
  {
    deferred,
    immediate,
  };
  explicit Transaction(Connection& db, Kind kind = Kind::immediate);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

private:
  Connection& db_;
  bool done_ = false;
};

} // namespace tnav::storage::detail
