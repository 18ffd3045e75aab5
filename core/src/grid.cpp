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

} // namespace tnav
