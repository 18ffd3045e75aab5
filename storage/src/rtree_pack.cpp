// Packs a GeoPackage R-tree from its table's rows in one pass (sort-tile-recursive), writing the
// three tables behind SQLite's rtree module directly. SQLite builds an R-tree one insert at a
// time, about 10 to 14 microseconds an entry; a bulk import of 2e5 shots fills three of them, so
// an empty or small tree that a bulk write outgrows is packed whole instead.
//
// The format is SQLite's (ext/rtree/rtree.c, "Database Format of R-Tree Tables"): the tree's nodes
// are rows of `%_node` (nodeno, data), node 1 the root; every node's blob has the root node's
// length; its first two bytes are the tree's depth (root only, big-endian; 0 for a root that is a
// leaf), the next two its number of cells, then the cells: an 8-byte big-endian integer (the
// entry's rowid in a leaf, the child node's number otherwise) and the box as 4-byte big-endian
// floats (minx, maxx, miny, maxy), a minimum rounded down and a maximum up. `%_rowid` maps each
// entry to its leaf, `%_parent` each node but the root to its parent.

#include "schema.hpp"
#include "sqlite.hpp"

#include <tnav/storage/geometry.hpp>
#include <tnav/storage/project.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace tnav::storage::detail
{

namespace
{

struct Cell
{
  std::int64_t id = 0; // the entry's rowid, or a child node's number
  float box[4] = {}; // minx, maxx, miny, maxy
};

float round_down(double d)
{
  float f = static_cast<float>(d);
  if (static_cast<double>(f) > d)
  {
    f = std::nextafter(f, -INFINITY);
  }
  return f;
}

float round_up(double d)
{
  float f = static_cast<float>(d);
  if (static_cast<double>(f) < d)
  {
    f = std::nextafter(f, INFINITY);
  }
  return f;
}

void put_u16(unsigned char* p, unsigned v)
{
  p[0] = static_cast<unsigned char>(v >> 8);
  p[1] = static_cast<unsigned char>(v);
}

void put_u32(unsigned char* p, std::uint32_t v)
{
  for (int i = 0; i < 4; ++i)
  {
    p[i] = static_cast<unsigned char>(v >> (24 - 8 * i));
  }
}

void put_i64(unsigned char* p, std::int64_t v)
{
  const auto u = static_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i)
  {
    p[i] = static_cast<unsigned char>(u >> (56 - 8 * i));
  }
}

float centre(const Cell& c, int axis) { return 0.5F * (c.box[2 * axis] + c.box[2 * axis + 1]); }

/// Orders `cells` so that consecutive runs of `fanout` make compact nodes: sorted by x, cut into
/// about sqrt(nodes) vertical slices, each slice sorted by y (Leutenegger, Lopez and Edgington).
void tile(std::vector<Cell>& cells, std::size_t fanout)
{
  const std::size_t nodes = (cells.size() + fanout - 1) / fanout;
  const auto slices = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(nodes))));
  const std::size_t per_slice = slices * fanout;
  std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) { return centre(a, 0) < centre(b, 0); });
  for (std::size_t at = 0; at < cells.size(); at += per_slice)
  {
    const auto end = cells.begin() + static_cast<std::ptrdiff_t>(std::min(cells.size(), at + per_slice));
    std::sort(cells.begin() + static_cast<std::ptrdiff_t>(at), end,
      [](const Cell& a, const Cell& b) { return centre(a, 1) < centre(b, 1); });
  }
}

class Writer
{
public:
  Writer(Connection& db, const std::string& rtree, std::size_t node_size)
    : node_size_(node_size),
      node_(db.prepare(fmt::format("INSERT INTO \"{}_node\" (nodeno, data) VALUES (?, ?)", rtree))),
      parent_(db.prepare(fmt::format("INSERT INTO \"{}_parent\" (nodeno, parentnode) VALUES (?, ?)", rtree)))
  {
  }

  void node(std::int64_t number, unsigned depth, std::span<const Cell> cells)
  {
    std::vector<unsigned char> blob(node_size_, 0);
    put_u16(blob.data(), depth);
    put_u16(blob.data() + 2, static_cast<unsigned>(cells.size()));
    unsigned char* p = blob.data() + 4;
    for (const Cell& c : cells)
    {
      put_i64(p, c.id);
      for (int k = 0; k < 4; ++k)
      {
        put_u32(p + 8 + 4 * k, std::bit_cast<std::uint32_t>(c.box[k]));
      }
      p += kCellBytes;
    }
    node_.bind(1, number).bind_blob(2, blob.data(), static_cast<int>(blob.size())).run();
  }

  void leaf_entry(std::int64_t rowid, std::int64_t leaf) { leaves_.emplace_back(rowid, leaf); }
  void parent(std::int64_t node, std::int64_t parent) { parent_.bind(1, node).bind(2, parent).run(); }

