// A coordinate reference system through PROJ (tnav/core/crs.hpp; docs/developer-guide.md,
// "Coordinate reference systems"). One PJ_CONTEXT per Crs, network off, PROJ's log silenced; the
// transformation from EPSG:4979 is PROJ's own choice (proj_create_crs_to_crs_from_pj), checked
// once against a second one that refuses ballpark operations.

#include <tnav/core/crs.hpp>
#include <tnav/core/error.hpp>

#include <fmt/format.h>
#include <proj.h>

#include <cmath>
#include <charconv>
#include <mutex>

namespace tnav
{
namespace
{

std::string text_or(const char* s, const char* fallback = "")
{
  return s != nullptr ? std::string(s) : std::string(fallback);
}

// Owns a PJ*.
struct Pj
{
  PJ* p = nullptr;
  Pj() = default;
  explicit Pj(PJ* q) : p(q) {}
  Pj(const Pj&) = delete;
  Pj& operator=(const Pj&) = delete;
  Pj(Pj&& o) noexcept : p(o.p) { o.p = nullptr; }
  Pj& operator=(Pj&& o) noexcept
  {
    std::swap(p, o.p);
    return *this;
  }
  ~Pj()
  {
    if (p != nullptr)
    {
      proj_destroy(p);
    }
  }
  explicit operator bool() const { return p != nullptr; }
};

bool is_crs_type(PJ_TYPE t)
{
  switch (t)
  {
  case PJ_TYPE_CRS:
  case PJ_TYPE_GEODETIC_CRS:
  case PJ_TYPE_GEOCENTRIC_CRS:
  case PJ_TYPE_GEOGRAPHIC_CRS:
  case PJ_TYPE_GEOGRAPHIC_2D_CRS:
  case PJ_TYPE_GEOGRAPHIC_3D_CRS:
  case PJ_TYPE_VERTICAL_CRS:
  case PJ_TYPE_PROJECTED_CRS:
  case PJ_TYPE_COMPOUND_CRS:
  case PJ_TYPE_TEMPORAL_CRS:
  case PJ_TYPE_ENGINEERING_CRS:
  case PJ_TYPE_BOUND_CRS:
  case PJ_TYPE_OTHER_CRS:
    return true;
  default:
    return false;
  }
}

bool in_longitude_range(double lon, double west, double east, double margin)
{
  // Distances on the circle: inside [west, east] (east < west across the antimeridian), widened.
  const auto wrap = [](double a) { return a - 360.0 * std::floor(a / 360.0); }; // [0, 360)
  const double width = wrap(east - west) == 0 && east != west ? 360.0 : wrap(east - west);
  if (width + 2 * margin >= 360.0)
  {
    return true;
  }
  return wrap(lon - (west - margin)) <= width + 2 * margin;
}

} // namespace

struct Crs::Impl
{
  std::string code;
  std::string name;
  std::vector<CrsAxis> axes;
  std::string vertical_datum;
  std::optional<CrsArea> area;
  std::string operation;
  std::optional<double> accuracy;
  bool exact = true;
  std::string warning;
  PJ_TYPE type = PJ_TYPE_UNKNOWN;

  PJ_CONTEXT* context = nullptr;
  Pj crs;
  Pj transform; ///< EPSG:4979 -> crs, PROJ's choice per point
  mutable std::mutex mutex; ///< one PJ is not safe to use from two threads at once

  ~Impl()
  {
    crs = Pj();
    transform = Pj();
    if (context != nullptr)
    {
      proj_context_destroy(context);
    }
  }

  [[nodiscard]] std::string proj_message() const
  {
    const int e = proj_context_errno(context);
    return e != 0 ? text_or(proj_context_errno_string(context, e), "unknown error") : std::string();
  }

  void read_axes(PJ* c)
  {
    Pj cs(proj_crs_get_coordinate_system(context, c));
    if (!cs)
    {
      return;
    }
    const int n = proj_cs_get_axis_count(context, cs.p);
    for (int i = 0; i < n; ++i)
    {
      const char* axis_name = nullptr;
      const char* abbreviation = nullptr;
      const char* direction = nullptr;
      const char* unit = nullptr;
      if (proj_cs_get_axis_info(
            context, cs.p, i, &axis_name, &abbreviation, &direction, nullptr, &unit, nullptr, nullptr) != 0)
      {
        axes.push_back({text_or(axis_name), text_or(abbreviation), text_or(direction), text_or(unit)});
      }
    }
  }

