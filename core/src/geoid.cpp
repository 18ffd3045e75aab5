// The geoid model (tnav/core/geoid.hpp) through PROJ's vertical grid shift: `+proj=vgridshift`
// with a multiplier of 1 maps a height of 0 above the ellipsoid to +N, the grid's value at that
// point, interpolated bilinearly (docs/developer-guide.md, "The geoid").

#include <tnav/core/error.hpp>
#include <tnav/core/geoid.hpp>

#include <fmt/format.h>
#include <proj.h>

#include <cmath>
#include <mutex>

namespace tnav
{

struct Geoid::Impl
{
  std::string grid;
  PJ_CONTEXT* context = nullptr;
  PJ* shift = nullptr;
  mutable std::mutex mutex; ///< one PJ is not safe to use from two threads at once

  ~Impl()
  {
    if (shift != nullptr)
    {
      proj_destroy(shift);
    }
    if (context != nullptr)
    {
      proj_context_destroy(context);
    }
  }
};

Geoid::Geoid(const std::string& grid) : impl_(std::make_unique<Impl>())
{
  impl_->grid = grid;
  impl_->context = proj_context_create();
  if (impl_->context == nullptr)
  {
    throw Error("geoid: cannot create a PROJ context");
  }
  // Never fetch grids from the network (a failed fetch gives infinities), and keep PROJ's own
  // messages off stderr: the error below says what is missing.
  proj_context_set_enable_network(impl_->context, 0);
  proj_log_level(impl_->context, PJ_LOG_NONE);
  impl_->shift = proj_create(impl_->context, fmt::format("+proj=vgridshift +grids={} +multiplier=1", grid).c_str());
  if (impl_->shift == nullptr)
  {
    const int e = proj_context_errno(impl_->context);
    const char* search = proj_info().searchpath;
    throw Error(fmt::format("geoid grid {}: {} (looked for by PROJ in {}; on Debian it is in the proj-data package, "
                            "or set PROJ_DATA to the folder that holds it)",
      grid, proj_context_errno_string(impl_->context, e), search != nullptr ? search : "PROJ's search path"));
  }
}

Geoid::~Geoid() = default;

const Geoid& Geoid::egm96()
{
  static const Geoid model("egm96_15.gtx");
  return model;
}

double Geoid::separation(double lat, double lon) const
{
  if (!std::isfinite(lat) || !std::isfinite(lon) || std::abs(lat) > 90)
  {
    throw Error(fmt::format("geoid {}: no separation at latitude {}, longitude {} (expected degrees, latitude in "
                            "[-90, 90])",
      name(), lat, lon));
  }
  const double wrapped = std::remainder(lon, 360.0);
  PJ_COORD in = proj_coord(proj_torad(wrapped), proj_torad(lat), 0, 0);
  PJ_COORD out{};
  {
    const std::lock_guard lock(impl_->mutex);
    out = proj_trans(impl_->shift, PJ_FWD, in);
  }
  const double n = out.xyz.z;
  if (!std::isfinite(n) || std::abs(n) > 200)
  {
    throw Error(fmt::format("geoid {}: no separation at latitude {}, longitude {} (the grid gave {})", name(), lat, lon, n));
  }
  return n;
}

std::string Geoid::name() const
{
  return impl_->grid == "egm96_15.gtx" ? std::string("EGM96 (egm96_15.gtx)") : impl_->grid;
}

} // namespace tnav
