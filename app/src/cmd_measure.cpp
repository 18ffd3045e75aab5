// tnav measure: what separates two targets (or every pair).

#include "cli.hpp"
#include "measure_report.hpp"
#include "output.hpp"
#include "project_io.hpp"

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/uncertainty.hpp>

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <map>
#include <memory>

namespace tnav::app
{
namespace
{

struct MeasureOptions
{
  std::string file;
  std::string a;
  std::string b;
  std::string session;
  bool all = false;
  bool json = false;
};

void run_measure(const MeasureOptions& o)
{
  if (!o.all && (o.a.empty() || o.b.empty()))
  {
    throw UsageError("measure needs two target names A B, or --all (expected 'tnav measure FILE A B' or "
                     "'tnav measure FILE --all')");
  }
  if (o.all && !o.a.empty())
  {
    throw UsageError(fmt::format("--all measures every pair: '{}' is not expected with it", o.a));
  }
  const storage::Project project = open_project(o.file, false);
  const std::optional<std::string> session = o.session.empty() ? std::nullopt : std::optional(o.session);
  const std::vector<storage::TargetRow> rows = project.targets(session);
  const LatestTargets targets(rows);
  const std::vector<const storage::TargetRow*>& order = targets.order;
  const std::string where = session ? fmt::format("session '{}'", *session) : std::string("the project");
  const auto find = [&](const std::string& name) -> const storage::TargetRow& { return targets.find(name, o.file, where); };

  if (!o.all)
  {
    const storage::TargetRow& a = find(o.a);
    const storage::TargetRow& b = find(o.b);
    const Inverse inv = inverse(a.position, b.position);
    if (o.json)
    {
      print_json(measure_json(a, b, inv));
      return;
    }
    print_measure(a, b);
    return;
  }
  auto out = nlohmann::ordered_json::array();
  std::string text = fmt::format("{:<16} {:<16} {:>14} {:>14} {:>12} {:>12} {:>11}\n", "from", "to", "slant (m)",
    "horizontal (m)", "dh (m)", "azimuth", "elevation");
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    for (std::size_t j = i + 1; j < order.size(); ++j)
    {
      const Inverse inv = inverse(order[i]->position, order[j]->position);
      if (o.json)
      {
        out.push_back(measure_json(*order[i], *order[j], inv));
      }
      else
      {
        text += fmt::format("{:<16} {:<16} {:>14.4f} {:>14.4f} {:>12.4f} {:>12.6f} {:>11.6f}\n", order[i]->name,
          order[j]->name, inv.slant_range, inv.horizontal_range, inv.height_difference, inv.azimuth, inv.elevation);
      }
    }
  }
  if (o.json)
  {
    print_json(out);
  }
  else
  {
    std::cout << text;
  }
}

} // namespace

void add_measure(CLI::App& app)
{
  auto opts = std::make_shared<MeasureOptions>();
  CLI::App* cmd = app.add_subcommand("measure",
    "Slant range, horizontal range, height difference, azimuth and elevation between two targets");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg)")->required();
  cmd->add_option("A", opts->a, "Name of the first target (its latest fix)");
  cmd->add_option("B", opts->b, "Name of the second target (its latest fix)");
  cmd->add_option("--session", opts->session, "Only targets of this session")->type_name("S");
  cmd->add_flag("--all", opts->all, "Every pair of targets, as a table (or a JSON array)");
  cmd->add_flag("--json", opts->json,
    "Print one JSON object (an array with --all): from, to, slant_range, horizontal_range, height_difference, "
    "azimuth, elevation, sigma (their 1-sigma uncertainty)");
  cmd->callback([opts] { run_measure(*opts); });
}

} // namespace tnav::app
