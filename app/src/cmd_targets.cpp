// tnav targets: the positioned targets of a project or session.

#include "cli.hpp"
#include "output.hpp"
#include "project_io.hpp"

#include <tnav/core/csv.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct TargetsOptions
{
  std::string file;
  std::string session;
  bool raw = false;
  bool json = false;
};

std::string figure(const std::optional<double>& v)
{
  return v ? fmt::format("{:.3f}", *v) : std::string("-");
}

void run_targets(const TargetsOptions& o)
{
  const storage::Project project = open_project(o.file, false);
  const std::optional<std::string> session = o.session.empty() ? std::nullopt : std::optional(o.session);
  const std::vector<storage::TargetRow> targets = project.targets(session, o.raw);
  if (o.json)
  {
    auto out = nlohmann::ordered_json::array();
    for (const storage::TargetRow& t : targets)
    {
      out.push_back(target_json(t));
    }
    print_json(out);
    return;
  }
  std::string text = fmt::format("{:<16} {:<12} {:>15} {:>15} {:>11} {:>8} {:>8} {:>10}\n", "name", "session",
    "lat (deg)", "lon (deg)", "h (m)", "CE90 (m)", "LE90 (m)", "calibrated");
  for (const storage::TargetRow& t : targets)
  {
    text += fmt::format("{:<16} {:<12} {:>15.10f} {:>15.10f} {:>11.4f} {:>8} {:>8} {:>10}\n", t.name, t.session,
      t.position.lat, t.position.lon, t.position.h, figure(t.ce90), figure(t.le90), t.calibrated ? "yes" : "no");
  }
  std::cout << text;
}

} // namespace

void add_targets(CLI::App& app)
{
  auto opts = std::make_shared<TargetsOptions>();
  CLI::App* cmd = app.add_subcommand("targets", "List the targets of a project (positions, uncertainty, calibration)");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg)")->required();
  cmd->add_option("--session", opts->session, "Only this session")->type_name("S");
  cmd->add_flag("--raw", opts->raw, "Positions from the raw observations, without calibration");
  cmd->add_flag("--json", opts->json,
    "Print a JSON array: name, session, time, lat, lon, h, enu, ce90, le90, sep, calibrated, calibration_id");
  cmd->callback([opts] { run_targets(*opts); });
}

} // namespace tnav::app
