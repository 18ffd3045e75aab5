#include <tnav/ops/measure_report.hpp>

#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace tnav::ops
{

storage::TargetRow latest_row(std::span<const storage::TargetRow> shots, const storage::NamedTarget& t)
{
  // Its latest shot in time.
  std::size_t last = t.rows.front();
  for (const std::size_t i : t.rows)
  {
    last = shots[i].time >= shots[last].time ? i : last;
  }
  storage::TargetRow r = shots[last];
  r.position = t.estimate.fix.geodetic;
  r.enu = t.enu;
  r.errors = t.estimate.errors;
  if (t.has_figures)
  {
    r.ce90 = t.estimate.figures.ce90;
    r.le90 = t.estimate.figures.le90;
    r.sep = t.estimate.figures.sep50;
  }
  return r;
}

LatestTargets::LatestTargets(const std::vector<storage::TargetRow>& shots)
{
  const std::vector<storage::NamedTarget> named = storage::name_targets(shots);
  rows.reserve(named.size());
  for (const storage::NamedTarget& t : named)
  {
    rows.push_back(latest_row(shots, t));
  }
  for (const storage::TargetRow& r : rows)
  {
    latest.emplace(r.name, &r);
    order.push_back(&r);
  }
}

const storage::TargetRow& LatestTargets::find(
  const std::string& name, const std::string& file, const std::string& where) const
{
  const auto it = latest.find(name);
  if (it == latest.end())
  {
    std::string names;
    for (const storage::TargetRow* t : order)
    {
      names += (names.empty() ? "'" : ", '") + t->name + "'";
    }
    throw Error(fmt::format("{}: no target named '{}' in {} (expected one of: {})", file, name, where,
      names.empty() ? "none, there are no targets" : names));
  }
  return *it->second;
}

InverseUncertainty measure_uncertainty(const storage::TargetRow& a, const storage::TargetRow& b)
{
  return tnav::measure_uncertainty(a.position, storage::row_errors(a), b.position, storage::row_errors(b));
}

nlohmann::ordered_json measure_json(
  const storage::TargetRow& a, const storage::TargetRow& b, const Inverse& inv, const InverseUncertainty& u)
{
  // NaN (an undefined angle) prints as null.
  const auto sigma = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
  return {{"from", a.name}, {"to", b.name}, {"slant_range", inv.slant_range},
    {"horizontal_range", inv.horizontal_range}, {"height_difference", inv.height_difference},
    {"azimuth", inv.azimuth}, {"elevation", inv.elevation},
    {"sigma", {{"slant_range", sigma(u.slant_range)}, {"horizontal_range", sigma(u.horizontal_range)},
                {"height_difference", sigma(u.height_difference)}, {"azimuth", sigma(u.azimuth)},
                {"elevation", sigma(u.elevation)}}}};
}

nlohmann::ordered_json measure_json(const storage::TargetRow& a, const storage::TargetRow& b)
{
  return measure_json(a, b, inverse(a.position, b.position), measure_uncertainty(a, b));
}

void print_measure(const storage::TargetRow& a, const storage::TargetRow& b, const CrsOutput* crs)
{
  const Inverse inv = inverse(a.position, b.position);
  const InverseUncertainty u = measure_uncertainty(a, b);
  Table table(fmt::format("{} -> {} (uncertainty: the {}sensor model of the session{})", a.name, b.name,
    a.calibrated ? "calibrated " : "", a.setup == b.setup ? "" : "s or set-ups, which share no error"));
  table.row("slant range", length_plus_minus(inv.slant_range, u.slant_range))
    .row("horizontal range", length_plus_minus(inv.horizontal_range, u.horizontal_range) + " (geodesic on WGS84)")
    .row("height difference", length_plus_minus(inv.height_difference, u.height_difference) + " (h_to - h_from)")
    .row("azimuth", angle_plus_minus(inv.azimuth, u.azimuth))
    .row("elevation", angle_plus_minus(inv.elevation, u.elevation));
  if (crs != nullptr && crs->active())
  {
    crs->add_rows(table, a.position, "from ");
    crs->add_rows(table, b.position, "to ");
  }
  table.print();
}

} // namespace tnav::ops