  // Axes and vertical datum of one component (horizontal or vertical) or of the whole CRS.
  void describe(PJ* c)
  {
    const PJ_TYPE t = proj_get_type(c);
    if (t == PJ_TYPE_COMPOUND_CRS)
    {
      for (int i = 0; i < 2; ++i)
      {
        Pj sub(proj_crs_get_sub_crs(context, c, i));
        if (sub)
        {
          describe(sub.p);
        }
      }
      return;
    }
    if (t == PJ_TYPE_BOUND_CRS)
    {
      Pj source(proj_get_source_crs(context, c));
      if (source)
      {
        describe(source.p);
      }
      return;
    }
    read_axes(c);
    if (t == PJ_TYPE_VERTICAL_CRS)
    {
      Pj datum(proj_crs_get_datum(context, c));
      if (!datum)
      {
        datum = Pj(proj_crs_get_datum_ensemble(context, c));
      }
      vertical_datum = datum ? text_or(proj_get_name(datum.p), "unnamed vertical datum") : "unnamed vertical datum";
    }
    else if (t == PJ_TYPE_GEOGRAPHIC_3D_CRS || t == PJ_TYPE_GEOCENTRIC_CRS ||
             (t == PJ_TYPE_PROJECTED_CRS && proj_cs_get_axis_count(context, Pj(proj_crs_get_coordinate_system(context, c)).p) == 3))
    {
      vertical_datum = "ellipsoidal";
    }
  }

  // The area of use of the CRS, or the intersection of its components' (a compound CRS made by
  // PROJ from two codes has none of its own).
  std::optional<CrsArea> area_of(PJ* c) const
  {
    double w = 0;
    double s = 0;
    double e = 0;
    double n = 0;
    const char* area_name = nullptr;
    if (proj_get_area_of_use(context, c, &w, &s, &e, &n, &area_name) != 0 && w > -1000)
    {
      return CrsArea{text_or(area_name, "unnamed area"), w, s, e, n};
    }
    const PJ_TYPE t = proj_get_type(c);
    if (t == PJ_TYPE_BOUND_CRS)
    {
      Pj source(proj_get_source_crs(context, c));
      return source ? area_of(source.p) : std::nullopt;
    }
    if (t != PJ_TYPE_COMPOUND_CRS)
    {
      return std::nullopt;
    }
    std::optional<CrsArea> out;
    for (int i = 0; i < 2; ++i)
    {
      Pj sub(proj_crs_get_sub_crs(context, c, i));
      const std::optional<CrsArea> a = sub ? area_of(sub.p) : std::nullopt;
      if (!a)
      {
        continue;
      }
      if (!out)
      {
        out = a;
        continue;
      }
      // The horizontal part's box, narrowed by the vertical part's latitudes (the boxes of
      // vertical datums are mostly the world or a country that contains the horizontal one's).
      out->south = std::max(out->south, a->south);
      out->north = std::min(out->north, a->north);
      if (a->east - a->west < 359 && out->east - out->west >= 359)
      {
        out->west = a->west;
        out->east = a->east;
      }
      if (a->east - a->west < 359 || a->north - a->south < 179)
      {
        out->name += " and " + a->name;
      }
    }
    return out;
  }

