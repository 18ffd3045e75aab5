// The private SQLite wrappers: a multi-row INSERT writes exactly the rows bound, in order, for
// every count around its batch size, and refuses a row more than it was made for.

#include "sqlite.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace
{

using tnav::storage::detail::BatchInsert;
using tnav::storage::detail::Connection;
using tnav::storage::detail::Statement;

TEST(BatchInsert, WritesEveryRowInOrderForAnyCount)
{
  constexpr std::size_t k = BatchInsert::kRows;
  for (const std::size_t total : {std::size_t{0}, std::size_t{1}, k - 1, k, k + 1, 2 * k, 3 * k + 7})
  {
    Connection db(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    db.exec("CREATE TABLE t (id INTEGER PRIMARY KEY, a INTEGER NOT NULL, b TEXT, c DOUBLE)");
    std::vector<std::string> names;
    for (std::size_t i = 0; i < total; ++i)
    {
      names.push_back("row " + std::to_string(i));
    }
    BatchInsert insert(db, "INSERT INTO t (a, b, c)", 3, total);
    for (std::size_t i = 0; i < total; ++i)
    {
      insert.bind(1, static_cast<std::int64_t>(i)).bind_static(2, names[i]);
      if (i % 3 == 0)
      {
        insert.bind_null(3);
      }
      else
      {
        insert.bind(3, 0.5 * static_cast<double>(i));
      }
      insert.next();
    }
    EXPECT_THROW(insert.next(), std::logic_error) << total;
    Statement rows = db.prepare("SELECT a, b, c FROM t ORDER BY id");
    std::size_t i = 0;
    while (rows.step())
    {
      EXPECT_EQ(rows.column_int(0), static_cast<std::int64_t>(i));
      EXPECT_EQ(rows.column_text(1), "row " + std::to_string(i));
      EXPECT_EQ(rows.is_null(2), i % 3 == 0);
      if (i % 3 != 0)
      {
        EXPECT_EQ(rows.column_double(2), 0.5 * static_cast<double>(i));
      }
      ++i;
    }
    EXPECT_EQ(i, total);
  }
}

TEST(BatchInsert, AFailingRowFailsItsBatch)
{
  Connection db(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db.exec("CREATE TABLE t (a INTEGER NOT NULL)");
  BatchInsert insert(db, "INSERT INTO t (a)", 1, 2);
  insert.bind(1, std::int64_t{1});
  insert.next();
  insert.bind_null(1);
  EXPECT_THROW(insert.next(), tnav::storage::StorageError);
  EXPECT_EQ(db.query_int("SELECT count(*) FROM t"), 0);
}

} // namespace