  /// Writes the entries' leaves, in rowid order: appended to the table's b-tree, not scattered.
  void finish(Connection& db, const std::string& rtree)
  {
    std::sort(leaves_.begin(), leaves_.end());
    BatchInsert rowid(db, fmt::format("INSERT OR ROLLBACK INTO \"{}_rowid\" (rowid, nodeno)", rtree), 2, leaves_.size());
    for (const auto& [entry, leaf] : leaves_)
    {
      rowid.bind(1, entry).bind(2, leaf);
      rowid.next();
    }
  }

  static constexpr std::size_t kCellBytes = 8 + 4 * 4;

private:
  std::size_t node_size_;
  Statement node_;
  Statement parent_;
  std::vector<std::pair<std::int64_t, std::int64_t>> leaves_;
};

} // namespace

void pack_rtree(Connection& db, std::string_view table, std::int64_t read_up_to, std::span<const RtreeEntry> more)
{
  const std::string rtree = fmt::format("rtree_{}_geom", table);
  // Every node is as long as the root: the module sized it when the table was made.
  const auto node_size = static_cast<std::size_t>(
    db.query_int(fmt::format("SELECT length(data) FROM \"{}_node\" WHERE nodeno = 1", rtree)).value_or(0));
  const std::size_t fanout = node_size < 4 ? 0 : (node_size - 4) / Writer::kCellBytes;
  if (fanout < 4)
  {
    throw StorageError(fmt::format("the R-tree index of {} has a root node of {} bytes, which is not an R-tree's", table,
      node_size));
  }

  std::vector<Cell> level;
  const auto add = [&level](std::int64_t fid, double min_x, double max_x, double min_y, double max_y) {
    Cell c;
    c.id = fid;
    c.box[0] = round_down(min_x);
    c.box[1] = round_up(max_x);
    c.box[2] = round_down(min_y);
    c.box[3] = round_up(max_y);
    level.push_back(c);
  };
  {
    // Each blob's envelope read here once (what the triggers' ST_MinX ... ST_MaxY and ST_IsEmpty
    // read): an empty geometry is not indexed, one that is no GeoPackage blob gets the bounds the
    // triggers would give it (their NULLs, which the module stores as 0).
    Statement rows = db.prepare(fmt::format("SELECT fid, geom FROM \"{}\" WHERE fid <= ? AND geom NOT NULL", table));
    rows.bind(1, read_up_to);
    level.reserve(more.size());
    while (rows.step())
    {
      int size = 0;
      const unsigned char* data = rows.column_blob(1, size);
      const auto e = read_envelope({data, static_cast<std::size_t>(size)});
      if (!e)
      {
        add(rows.column_int(0), 0, 0, 0, 0);
      }
      else if (!e->empty)
      {
        add(rows.column_int(0), e->min_x, e->max_x, e->min_y, e->max_y);
      }
    }
  }
  for (const RtreeEntry& entry : more)
  {
    add(entry.fid, entry.min_x, entry.max_x, entry.min_y, entry.max_y);
  }

  for (const char* shadow : {"node", "rowid", "parent"})
  {
    db.exec(fmt::format("DELETE FROM \"{}_{}\"", rtree, shadow), fmt::format("clearing the R-tree index of {}", table));
  }
  Writer out(db, rtree, node_size);

  // Leaves first, then each level of nodes over the one below, until one node holds the rest: the
  // root, node 1. The others are numbered from 2 in the order they are made.
  std::int64_t next = 2;
  unsigned depth = 0;
  while (level.size() > fanout)
  {
    tile(level, fanout);
    std::vector<Cell> above;
    above.reserve(level.size() / fanout + 1);
    for (std::size_t at = 0; at < level.size(); at += fanout)
    {
      const std::span<const Cell> cells(level.data() + at, std::min(fanout, level.size() - at));
      Cell up;
      up.id = next++;
      up.box[0] = up.box[2] = INFINITY;
      up.box[1] = up.box[3] = -INFINITY;
      for (const Cell& c : cells)
      {
        up.box[0] = std::min(up.box[0], c.box[0]);
        up.box[1] = std::max(up.box[1], c.box[1]);
        up.box[2] = std::min(up.box[2], c.box[2]);
        up.box[3] = std::max(up.box[3], c.box[3]);
        if (depth == 0)
        {
          out.leaf_entry(c.id, up.id);
        }
        else
        {
          out.parent(c.id, up.id);
        }
      }
      out.node(up.id, 0, cells);
      above.push_back(up);
    }
    level = std::move(above);
    ++depth;
  }
  for (const Cell& c : level)
  {
    if (depth == 0)
    {
      out.leaf_entry(c.id, 1);
    }
    else
    {
      out.parent(c.id, 1);
    }
  }
  out.node(1, depth, level);
  out.finish(db, rtree);
}

} // namespace tnav::storage::detail