  // The grids the best candidate operation needs and does not find, with its name and accuracy.
  std::string missing_grids(PJ* source) const
  {
    PJ_OPERATION_FACTORY_CONTEXT* factory = proj_create_operation_factory_context(context, nullptr);
    if (factory == nullptr)
    {
      return {};
    }
    proj_operation_factory_context_set_grid_availability_use(
      context, factory, PROJ_GRID_AVAILABILITY_USED_FOR_SORTING);
    proj_operation_factory_context_set_spatial_criterion(
      context, factory, PROJ_SPATIAL_CRITERION_PARTIAL_INTERSECTION);
    std::string out;
    PJ_OBJ_LIST* ops = proj_create_operations(context, source, crs.p, factory);
    if (ops != nullptr)
    {
      const int count = proj_list_get_count(ops);
      for (int i = 0; i < count && out.empty(); ++i)
      {
        Pj op(proj_list_get(context, ops, i));
        if (!op || proj_coordoperation_is_instantiable(context, op.p) != 0)
        {
          continue;
        }
        std::string grids;
        const int n = proj_coordoperation_get_grid_used_count(context, op.p);
        for (int g = 0; g < n; ++g)
        {
          const char* short_name = nullptr;
          int available = 1;
          if (proj_coordoperation_get_grid_used(context, op.p, g, &short_name, nullptr, nullptr, nullptr, nullptr,
                nullptr, &available) != 0 &&
              available == 0)
          {
            grids += (grids.empty() ? "" : ", ") + text_or(short_name, "?");
          }
        }
        if (!grids.empty())
        {
          const double acc = proj_coordoperation_get_accuracy(context, op.p);
          out = fmt::format("the best transformation, '{}'{}, needs the grid(s) {}, which are not installed",
            text_or(proj_get_name(op.p)), acc > 0 ? fmt::format(" (accuracy {} m)", acc) : std::string(), grids);
        }
      }
      proj_list_destroy(ops);
    }
    proj_operation_factory_context_destroy(factory);
    return out;
  }
};

Crs::Crs(const std::string& definition, bool strict) : impl_(std::make_unique<Impl>())
{
  Impl& m = *impl_;
  m.code = definition;
  m.context = proj_context_create();
  if (m.context == nullptr)
  {
    throw Error("crs: cannot create a PROJ context");
  }
  proj_context_set_enable_network(m.context, 0);
  proj_log_level(m.context, PJ_LOG_NONE);
  if (definition.empty())
  {
    throw Error("crs: an empty definition (expected a code such as EPSG:32652+5773, WKT or PROJJSON)");
  }
  // PROJ also looks a bare word up as an object name ("foo" finds Amersfoort): only the forms of a
  // definition are taken. A +proj= string is a CRS with +type=crs, which is added when missing.
  const bool proj_string = definition.starts_with("+") || definition.starts_with("proj=");
  const bool form = proj_string || definition.find(':') != std::string::npos || definition.find('[') != std::string::npos ||
                    definition.starts_with("{");
  const std::string text = proj_string && definition.find("type=crs") == std::string::npos
                             ? definition + " +type=crs"
                             : definition;
  m.crs = Pj(form ? proj_create(m.context, text.c_str()) : nullptr);
  if (!m.crs)
  {
    std::string why = form ? m.proj_message() : std::string("not a code, WKT, PROJJSON or +proj= string");
    why = why.starts_with("Unknown error") ? std::string() : why;
    throw Error(fmt::format("crs '{}': PROJ does not know it{} (expected a code such as EPSG:32652+5773, a WKT or "
                            "PROJJSON definition, or a +proj= string)",
      definition, why.empty() ? "" : ": " + why));
  }
  m.type = proj_get_type(m.crs.p);
  if (!is_crs_type(m.type))
  {
    throw Error(fmt::format("crs '{}': PROJ reads it as an operation or datum, not a coordinate reference system "
                            "(expected a code such as EPSG:32652+5773)",
      definition));
  }
  m.name = text_or(proj_get_name(m.crs.p), definition.c_str());
  m.describe(m.crs.p);
  m.area = m.area_of(m.crs.p);

  Pj wgs84(proj_create(m.context, "EPSG:4979"));
  if (!wgs84)
  {
    throw Error(fmt::format("crs '{}': PROJ cannot find EPSG:4979 ({}); its database proj.db is in Debian's "
                            "libproj25 package",
      definition, m.proj_message()));
  }
  m.transform = Pj(proj_create_crs_to_crs_from_pj(m.context, wgs84.p, m.crs.p, nullptr, nullptr));
  if (!m.transform)
  {
    throw Error(fmt::format("crs '{}' ({}): PROJ has no transformation from WGS 84 (EPSG:4979) to it{}", definition,
      m.name, m.proj_message().empty() ? "" : ": " + m.proj_message()));
  }
  // Exact when PROJ finds one without ballpark operations (PROJ falls back to one silently when
  // a grid is missing: a ballpark vertical part leaves heights as they are).
  const char* no_ballpark[] = {"ALLOW_BALLPARK=NO", nullptr};
  Pj exact_transform(proj_create_crs_to_crs_from_pj(m.context, wgs84.p, m.crs.p, nullptr, no_ballpark));
  m.exact = static_cast<bool>(exact_transform);

  // The operation used at the centre of the area of use: its name and stated accuracy.
  {
    const double lat = m.area ? (m.area->south + m.area->north) / 2 : 0;
    double lon = 0;
    if (m.area)
    {
      const double width = m.area->east >= m.area->west ? m.area->east - m.area->west
                                                        : m.area->east + 360 - m.area->west;
      lon = std::remainder(m.area->west + width / 2, 360.0);
    }
    PJ_COORD c = proj_coord(lat, lon, 0, 0);
    (void)proj_trans(m.transform.p, PJ_FWD, c);
    Pj used(proj_trans_get_last_used_operation(m.transform.p));
    const PJ* op = used ? used.p : m.transform.p;
    m.operation = text_or(proj_get_name(op));
    const double acc = proj_coordoperation_get_accuracy(m.context, op);
    if (acc >= 0)
    {
      m.accuracy = acc;
    }
    if (proj_coordoperation_has_ballpark_transformation(m.context, op) != 0)
    {
      m.exact = false;
    }
  }
  if (!m.exact)
  {
    const std::string grids = m.missing_grids(wgs84.p);
    m.warning = fmt::format("crs {} ({}): PROJ has no accurate transformation from WGS 84 (EPSG:4979) to it{}; it "
                            "uses '{}', a ballpark transformation of unknown accuracy (PROJ states {}), which may "
                            "be off by many metres{}",
      definition, m.name, grids.empty() ? std::string() : ": " + grids, m.operation,
      m.accuracy ? fmt::format("{} m", *m.accuracy) : std::string("none"),
      m.vertical_datum.empty() || m.vertical_datum == "ellipsoidal"
        ? std::string()
        : fmt::format(" and may leave heights above the ellipsoid as heights above {}", m.vertical_datum));
    if (strict)
    {
      throw Error(m.warning + " (refused under --strict-crs)");
    }
  }
}

Crs::~Crs() = default;
Crs::Crs(Crs&&) noexcept = default;
Crs& Crs::operator=(Crs&&) noexcept = default;

const std::string& Crs::code() const { return impl_->code; }
const std::string& Crs::name() const { return impl_->name; }
const std::vector<CrsAxis>& Crs::axes() const { return impl_->axes; }
const std::string& Crs::vertical_datum() const { return impl_->vertical_datum; }
bool Crs::has_vertical() const { return !impl_->vertical_datum.empty(); }
const std::optional<CrsArea>& Crs::area() const { return impl_->area; }
const std::string& Crs::operation() const { return impl_->operation; }
std::optional<double> Crs::accuracy() const { return impl_->accuracy; }
bool Crs::exact() const { return impl_->exact; }
const std::string& Crs::warning() const { return impl_->warning; }

std::string Crs::label() const
{
  return impl_->name == impl_->code ? impl_->code : fmt::format("{} ({})", impl_->name, impl_->code);
}

std::string Crs::wkt(bool wkt2) const
{
  const std::lock_guard lock(impl_->mutex);
  const char* const options[] = {"MULTILINE=NO", nullptr};
  const char* text = proj_as_wkt(impl_->context, impl_->crs.p, wkt2 ? PJ_WKT2_2019 : PJ_WKT1_GDAL, options);
  return text == nullptr ? std::string() : std::string(text);
}

std::optional<std::pair<std::string, int>> Crs::identifier() const
{
  const std::lock_guard lock(impl_->mutex);
  const char* authority = proj_get_id_auth_name(impl_->crs.p, 0);
  const char* code = proj_get_id_code(impl_->crs.p, 0);
  if (authority == nullptr || code == nullptr)
  {
    return std::nullopt;
  }
  int value = 0;
  const std::string_view c(code);
  const auto [end, ec] = std::from_chars(c.data(), c.data() + c.size(), value);
  if (ec != std::errc{} || end != c.data() + c.size())
  {
    return std::nullopt;
  }
  return std::pair<std::string, int>(authority, value);
}

std::string Crs::axis_order() const
{
  std::string out;
  for (const CrsAxis& a : impl_->axes)
  {
    out += fmt::format("{}{} ({}, {})", out.empty() ? "" : ", ", a.abbreviation, a.name, a.unit);
  }
  if (impl_->axes.size() == 2)
  {
    out += ", then the ellipsoidal height h (metre)";
  }
  return out;
}

std::string Crs::z_meaning() const
{
  const std::string unit = impl_->axes.size() == 3 ? impl_->axes[2].unit : std::string("metre");
  if (impl_->vertical_datum.empty())
  {
    return "the ellipsoidal height h (metre; the CRS has no vertical part)";
  }
  if (impl_->type == PJ_TYPE_GEOCENTRIC_CRS)
  {
    return fmt::format("the geocentric Z ({})", unit);
  }
  if (impl_->vertical_datum == "ellipsoidal")
  {
    return fmt::format("the ellipsoidal height ({})", unit);
  }
  return fmt::format("the height above {} ({})", impl_->vertical_datum, unit);
}

std::string Crs::outside_area(double lat, double lon) const
{
  if (!impl_->area)
  {
    return {};
  }
  const CrsArea& a = *impl_->area;
  const double m = kAreaMarginDeg;
  if (lat >= a.south - m && lat <= a.north + m && in_longitude_range(lon, a.west, a.east, m))
  {
    return {};
  }
  return fmt::format("latitude {:.6f}, longitude {:.6f} is outside the area of use of {}: {} (latitudes {} to {}, "
                     "longitudes {} to {}, degrees)",
    lat, lon, label(), a.name, a.south, a.north, a.west, a.east);
}

Vector3 Crs::from_wgs84(const Geodetic& g) const
{
  if (!std::isfinite(g.lat) || !std::isfinite(g.lon) || !std::isfinite(g.h) || std::abs(g.lat) > 90)
  {
    throw Error(fmt::format("crs {}: no coordinates for latitude {}, longitude {}, height {} (expected degrees, "
                            "latitude in [-90, 90], metres)",
      label(), g.lat, g.lon, g.h));
  }
  const double lon = std::remainder(g.lon, 360.0);
  if (const std::string why = outside_area(g.lat, lon); !why.empty())
  {
    throw Error("crs: " + why);
  }
  PJ_COORD out{};
  {
    const std::lock_guard lock(impl_->mutex);
    proj_errno_reset(impl_->transform.p);
    out = proj_trans(impl_->transform.p, PJ_FWD, proj_coord(g.lat, lon, g.h, 0));
  }
  if (!std::isfinite(out.xyz.x) || !std::isfinite(out.xyz.y) || !std::isfinite(out.xyz.z) || out.xyz.x == HUGE_VAL)
  {
    throw Error(fmt::format("crs {}: PROJ cannot transform latitude {}, longitude {}, height {} into it", label(),
      g.lat, g.lon, g.h));
  }
  return {out.xyz.x, out.xyz.y, out.xyz.z};
}

Geodetic Crs::to_wgs84(const Vector3& xyz) const
{
  if (!xyz.allFinite())
  {
    throw Error(fmt::format("crs {}: coordinates {}, {}, {} are not all numbers (expected {})", label(), xyz.x(),
      xyz.y(), xyz.z(), axis_order()));
  }
  PJ_COORD out{};
  {
    const std::lock_guard lock(impl_->mutex);
    proj_errno_reset(impl_->transform.p);
    out = proj_trans(impl_->transform.p, PJ_INV, proj_coord(xyz.x(), xyz.y(), xyz.z(), 0));
  }
  if (!std::isfinite(out.xyz.x) || !std::isfinite(out.xyz.y) || !std::isfinite(out.xyz.z) || std::abs(out.xyz.x) > 90)
  {
    throw Error(fmt::format("crs {}: PROJ cannot transform {}, {}, {} out of it (expected {})", label(), xyz.x(),
      xyz.y(), xyz.z(), axis_order()));
  }
  const Geodetic g{out.xyz.x, std::remainder(out.xyz.y, 360.0), out.xyz.z};
  if (const std::string why = outside_area(g.lat, g.lon); !why.empty())
  {
    throw Error(fmt::format("crs: {}, {}, {} (read as {}): {} (are the coordinates in the CRS's axis order?)", xyz.x(),
      xyz.y(), xyz.z(), axis_order(), why));
  }
  return g;
}

} // namespace tnav
