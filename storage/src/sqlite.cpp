#include "sqlite.hpp"

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace tnav::storage::detail
{

void fail(sqlite3* db, int rc, std::string_view file, std::string_view doing)
{
  const int extended = db != nullptr ? sqlite3_extended_errcode(db) : rc;
  const std::string detail = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  std::string why;
  switch (rc & 0xff)
  {
  case SQLITE_FULL:
    why = "the disk is full or the file size limit is reached (expected room to write)";
    break;
  case SQLITE_READONLY:
    why = extended == SQLITE_READONLY_DIRECTORY
            ? fmt::format("the folder of the file is read-only, so the journal '{}-journal' cannot be created beside "
                          "it (expected a folder tnav may write in)",
                file)
          : extended == SQLITE_READONLY_ROLLBACK
            ? "the file holds a transaction a crash left unfinished, and it is read-only, so it cannot be "
              "rolled back (expected write access to recover it)"
            : "the file is read-only (expected a writable project file)";
    break;
  case SQLITE_NOTADB:
    why = "the file is not an SQLite database (expected a tnav project, *.gpkg)";
    break;
  case SQLITE_CANTOPEN:
    // Open already, a write that cannot open a file is one that cannot create the journal.
    why = doing == "opening it"
            ? "the file cannot be opened or created (expected a readable path in an existing directory)"
            : fmt::format("the journal '{}-journal' cannot be created beside the file (expected a folder tnav may "
                          "write in: every write keeps its rollback journal there until it commits)",
                file);
    break;
  case SQLITE_BUSY:
  case SQLITE_LOCKED:
    why = "another process holds the file locked and did not release it within the busy timeout";
    break;
  case SQLITE_IOERR:
    why = (extended == SQLITE_IOERR_WRITE || extended == SQLITE_IOERR_FSYNC)
            ? "a write failed (disk full, file size limit or I/O error)"
            : "an I/O error occurred";
    break;
  case SQLITE_CORRUPT:
    why = "the file is corrupt";
    break;
  default:
    why = "SQLite reported an error";
    break;
  }
  throw StorageError(fmt::format("{}: {} while {} (SQLite: {}, code {})", file, why, doing, detail, extended));
}

Connection::Connection(const std::string& file, int flags)
  : file_(file)
{
  // Without memory statistics SQLite's allocator takes no global mutex (7 % of an import's time
  // in a profile). sqlite3_config only works before SQLite initialises: when something in the
  // process opened a database first it returns SQLITE_MISUSE and changes nothing, which is fine.
  static const int memstatus = sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);
  (void)memstatus;
  const int rc = sqlite3_open_v2(file.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK)
  {
    sqlite3* db = db_;
    db_ = nullptr;
    try
    {
      fail(db, rc, file_, "opening it");
    }
    catch (...)
    {
      sqlite3_close(db);
      throw;
    }
  }
  sqlite3_extended_result_codes(db_, 1);
}

Connection::~Connection()
{
  if (db_ != nullptr)
  {
    sqlite3_close_v2(db_);
  }
}

Connection::Connection(Connection&& other) noexcept
  : db_(std::exchange(other.db_, nullptr))
  , file_(std::move(other.file_))
{
}

Connection& Connection::operator=(Connection&& other) noexcept
{
  if (this != &other)
  {
    if (db_ != nullptr)
    {
      sqlite3_close_v2(db_);
    }
    db_ = std::exchange(other.db_, nullptr);
    file_ = std::move(other.file_);
  }
  return *this;
}

void Connection::exec(const std::string& sql, std::string_view doing)
{
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
  sqlite3_free(message);
  if (rc != SQLITE_OK)
  {
    fail(db_, rc, file_, doing);
  }
}

Statement Connection::prepare(std::string_view sql) const
{
  return Statement(*this, sql);
}

std::optional<std::int64_t> Connection::query_int(std::string_view sql) const
{
  Statement s(*this, sql);
  if (s.step() && !s.is_null(0))
  {
    return s.column_int(0);
  }
  return std::nullopt;
}

std::optional<std::string> Connection::query_text(std::string_view sql) const
{
  Statement s(*this, sql);
  if (s.step() && !s.is_null(0))
  {
    return s.column_text(0);
  }
  return std::nullopt;
}

std::int64_t Connection::last_insert_rowid() const noexcept
{
  return sqlite3_last_insert_rowid(db_);
}

Statement::Statement(const Connection& db, std::string_view sql)
  : db_(db.handle())
  , file_(db.file())
{
  const int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr);
  if (rc != SQLITE_OK)
  {
    fail(db_, rc, file_, fmt::format("preparing '{}'", sql.substr(0, 60)));
  }
}

Statement::~Statement()
{
  sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& other) noexcept
  : db_(other.db_)
  , stmt_(std::exchange(other.stmt_, nullptr))
  , file_(std::move(other.file_))
{
}

Statement& Statement::bind(int index, double value)
{
  const int rc = sqlite3_bind_double(stmt_, index, value);
  if (rc != SQLITE_OK)
  {
    fail(db_, rc, file_, "binding a parameter");
  }
  return *this;
}

Statement& Statement::bind(int index, std::int64_t value)
{
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK)
  {
    fail(db_, rc, file_, "binding a parameter");
  }
  return *this;
}

Statement& Statement::bind(int index, std::string_view value)
{
  const int rc = sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
  if (rc != SQLITE_OK)
  {
    fail(db_, rc, file_, "binding a parameter");
  }
  return *this;
}

Statement& Statement::bind_static(int index, std::string_view value)
{
  const int rc = sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_STATIC, SQLITE_UTF8);
  if (rc != SQLITE_OK)
  {
    fail(db_, rc, file_, "binding a parameter");
  }
  return *this;
}

