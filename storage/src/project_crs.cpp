// The project's settings in app_meta: its coordinate reference system (with its
// gpkg_spatial_ref_sys row) and the rasters under its scenes.

#include "project_impl.hpp"
#include "schema.hpp"

#include <fmt/format.h>

namespace tnav::storage
{
namespace
{

using detail::Connection;
using detail::Statement;
using detail::Transaction;

constexpr std::int64_t kFirstOwnSrsId = 100000;

std::optional<std::string> meta(const Connection& db, std::string_view key)
{
  Statement s = db.prepare("SELECT value FROM app_meta WHERE key = ?");
  s.bind(1, key);
  if (!s.step())
  {
    return std::nullopt;
  }
  return s.column_text(0);
}

void set_meta(Connection& db, std::string_view key, const std::optional<std::string>& value)
{
  if (!value)
  {
    db.prepare("DELETE FROM app_meta WHERE key = ?").bind(1, key).run();
    return;
  }
  db.prepare("INSERT INTO app_meta (key, value) VALUES (?, ?) ON CONFLICT (key) DO UPDATE SET value = excluded.value")
    .bind(1, key)
    .bind(2, *value)
    .run();
}

bool srs_used(const Connection& db, std::int64_t srs_id)
{
  Statement s = db.prepare("SELECT (SELECT count(*) FROM gpkg_contents WHERE srs_id = ?1) + "
                           "(SELECT count(*) FROM gpkg_geometry_columns WHERE srs_id = ?1)");
  s.bind(1, srs_id);
  return s.step() && s.column_int(0) > 0;
}

bool srs_exists(const Connection& db, std::int64_t srs_id)
{
  Statement s = db.prepare("SELECT count(*) FROM gpkg_spatial_ref_sys WHERE srs_id = ?");
  s.bind(1, srs_id);
  return s.step() && s.column_int(0) > 0;
}

/// Writes the row of `crs` and returns its srs_id: its own code when that is free (or already
/// the same CRS's row, such as EPSG:4326's), else the first free id from kFirstOwnSrsId.
std::int64_t write_srs(Connection& db, const ProjectCrs& crs)
{
  if (crs.identifier)
  {
    const auto& [organization, code] = *crs.identifier;
    Statement same = db.prepare(
      "SELECT srs_id FROM gpkg_spatial_ref_sys WHERE upper(organization) = upper(?) AND organization_coordsys_id = ?");
    same.bind(1, organization).bind(2, code);
    if (same.step())
    {
      return same.column_int(0);
    }
    if (!srs_exists(db, code) && code > 0)
    {
      db.prepare("INSERT INTO gpkg_spatial_ref_sys (srs_name, srs_id, organization, organization_coordsys_id, "
                 "definition, description, definition_12_063) VALUES (?, ?, ?, ?, ?, ?, ?)")
        .bind(1, crs.name)
        .bind(2, static_cast<std::int64_t>(code))
        .bind(3, organization)
        .bind(4, code)
        .bind(5, crs.wkt1.empty() ? std::string("undefined") : crs.wkt1)
        .bind(6, fmt::format("tnav project CRS: {}", crs.code))
        .bind(7, crs.wkt2)
        .run();
      return code;
    }
  }
  const std::int64_t id =
    std::max(kFirstOwnSrsId, db.query_int("SELECT coalesce(max(srs_id), 0) + 1 FROM gpkg_spatial_ref_sys").value_or(0));
  db.prepare("INSERT INTO gpkg_spatial_ref_sys (srs_name, srs_id, organization, organization_coordsys_id, "
             "definition, description, definition_12_063) VALUES (?, ?, 'NONE', ?, ?, ?, ?)")
    .bind(1, crs.name)
    .bind(2, id)
    .bind(3, id)
    .bind(4, crs.wkt1.empty() ? std::string("undefined") : crs.wkt1)
    .bind(5, fmt::format("tnav project CRS: {}", crs.code))
    .bind(6, crs.wkt2)
    .run();
  return id;
}

} // namespace

namespace detail
{
/// Records `crs` in a file being written (Project::create, Project::set_crs): inside the caller's
/// transaction.
void write_project_crs(Connection& db, const std::optional<ProjectCrs>& crs)
{
  if (const std::optional<std::string> old = meta(db, "crs_srs_id"))
  {
    const std::int64_t id = std::stoll(*old);
    Statement mine = db.prepare("SELECT count(*) FROM gpkg_spatial_ref_sys WHERE srs_id = ? AND description LIKE "
                                "'tnav project CRS: %'");
    mine.bind(1, id);
    if (mine.step() && mine.column_int(0) > 0 && !srs_used(db, id))
    {
      db.prepare("DELETE FROM gpkg_spatial_ref_sys WHERE srs_id = ?").bind(1, id).run();
    }
  }
  if (!crs)
  {
    set_meta(db, "crs", std::nullopt);
    set_meta(db, "crs_srs_id", std::nullopt);
  }
  else
  {
    const std::int64_t id = write_srs(db, *crs);
    set_meta(db, "crs", crs->code);
    set_meta(db, "crs_srs_id", std::to_string(id));
  }
  touch_contents(db, "app_meta");
}
} // namespace detail

std::optional<ProjectCrs> Project::crs() const
{
  const Connection& db = impl_->db;
  const std::optional<std::string> code = meta(db, "crs");
  if (!code)
  {
    return std::nullopt;
  }
  ProjectCrs out;
  out.code = *code;
  if (const std::optional<std::string> id = meta(db, "crs_srs_id"))
  {
    out.srs_id = std::stoll(*id);
    Statement s = db.prepare("SELECT srs_name, organization, organization_coordsys_id, definition, definition_12_063 "
                             "FROM gpkg_spatial_ref_sys WHERE srs_id = ?");
    s.bind(1, out.srs_id);
    if (s.step())
    {
      out.name = s.column_text(0);
      if (s.column_text(1) != "NONE")
      {
        out.identifier = std::pair<std::string, int>(s.column_text(1), static_cast<int>(s.column_int(2)));
      }
      out.wkt1 = s.column_text(3);
      out.wkt2 = s.column_text(4);
    }
  }
  return out;
}

void Project::set_crs(const std::optional<ProjectCrs>& crs)
{
  Impl& p = *impl_;
  p.check_writable();
  Transaction tx(p.db);
  detail::write_project_crs(p.db, crs);
  tx.commit();
}

ProjectGround Project::ground() const
{
  const Connection& db = impl_->db;
  return {meta(db, "terrain").value_or(""), meta(db, "imagery").value_or(""), meta(db, "terrain_heights").value_or("")};
}

void Project::set_ground(const ProjectGround& ground)
{
  Impl& p = *impl_;
  p.check_writable();
  Transaction tx(p.db);
  const auto value = [](const std::string& v) { return v.empty() ? std::nullopt : std::optional<std::string>(v); };
  set_meta(p.db, "terrain", value(ground.terrain));
  set_meta(p.db, "imagery", value(ground.imagery));
  set_meta(p.db, "terrain_heights", value(ground.terrain_heights));
  detail::touch_contents(p.db, "app_meta");
  tx.commit();
}

} // namespace tnav::storage
