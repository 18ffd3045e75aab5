// The project file's schema checked on open: tnav's tables are there, and no trigger, view or
// virtual table that neither tnav nor GDAL makes (schema_guard.hpp); and the copy without them
// that `tnav repair` writes (tnav/storage/repair.hpp).

#include "schema_guard.hpp"

#include <tnav/core/validate.hpp>
#include <tnav/storage/project.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <set>
#include <string_view>
#include <utility>

namespace tnav::storage
{
namespace detail
{
namespace
{

/// The tables every tnav project has (schema 1 on); a file without one is not a tnav project.
constexpr std::string_view kRequiredTables[] = {"gpkg_spatial_ref_sys", "gpkg_contents", "gpkg_geometry_columns",
  "gpkg_extensions", "app_meta", "sessions", "calibrations", "observations", "targets", "reference_points",
  "observer_positions"};

/// tnav's own trigger, as schema 1 makes it (schema.cpp).
constexpr std::string_view kObservationsImmutable =
  "CREATE TRIGGER observations_immutable BEFORE UPDATE ON observations "
  "BEGIN SELECT RAISE(ABORT, 'raw observations are immutable'); END";

/// The suffixes of the R-tree triggers GDAL (insert, update1..4, delete) and the GeoPackage
/// specification of 1.4 (update5..7 in place of update1 and update3) make.
constexpr std::string_view kRtreeTriggerSuffixes[] = {"insert", "update1", "update2", "update3", "update4", "update5",
  "update6", "update7", "delete"};

/// The words an R-tree trigger may hold besides its own names: no SELECT, WITH, function or table
/// other than the ST_ bounds and the R-tree, so it can do nothing but keep that index.
const std::set<std::string, std::less<>> kRtreeWords = {"create", "trigger", "after", "insert", "update", "delete",
  "of", "on", "when", "and", "or", "not", "notnull", "isnull", "null", "is", "begin", "end", "into", "values",
  "replace", "from", "where", "in", "set", "new", "old", "st_minx", "st_maxx", "st_miny", "st_maxy", "st_isempty",
  "id", "minx", "maxx", "miny", "maxy", "for", "each", "row"};

/// GDAL's feature count triggers (gpkg_ogr_contents).
const std::set<std::string, std::less<>> kFeatureCountWords = {"create", "trigger", "after", "insert", "delete",
  "on", "begin", "update", "gpkg_ogr_contents", "set", "feature_count", "where", "lower", "table_name", "end", "for",
  "each", "row"};

struct Token
{
  enum class Kind
  {
    word,
    string,
    number,
    punct,
  };
  Kind kind;
  std::string text; ///< a word in lower case without its quotes; a string's contents
  bool operator==(const Token&) const = default;
};

std::string lower(std::string_view s)
{
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
    [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; });
  return out;
}

/// The SQL of a schema object as tokens: words (keywords and names, quoted or not, in lower case),
/// strings, numbers and punctuation; comments and spacing dropped. Enough to compare statements
/// whatever their layout and quoting.
std::vector<Token> tokenize(std::string_view sql)
{
  std::vector<Token> out;
  std::size_t i = 0;
  const auto quoted_until = [&](char close) {
    std::string text;
    ++i;
    while (i < sql.size())
    {
      if (sql[i] == close)
      {
        if (close != ']' && i + 1 < sql.size() && sql[i + 1] == close)
        {
          text += close;
          i += 2;
          continue;
        }
        ++i;
        break;
      }
      text += sql[i++];
    }
    return text;
  };
  while (i < sql.size())
  {
    const char c = sql[i];
    const auto is_word = [](char x) {
      return std::isalnum(static_cast<unsigned char>(x)) != 0 || x == '_' || x == '$' ||
             static_cast<unsigned char>(x) >= 0x80;
    };
    if (std::isspace(static_cast<unsigned char>(c)) != 0)
    {
      ++i;
    }
    else if (sql.substr(i, 2) == "--")
    {
      const std::size_t end = sql.find('\n', i);
      i = end == std::string_view::npos ? sql.size() : end;
    }
    else if (sql.substr(i, 2) == "/*")
    {
      const std::size_t end = sql.find("*/", i + 2);
      i = end == std::string_view::npos ? sql.size() : end + 2;
    }
    else if (c == '"' || c == '`')
    {
      out.push_back({Token::Kind::word, lower(quoted_until(c))});
    }
    else if (c == '[')
    {
      out.push_back({Token::Kind::word, lower(quoted_until(']'))});
    }
    else if (c == '\'')
    {
      out.push_back({Token::Kind::string, quoted_until('\'')});
    }
    else if (std::isdigit(static_cast<unsigned char>(c)) != 0)
    {
      std::size_t end = i;
      while (end < sql.size() && (is_word(sql[end]) || sql[end] == '.'))
      {
        ++end;
      }
      out.push_back({Token::Kind::number, std::string(sql.substr(i, end - i))});
      i = end;
    }
    else if (is_word(c))
    {
      std::size_t end = i;
      while (end < sql.size() && is_word(sql[end]))
      {
        ++end;
      }
      out.push_back({Token::Kind::word, lower(sql.substr(i, end - i))});
      i = end;
    }
    else
    {
      const std::string_view two = sql.substr(i, 2);
      const bool pair = two == "!=" || two == "<>" || two == "<=" || two == ">=" || two == "==" || two == "||";
      out.push_back({Token::Kind::punct, std::string(sql.substr(i, pair ? 2 : 1))});
      i += pair ? 2 : 1;
    }
  }
  while (!out.empty() && out.back() == Token{Token::Kind::punct, ";"})
  {
    out.pop_back();
  }
  return out;
}

bool is_word(const std::vector<Token>& t, std::size_t i, std::string_view word)
{
  return i < t.size() && t[i].kind == Token::Kind::word && t[i].text == word;
}

/// `CREATE TRIGGER name` at the start, with `ON table` once and no other mention of the table.
bool trigger_head(const std::vector<Token>& t, const std::string& name, const std::string& table)
{
  if (!(is_word(t, 0, "create") && is_word(t, 1, "trigger") && is_word(t, 2, name)))
  {
    return false;
  }
  int on_table = 0;
  for (std::size_t i = 3; i < t.size(); ++i)
  {
    if (is_word(t, i, table))
    {
      const bool column = i >= 2 && t[i - 1].text == "." && (is_word(t, i - 2, "new") || is_word(t, i - 2, "old"));
      if (!column)
      {
        if (!is_word(t, i - 1, "on"))
        {
          return false;
        }
        ++on_table;
      }
    }
  }
  return on_table == 1;
}

/// A trigger that keeps GDAL's R-tree `rtree` of `table`.`column`: its words are R-tree words, its
/// names, columns of NEW and OLD, and `column` after OF; punctuation of comparisons and lists only.
bool rtree_trigger(const std::vector<Token>& t, const std::string& name, const std::string& table,
  const std::string& column, const std::string& rtree)
{
  if (!trigger_head(t, name, table))
  {
    return false;
  }
  static const std::set<std::string, std::less<>> punct = {"(", ")", ",", ";", "=", "!=", "<>", "."};
  for (std::size_t i = 3; i < t.size(); ++i)
  {
    const Token& k = t[i];
    if (k.kind == Token::Kind::punct)
    {
      if (!punct.contains(k.text))
      {
        return false;
      }
      continue;
    }
    if (k.kind != Token::Kind::word)
    {
      return false;
    }
    const bool after_new_old = t[i - 1].text == "." && (is_word(t, i - 2, "new") || is_word(t, i - 2, "old"));
    const bool ok = kRtreeWords.contains(k.text) || k.text == rtree || k.text == table || after_new_old ||
                    (k.text == column && is_word(t, i - 1, "of"));
    if (!ok)
    {
      return false;
    }
  }
  return true;
}

/// GDAL's `trigger_{insert,delete}_feature_count_T`: one UPDATE of gpkg_ogr_contents for T.
bool feature_count_trigger(const std::vector<Token>& t, const std::string& name, const std::string& table)
{
  if (!trigger_head(t, name, table))
  {
    return false;
  }
  static const std::set<std::string, std::less<>> punct = {"(", ")", ";", "=", "+", "-"};
  for (std::size_t i = 3; i < t.size(); ++i)
  {
    const Token& k = t[i];
    const bool ok = (k.kind == Token::Kind::punct && punct.contains(k.text)) ||
                    (k.kind == Token::Kind::word && (kFeatureCountWords.contains(k.text) || k.text == table)) ||
                    (k.kind == Token::Kind::string && lower(k.text) == table) ||
                    (k.kind == Token::Kind::number && k.text == "1");
    if (!ok)
    {
      return false;
    }
  }
  return true;
}

/// `CREATE VIRTUAL TABLE rtree USING rtree(id, minx, maxx, miny, maxy)`.
bool rtree_table(const std::vector<Token>& t, const std::string& rtree)
{
  const std::vector<Token> expected = tokenize(fmt::format(
    "CREATE VIRTUAL TABLE \"{}\" USING rtree(id, minx, maxx, miny, maxy)", rtree));
  return t == expected;
}

std::string object_list(const std::vector<ForeignObject>& objects)
{
  std::string out;
  for (const ForeignObject& o : objects)
  {
    out += out.empty() ? "" : ", ";
    out += o.type == "trigger" ? fmt::format("trigger {} on {}", quoted_value(o.name), quoted_value(o.table))
                               : fmt::format("{} {}", o.type, quoted_value(o.name));
  }
  return out;
}

/// SQLite before 3.41 does not mark its R-tree module innocuous, so with trusted_schema off the
/// R-tree triggers GDAL adds make every write of their table fail ("unsafe use of virtual table").
/// Those triggers were checked to write their R-tree alone (`rtree_trigger`), and every other
/// trigger, view and virtual table refused, so trusted_schema goes back on for such a file when
/// that SQLite refuses them: probes that compile each R-tree table's INSERT and DELETE triggers.
void allow_rtree_writes(Connection& db)
{
  std::vector<std::string> tables;
  {
    Statement s = db.prepare("SELECT DISTINCT tbl_name FROM sqlite_master WHERE type = 'trigger' AND name LIKE 'rtree\\_%' "
                             "ESCAPE '\\'");
    while (s.step())
    {
      tables.push_back(s.column_text(0));
    }
  }
  for (std::string table : tables)
  {
    for (std::size_t at = table.find('"'); at != std::string::npos; at = table.find('"', at + 2))
    {
      table.insert(at, 1, '"');
    }
    // Prepared, never run.
    for (const std::string& probe :
      {fmt::format("INSERT INTO \"{}\" DEFAULT VALUES", table), fmt::format("DELETE FROM \"{}\" WHERE 0", table)})
    {
      sqlite3_stmt* stmt = nullptr;
      const int rc = sqlite3_prepare_v2(db.handle(), probe.c_str(), static_cast<int>(probe.size()), &stmt, nullptr);
      sqlite3_finalize(stmt);
      if (rc != SQLITE_OK)
      {
        db.exec("PRAGMA trusted_schema = ON", "allowing GDAL's R-tree triggers");
        return;
      }
    }
  }
}

} // namespace

std::vector<ForeignObject> foreign_objects(const Connection& db)
{
  // The R-trees GDAL registered: (table, column) in lower case.
  std::vector<std::pair<std::string, std::string>> rtrees;
  const bool has_extensions =
    db.query_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'gpkg_extensions'").value_or(0) > 0;
  if (has_extensions)
  {
    Statement s = db.prepare("SELECT lower(table_name), lower(column_name) FROM gpkg_extensions "
                             "WHERE extension_name = 'gpkg_rtree_index' AND table_name IS NOT NULL "
                             "AND column_name IS NOT NULL");
    while (s.step())
    {
      rtrees.emplace_back(s.column_text(0), s.column_text(1));
    }
  }
  const bool has_ogr_contents =
    db.query_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'gpkg_ogr_contents'").value_or(0) > 0;
  const std::vector<Token> immutable = tokenize(kObservationsImmutable);

  std::vector<ForeignObject> out;
  Statement s = db.prepare("SELECT type, name, tbl_name, coalesce(sql, '') FROM sqlite_master "
                           "WHERE type IN ('trigger', 'view') OR (type = 'table' AND sql LIKE 'CREATE VIRTUAL%') "
                           "ORDER BY rowid");
  while (s.step())
  {
    const std::string type = s.column_text(0);
    const std::string name = s.column_text(1);
    const std::string table = s.column_text(2);
    const std::vector<Token> tokens = tokenize(s.column_text(3));
    const std::string n = lower(name);
    const std::string tbl = lower(table);
    bool known = false;
    if (type == "trigger")
    {
      known = n == "observations_immutable" && tbl == "observations" && tokens == immutable;
      for (const auto& [t, c] : rtrees)
      {
        const std::string rtree = fmt::format("rtree_{}_{}", t, c);
        for (const std::string_view suffix : kRtreeTriggerSuffixes)
        {
          known = known || (n == fmt::format("{}_{}", rtree, suffix) && tbl == t && rtree_trigger(tokens, n, t, c, rtree));
        }
      }
      known = known || (has_ogr_contents &&
                         (n == "trigger_insert_feature_count_" + tbl || n == "trigger_delete_feature_count_" + tbl) &&
                         feature_count_trigger(tokens, n, tbl));
    }
    else if (type == "table")
    {
      for (const auto& [t, c] : rtrees)
      {
        const std::string rtree = fmt::format("rtree_{}_{}", t, c);
        known = known || (n == rtree && rtree_table(tokens, rtree));
      }
    }
    if (!known)
    {
      out.push_back({type == "table" ? "virtual table" : type, name, type == "trigger" ? table : name});
    }
  }
  return out;
}

void guard_schema(Connection& db, const std::string& file)
{
  // Functions and virtual tables in triggers and views must then be innocuous: tnav's ST_ functions
  // and SQLite's built-in ones are, load_extension and the like are not.
  db.exec("PRAGMA trusted_schema = OFF", "turning trusted_schema off");
  for (const std::string_view table : kRequiredTables)
  {
    Statement s = db.prepare("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?");
    s.bind(1, table);
    if (!s.step() || s.column_int(0) == 0)
    {
      throw StorageError(fmt::format("{}: not a tnav project: it has no table '{}' (expected every table 'tnav new' "
                                     "makes; was it edited by hand?)",
        file, table));
    }
  }
  const std::vector<ForeignObject> foreign = foreign_objects(db);
  if (foreign.empty())
  {
    allow_rtree_writes(db);
    return;
  }
  {
    throw StorageError(fmt::format("{}: the file holds {} that neither tnav nor GDAL makes, which could run SQL of "
                                   "its own on tnav's reads and writes: {} (expected none; 'tnav repair {} -o "
                                   "COPY.gpkg' writes a copy without {})",
      file, foreign.size() == 1 ? "an object" : fmt::format("{} objects", foreign.size()), object_list(foreign), file,
      foreign.size() == 1 ? "it" : "them"));
  }
}

} // namespace detail

