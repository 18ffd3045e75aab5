#include <tnav/core/terrain.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace tnav
{

double HeightGrid::height_at(double east, double north) const
{
  if (columns < 2 || rows < 2 || up.size() != static_cast<std::size_t>(columns) * static_cast<std::size_t>(rows))
  {
    return std::nan("");
  }
  const double u = (east - west) / dx;
  const double v = (north - south) / dy;
  if (!(u >= 0 && v >= 0 && u <= columns - 1 && v <= rows - 1))
  {
    return std::nan("");
  }
  const int c = std::min(static_cast<int>(u), columns - 2);
  const int r = std::min(static_cast<int>(v), rows - 2);
  const double fu = u - c;
  const double fv = v - r;
  const auto at = [this](int row, int column) {
    return up[static_cast<std::size_t>(row) * static_cast<std::size_t>(columns) + static_cast<std::size_t>(column)];
  };
  return (1 - fv) * ((1 - fu) * at(r, c) + fu * at(r, c + 1)) + fv * ((1 - fu) * at(r + 1, c) + fu * at(r + 1, c + 1));
}

std::vector<Obstruction> terrain_obstructions(
  const HeightGrid& grid, const Vector3& start, const Vector3& end, double margin, double step)
{
  std::vector<Obstruction> out;
  const double length = (end - start).norm();
  if (!(length > 0) || !std::isfinite(length))
  {
    return out;
  }
  if (!(step > 0))
  {
    step = 0.25 * std::min(grid.dx, grid.dy);
  }
  const auto samples = static_cast<std::size_t>(std::ceil(length / step));
  // depth(s): how far the line at s metres runs below the ground less the margin (> 0: below).
  const auto depth = [&](double s) {
    const Vector3 p = start + (end - start) * (s / length);
    const double ground = grid.height_at(p.x(), p.y());
    return std::isfinite(ground) ? ground - p.z() - margin : -1.0;
  };
  double s0 = 0;
  double d0 = depth(0);
  if (d0 > 0)
  {
    out.push_back({0, length});
  }
  for (std::size_t k = 1; k <= samples; ++k)
  {
    const double s1 = std::min(length, static_cast<double>(k) * length / static_cast<double>(samples));
    const double d1 = depth(s1);
    if ((d0 > 0) != (d1 > 0))
    {
      // Where the depth crosses zero between the two samples.
      const double s = d0 == d1 ? s1 : s0 + (s1 - s0) * d0 / (d0 - d1);
      if (d1 > 0)
      {
        out.push_back({s, length});
      }
      else
      {
        out.back().to = s;
      }
    }
    s0 = s1;
    d0 = d1;
  }
  return out;
}

} // namespace tnav