Statement& Statement::bind_blob(int index, const void* data, int size)
{
  const int rc = sqlite3_bind_blob(stmt_, index, data, size, SQLITE_TRANSIENT);
  if (rc != SQLITE_OK)
  {
    fail(db_, rc, file_, "binding a parameter");
  }
  return *this;
}

Statement& Statement::bind_null(int index)
{
  const int rc = sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK)
  {
    fail(db_, rc, file_, "binding a parameter");
  }
  return *this;
}

bool Statement::step()
{
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW)
  {
    return true;
  }
  if (rc == SQLITE_DONE)
  {
    return false;
  }
  const std::string sql = sqlite3_sql(stmt_) != nullptr ? sqlite3_sql(stmt_) : "";
  fail(db_, rc, file_, fmt::format("running '{}'", sql.substr(0, 60)));
}

void Statement::run()
{
  while (step())
  {
  }
  reset();
}

void Statement::run_and_rebind()
{
  while (step())
  {
  }
  sqlite3_reset(stmt_);
}

void Statement::reset()
{
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::is_null(int column) const
{
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

int Statement::column_type(int column) const
{
  return sqlite3_column_type(stmt_, column);
}

const unsigned char* Statement::column_blob(int column, int& size) const
{
  const auto* data = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, column));
  size = sqlite3_column_bytes(stmt_, column);
  return data;
}

double Statement::column_double(int column) const
{
  return sqlite3_column_double(stmt_, column);
}

std::int64_t Statement::column_int(int column) const
{
  return sqlite3_column_int64(stmt_, column);
}

std::string Statement::column_text(int column) const
{
  const auto* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr)
  {
    return {};
  }
  return {reinterpret_cast<const char*>(text), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))};
}

std::optional<double> Statement::column_optional_double(int column) const
{
  return is_null(column) ? std::nullopt : std::optional<double>(column_double(column));
}

std::optional<std::int64_t> Statement::column_optional_int(int column) const
{
  return is_null(column) ? std::nullopt : std::optional<std::int64_t>(column_int(column));
}

std::optional<std::string> Statement::column_optional_text(int column) const
{
  return is_null(column) ? std::nullopt : std::optional<std::string>(column_text(column));
}

namespace
{

// `head VALUES (?, ..., ?), ...`: `rows` rows of `columns` parameters.
std::string multi_row_insert(std::string_view head, int columns, std::size_t rows)
{
  std::string row = "(?";
  for (int c = 1; c < columns; ++c)
  {
    row += ", ?";
  }
  row += ')';
  std::string sql(head);
  sql += " VALUES ";
  for (std::size_t r = 0; r < rows; ++r)
  {
    if (r > 0)
    {
      sql += ", ";
    }
    sql += row;
  }
  return sql;
}

} // namespace

BatchInsert::BatchInsert(const Connection& db, std::string_view head, int columns, std::size_t total)
  : columns_(columns)
  , total_(total)
  , full_rows_(total - total % kRows)
{
  if (full_rows_ > 0)
  {
    full_.emplace(db, multi_row_insert(head, columns, kRows));
  }
  if (total % kRows != 0)
  {
    tail_.emplace(db, multi_row_insert(head, columns, total % kRows));
  }
}

BatchInsert& BatchInsert::bind_static(int column, std::string_view value)
{
  current().bind_static(offset_ + column, value);
  return *this;
}

BatchInsert& BatchInsert::bind_blob(int column, const void* data, int size)
{
  current().bind_blob(offset_ + column, data, size);
  return *this;
}

BatchInsert& BatchInsert::bind_null(int column)
{
  current().bind_null(offset_ + column);
  return *this;
}

void BatchInsert::next()
{
  const std::size_t batch = done_ < full_rows_ ? kRows : total_ - full_rows_;
  if (done_ + in_batch_ >= total_)
  {
    throw std::logic_error("BatchInsert::next: more rows than the batch was made for");
  }
  if (++in_batch_ == batch)
  {
    current().run_and_rebind();
    done_ += batch;
    in_batch_ = 0;
  }
  offset_ = static_cast<int>(in_batch_) * columns_;
}

ForeignKeysOff::ForeignKeysOff(Connection& db)
  : db_(db)
{
  if (sqlite3_get_autocommit(db_.handle()) == 0)
  {
    throw std::logic_error("ForeignKeysOff inside a transaction (SQLite would ignore it)");
  }
  db_.exec("PRAGMA foreign_keys = OFF", "turning the foreign-key checks off for a bulk write");
}

ForeignKeysOff::~ForeignKeysOff()
{
  // Outside the transaction again (it committed or rolled back before this runs).
  sqlite3_exec(db_.handle(), "PRAGMA foreign_keys = ON", nullptr, nullptr, nullptr);
}

PageCache::PageCache(Connection& db, std::int64_t kib)
  : db_(db), was_(db.query_int("PRAGMA cache_size").value_or(-2000))
{
  db_.exec(fmt::format("PRAGMA cache_size = {}", -kib), "growing the page cache");
}

PageCache::~PageCache()
{
  sqlite3_exec(db_.handle(), fmt::format("PRAGMA cache_size = {}", was_).c_str(), nullptr, nullptr, nullptr);
}

Transaction::Transaction(Connection& db, Kind kind)
  : db_(db)
{
  db_.exec(kind == Kind::immediate ? "BEGIN IMMEDIATE" : "BEGIN", "starting a transaction");
}

Transaction::~Transaction()
{
  if (!done_)
  {
    sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

void Transaction::commit()
{
  db_.exec("COMMIT", "committing");
  done_ = true;
}

} // namespace tnav::storage::detail
