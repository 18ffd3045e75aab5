#include <tnav/ops/measure.hpp>

#include <tnav/ops/measure_report.hpp>
#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/pairs.hpp>
#include <tnav/core/uncertainty.hpp>

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <iterator>

namespace tnav::ops
{

void define_measure(CLI::App& cmd, MeasureOptions& o, Front front)
{
  cmd.description("Slant range, horizontal range, height difference, azimuth and elevation between two targets");
  add_project_arguments(cmd, o.file, o.session, front);
  cmd.add_option("A", o.a, "Name of the first target (its estimate: adjusted from all its shots if static, its latest smoothed fix if moving)");
  cmd.add_option("B", o.b, "Name of the second target (likewise)");
  cmd.add_flag("--all", o.all, "Every pair of targets, as a table (or a JSON array)");
  cmd.add_flag("--json", o.json,
    "Print one JSON object (an array with --all): from, to, slant_range, horizontal_range, height_difference, "
    "azimuth, elevation, sigma (their 1-sigma uncertainty)");
}

void run_measure(const storage::Project& project, const std::string& session, const MeasureOptions& o)
{
  if (!o.all && (o.a.empty() || o.b.empty()))
  {
    throw UsageError("measure needs two target names A B, or --all (expected 'measure A B' or 'measure --all', "
                     "after the project FILE for tnav measure)");
  }
  if (o.all && !o.a.empty())
  {
    throw UsageError(fmt::format("--all measures every pair: '{}' is not expected with it", o.a));
  }
  const std::vector<storage::TargetRow> rows = project.targets(session);
  const LatestTargets targets(rows);
  const std::vector<const storage::TargetRow*>& order = targets.order;
  const std::string where = fmt::format("session '{}'", session);
  const std::string file = project.file().string();
  const auto find = [&](const std::string& name) -> const storage::TargetRow& { return targets.find(name, file, where); };

  if (!o.all)
  {
    const storage::TargetRow& a = find(o.a);
    const storage::TargetRow& b = find(o.b);
    if (o.json)
    {
      print_json(measure_json(a, b));
      return;
    }
    print_measure(a, b);
    return;
  }
  // Every pair through the batch path (core pairs.hpp), on every hardware thread; the JSON is
  // written as text, one object a pair, with the keys and numbers measure_json gives (shortest
  // round-trip digits, NaN as null).
  std::vector<Geodetic> positions;
  std::vector<EstimateErrors> shots;
  for (const storage::TargetRow* t : order)
  {
    positions.push_back(t->position);
    shots.push_back(storage::row_errors(*t));
  }
  const std::vector<PairMeasure> pairs = measure_all_pairs(positions, shots, BatchOptions{.threads = 0});
  fmt::memory_buffer buffer;
  const auto out = std::back_inserter(buffer);
  // Written out a megabyte at a time: the JSON of 1e3 targets is 1e8 bytes.
  const auto flush = [&buffer](bool force) {
    if (force || buffer.size() > (std::size_t{1} << 20))
    {
      std::cout.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      buffer.clear();
    }
  };
  if (o.json)
  {
    std::vector<std::string> names;
    for (const storage::TargetRow* t : order)
    {
      names.push_back(nlohmann::json(t->name).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    }
    const auto number = [&out](double v) {
      if (std::isfinite(v))
      {
        fmt::format_to(out, "{}", v);
      }
      else
      {
        fmt::format_to(out, "null");
      }
    };
    // The five keys of `inverse --json`, the same for a measure and for its sigmas.
    const auto measures = [&](double slant, double horizontal, double dh, double azimuth, double elevation) {
      fmt::format_to(out, "\"slant_range\":");
      number(slant);
      fmt::format_to(out, ",\"horizontal_range\":");
      number(horizontal);
      fmt::format_to(out, ",\"height_difference\":");
      number(dh);
      fmt::format_to(out, ",\"azimuth\":");
      number(azimuth);
      fmt::format_to(out, ",\"elevation\":");
      number(elevation);
    };
    fmt::format_to(out, "[");
    for (std::size_t k = 0; k < pairs.size(); ++k)
    {
      const PairMeasure& m = pairs[k];
      fmt::format_to(out, "{}{{\"from\":{},\"to\":{},", k == 0 ? "" : ",", names[m.from], names[m.to]);
      measures(m.inverse.slant_range, m.inverse.horizontal_range, m.inverse.height_difference, m.inverse.azimuth,
        m.inverse.elevation);
      fmt::format_to(out, ",\"sigma\":{{");
      measures(m.sigma.slant_range, m.sigma.horizontal_range, m.sigma.height_difference, m.sigma.azimuth,
        m.sigma.elevation);
      fmt::format_to(out, "}}}}");
      flush(false);
    }
    fmt::format_to(out, "]\n");
  }
  else
  {
    fmt::format_to(out, "{:<16} {:<16} {:>14} {:>14} {:>12} {:>12} {:>11}\n", "from", "to", "slant (m)",
      "horizontal (m)", "dh (m)", "azimuth", "elevation");
    for (const PairMeasure& m : pairs)
    {
      fmt::format_to(out, "{:<16} {:<16} {:>14.4f} {:>14.4f} {:>12.4f} {:>12.6f} {:>11.6f}\n", order[m.from]->name,
        order[m.to]->name, m.inverse.slant_range, m.inverse.horizontal_range, m.inverse.height_difference,
        m.inverse.azimuth, m.inverse.elevation);
      flush(false);
    }
  }
  flush(true);
}

} // namespace tnav::ops
