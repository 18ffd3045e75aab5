#include <tnav/core/grid.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>

#include <GeographicLib/MGRS.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <fmt/format.h>

namespace tnav
{

std::string GridReference::zone_name() const
{
  if (zone == 0)
  {
    return north ? "UPS N" : "UPS S";
  }
  return fmt::format("{}{}", zone, north ? 'N' : 'S');
}

GridReference grid_reference(const Geodetic& position)
{
  check_range(position.lat, -90, 90, true, "lat", "degrees in [-90, 90]");
  check_finite(position.lon, "lon", "finite degrees");
  GridReference ref;
  try
  {
    GeographicLib::UTMUPS::Forward(position.lat, position.lon, ref.zone, ref.north, ref.easting,
      ref.northing, ref.convergence, ref.scale);
    // 5 digits per axis: a 1 m square, the precision of a laser fix.
    GeographicLib::MGRS::Forward(ref.zone, ref.north, ref.easting, ref.northing, position.lat, 5, ref.mgrs);
  }
  catch (const GeographicLib::GeographicErr& e)
  {
    throw Error(fmt::format("no UTM/UPS grid reference for lat {}, lon {}: {}", position.lat,
      position.lon, e.what()));
  }
  return ref;
}

GridReference grid_reference(const Geodetic& position, int zone, bool north)
{
  check_range(position.lat, -90, 90, true, "lat", "degrees in [-90, 90]");
  check_finite(position.lon, "lon", "finite degrees");
  GridReference ref;
  try
  {
    bool point_north = true;
    GeographicLib::UTMUPS::Forward(position.lat, position.lon, ref.zone, point_north, ref.easting, ref.northing,
      ref.convergence, ref.scale, zone);
    ref.north = north;
    if (point_north != north)
    {
      int same_zone = 0;
      GeographicLib::UTMUPS::Transfer(ref.zone, point_north, ref.easting, ref.northing, ref.zone, north, ref.easting,
        ref.northing, same_zone);
    }
  }
  catch (const GeographicLib::GeographicErr& e)
  {
    throw Error(fmt::format("no grid reference in zone {}{} for lat {}, lon {}: {}", zone, north ? 'N' : 'S',
      position.lat, position.lon, e.what()));
  }
  ref.mgrs = grid_reference(position).mgrs; // an MGRS reference is always in the standard zone
  return ref;
}

std::string SessionGrid::zone_name() const
{
  GridReference g;
  g.zone = zone;
  g.north = north;
  return g.zone_name();
}

std::string SessionGrid::crs_code() const
{
  if (zone == 0)
  {
    return north ? "EPSG:5041+5773" : "EPSG:5042+5773";
  }
  return fmt::format("EPSG:{}+5773", (north ? 32600 : 32700) + zone);
}

SessionGrid session_grid(const Geodetic& origin)
{
  check_range(origin.lat, -90, 90, true, "lat", "degrees in [-90, 90]");
  check_finite(origin.lon, "lon", "finite degrees");
  SessionGrid g;
  g.zone = GeographicLib::UTMUPS::StandardZone(origin.lat, origin.lon);
  g.north = origin.lat >= 0;
  return g;
}

} // namespace tnav
