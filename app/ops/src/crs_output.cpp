#include <tnav/ops/crs_output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/grid.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/core/parse.hpp>
#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

namespace tnav::ops
{

void add_crs_options(CLI::App& cmd, CrsOptions& o)
{
  cmd.add_option("--crs", o.crs,
       "Also give positions in this coordinate reference system (any PROJ string: EPSG:32652+5773, WKT, PROJJSON), "
       "in its own axis order and units, and heights above the geoid")
    ->type_name("CODE")
    ->check(CLI::Validator(
      [](std::string& v) {
        return v.empty() ? std::string("an empty CRS (expected a code such as EPSG:32652+5773, WKT or PROJJSON)")
                         : std::string();
      },
      ""));
  cmd.add_option("--geoid", o.geoid,
       "The geoid for heights above it: a PROJ geoid grid by name or path (default EGM96, egm96_15.gtx)")
    ->type_name("GRID");
  cmd.add_flag("--strict-crs", o.strict,
    "Refuse a CRS that PROJ can reach from WGS84 only by an inexact (ballpark) transformation, instead of warning");
}

void add_references_crs_options(CLI::App& cmd, std::string& crs, bool& strict)
{
  cmd.add_option("--references-crs", crs,
       "The CRS of the --references file (any PROJ string: EPSG:32652+5773); its columns are then name, x, y, z "
       "[, sigma] in the CRS's own axis order and units")
    ->type_name("CODE");
  cmd.add_flag("--strict-crs", strict,
    "Refuse a CRS that PROJ can reach from WGS84 only by an inexact (ballpark) transformation, instead of warning");
}

Crs input_crs(const std::string& code, bool strict, std::string_view option)
{
  std::optional<Crs> c;
  try
  {
    c.emplace(code, strict);
  }
  catch (const Error& e)
  {
    throw UsageError(fmt::format("{}: {}", option, e.what()));
  }
  if (!c->warning().empty())
  {
    std::cerr << "tnav: warning: " << c->warning() << '\n';
  }
  return std::move(*c);
}

Geodetic parse_crs_point(std::string_view text, const Crs& crs, std::string_view field)
{
  const std::string axes = fmt::format("x,y,z in {}: {}", crs.label(), crs.axis_order());
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;)
  {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos)
    {
      break;
    }
    start = comma + 1;
  }
  if (parts.size() != 3)
  {
    throw ParseError(fmt::format("{}: {} has {} values (expected {})", field, quoted_value(text), parts.size(), axes));
  }
  Vector3 xyz;
  for (std::size_t i = 0; i < 3; ++i)
  {
    try
    {
      xyz[static_cast<Eigen::Index>(i)] = parse_number(trim(parts[i]), field); // in the CRS's own units
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{} ({})", e.what(), axes));
    }
  }
  try
  {
    return crs.to_wgs84(xyz);
  }
  catch (const Error& e)
  {
    throw ParseError(fmt::format("{}: {}", field, e.what()));
  }
}

std::vector<ReferencePoint> read_references(const std::string& file, const std::string& crs, bool strict)
{
  if (crs.empty())
  {
    return read_references_csv(std::filesystem::path(file));
  }
  return read_references_csv(std::filesystem::path(file), input_crs(crs, strict, "--references-crs"));
}

storage::ProjectCrs project_crs_record(const std::string& code, bool strict, std::string_view option)
{
  const std::optional<Crs> c(input_crs(code, strict, option));
  storage::ProjectCrs r;
  r.code = c->code();
  r.name = c->name();
  r.wkt1 = c->wkt(false);
  r.wkt2 = c->wkt(true);
  r.identifier = c->identifier();
  return r;
}

CrsOptions with_project_crs(CrsOptions options, const storage::Project& project)
{
  if (options.crs.empty())
  {
    if (const std::optional<storage::ProjectCrs> crs = project.crs())
    {
      options.crs = crs->code;
      options.source = "project";
    }
  }
  return options;
}

CrsOptions with_session_crs(CrsOptions options, const storage::Project& project, const storage::SessionInfo& session)
{
  if (!options.crs.empty())
  {
    return options;
  }
  if (const std::optional<storage::ProjectCrs> crs = project.crs())
  {
    options.crs = crs->code;
    options.source = "project";
    return options;
  }
  options.crs = session_grid(session.origin).crs_code();
  options.source = "session origin";
  return options;
}

CrsOutput::CrsOutput(const CrsOptions& o) : source_(o.source)
{
  if (!o.crs.empty())
  {
    try
    {
      crs_.emplace(o.crs, o.strict);
    }
    catch (const Error& e)
    {
      throw UsageError(fmt::format("{}: {}", o.source == "option" ? "--crs" : "the project's CRS", e.what()));
    }
    if (!crs_->warning().empty())
    {
      std::cerr << "tnav: warning: " << crs_->warning() << '\n';
    }
  }
  if (!o.geoid.empty())
  {
    try
    {
      own_geoid_ = std::make_unique<Geoid>(o.geoid);
    }
    catch (const Error& e)
    {
      throw UsageError(fmt::format("--geoid: {}", e.what()));
    }
    geoid_ = own_geoid_.get();
  }
  else
  {
    geoid_ = &Geoid::egm96();
  }
}