std::vector<ForeignObject> write_repaired_copy(const std::filesystem::path& project, const std::filesystem::path& copy)
{
  const std::string name = project.string();
  {
    detail::Connection source(name, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX);
    source.exec("PRAGMA trusted_schema = OFF", "turning trusted_schema off");
    const bool tnav = source.query_int("PRAGMA application_id").value_or(0) == 0x47504B47 &&
                      source.query_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'app_meta'")
                          .value_or(0) == 1 &&
                      source.query_text("SELECT value FROM app_meta WHERE key = 'application'") == "tnav";
    if (!tnav)
    {
      throw StorageError(fmt::format("{}: not a tnav project (expected a GeoPackage made by 'tnav new' to repair)", name));
    }
    // A copy of every page of the file, objects included: VACUUM runs no trigger.
    source.prepare("VACUUM INTO ?").bind(1, copy.string()).run();
  }
  std::vector<ForeignObject> removed;
  {
    detail::Connection db(copy.string(), SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX);
    db.exec("PRAGMA trusted_schema = OFF", "turning trusted_schema off");
    removed = detail::foreign_objects(db);
    detail::Transaction tx(db);
    bool schema_written = false;
    for (const ForeignObject& o : removed)
    {
      std::string quoted_name = o.name;
      for (std::size_t at = quoted_name.find('"'); at != std::string::npos; at = quoted_name.find('"', at + 2))
      {
        quoted_name.insert(at, 1, '"');
      }
      if (o.type == "trigger")
      {
        db.exec(fmt::format("DROP TRIGGER \"{}\"", quoted_name), "removing a trigger");
      }
      else if (o.type == "view")
      {
        db.exec(fmt::format("DROP VIEW \"{}\"", quoted_name), "removing a view");
      }
      else
      {
        try
        {
          db.exec(fmt::format("DROP TABLE \"{}\"", quoted_name), "removing a virtual table");
        }
        catch (const StorageError&)
        {
          // A module SQLite does not have ("no such module") cannot drop its table: its row goes.
          db.exec("PRAGMA writable_schema = ON", "removing a virtual table");
          db.prepare("DELETE FROM sqlite_master WHERE type = 'table' AND name = ?").bind(1, o.name).run();
          schema_written = true;
        }
      }
    }
    if (schema_written)
    {
      // The schema cookie moves on, so that every connection reads the schema again.
      const auto cookie = db.query_int("PRAGMA schema_version").value_or(0);
      db.exec(fmt::format("PRAGMA schema_version = {}", cookie + 1), "removing a virtual table");
      db.exec("PRAGMA writable_schema = OFF", "removing a virtual table");
    }
    tx.commit();
  }
  // The copy must now open as any project does.
  (void)Project::open(copy, OpenMode::read_only);
  return removed;
}

} // namespace tnav::storage