nlohmann::ordered_json CrsOutput::crs_json(const Geodetic& g) const
{
  const Vector3 xyz = crs_->from_wgs84(g);
  auto axes = nlohmann::ordered_json::array();
  for (const CrsAxis& a : crs_->axes())
  {
    axes.push_back(a.abbreviation);
  }
  if (crs_->axes().size() == 2)
  {
    axes.push_back("h");
  }
  return {{"code", crs_->code()}, {"name", crs_->name()}, {"x", xyz.x()}, {"y", xyz.y()}, {"z", xyz.z()},
    {"axes", axes}, {"source", source_}, {"exact", crs_->exact()},
    {"accuracy", crs_->accuracy() ? nlohmann::ordered_json(*crs_->accuracy()) : nullptr}};
}

nlohmann::ordered_json CrsOutput::geoid_json(const Geodetic& g) const
{
  const double n = geoid_->separation(g.lat, g.lon);
  return {{"model", geoid_->name()}, {"separation", n}, {"height", g.h - n}};
}

void CrsOutput::add_json(nlohmann::ordered_json& j, const Geodetic& g) const
{
  if (crs_)
  {
    j["crs"] = crs_json(g);
  }
  if (active())
  {
    j["geoid"] = geoid_json(g);
  }
}

void CrsOutput::add_json(nlohmann::ordered_json& j, const Geodetic& from, const Geodetic& to) const
{
  if (crs_)
  {
    nlohmann::ordered_json c = crs_json(to);
    const nlohmann::ordered_json f = crs_json(from);
    c["from"] = {{"x", f["x"]}, {"y", f["y"]}, {"z", f["z"]}};
    c["to"] = {{"x", c["x"]}, {"y", c["y"]}, {"z", c["z"]}};
    j["crs"] = c;
  }
  if (active())
  {
    nlohmann::ordered_json gj = geoid_json(to);
    const nlohmann::ordered_json f = geoid_json(from);
    gj["from"] = {{"separation", f["separation"]}, {"height", f["height"]}};
    gj["to"] = {{"separation", gj["separation"]}, {"height", gj["height"]}};
    gj["height_difference"] = gj["height"].get<double>() - f["height"].get<double>();
    j["geoid"] = gj;
  }
}

std::string CrsOutput::crs_line() const
{
  if (!crs_)
  {
    return {};
  }
  const std::string why = source_ == "project"          ? ", the project's CRS"
                          : source_ == "session origin" ? ", the UTM zone of the session's origin, for the whole session"
                                                        : "";
  return fmt::format("coordinates in {}{}: {}", crs_->label(), why, crs_->axis_order());
}

std::string CrsOutput::coordinates_text(const Vector3& xyz) const
{
  const std::vector<CrsAxis>& axes = crs_->axes();
  std::string out;
  for (std::size_t i = 0; i < 3; ++i)
  {
    const std::string unit = i < axes.size() ? axes[i].unit : std::string("metre");
    const bool angle = unit.find("degree") != std::string::npos;
    out += fmt::format("{}{:.{}f}", i == 0 ? "" : " ", xyz[static_cast<Eigen::Index>(i)], angle ? 10 : 4);
  }
  // The units, once when they are all alike.
  std::string units;
  for (std::size_t i = 0; i < 3; ++i)
  {
    const std::string unit = i < axes.size() ? axes[i].unit : std::string("metre");
    units += (i == 0 ? "" : ", ") + unit;
  }
  const std::string first = axes.empty() ? std::string("metre") : axes[0].unit;
  const bool same = units == first + ", " + first + ", " + first;
  return out + " (" + (same ? first : units) + ")";
}

void CrsOutput::add_rows(Table& table, const Geodetic& g, const std::string& prefix) const
{
  if (crs_)
  {
    std::string names;
    for (const CrsAxis& a : crs_->axes())
    {
      names += (names.empty() ? "" : " ") + a.abbreviation;
    }
    if (crs_->axes().size() == 2)
    {
      names += " h";
    }
    table.row(prefix + "CRS", crs_->label() + (source_ == "session origin" ? " (the zone of the session's origin)"
                                               : source_ == "project"        ? " (the project's)"
                                                                             : ""));
    table.row(prefix + names, coordinates_text(crs_->from_wgs84(g)));
  }
  if (active())
  {
    const double n = geoid_->separation(g.lat, g.lon);
    table.row(prefix + "above geoid H", fmt::format("{:.6f} m ({}, N = {:.3f} m, H = h - N)", g.h - n, geoid_->name(), n));
  }
}

} // namespace tnav::ops
