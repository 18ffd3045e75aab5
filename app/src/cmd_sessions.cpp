// tnav sessions: the sessions of a project.

#include "cli.hpp"

#include <tnav/ops/output.hpp>
#include <tnav/ops/project_io.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct SessionsOptions
{
  std::string file;
  bool json = false;
};

void run_sessions(const SessionsOptions& o)
{
  const storage::Project project = ops::open_project(o.file, false);
  const std::vector<storage::SessionInfo> sessions = project.sessions();
  if (o.json)
  {
    auto out = nlohmann::ordered_json::array();
    for (const storage::SessionInfo& s : sessions)
    {
      out.push_back({{"name", s.name}, {"id", s.id}, {"created", s.created},
        {"origin", {{"lat", s.origin.lat}, {"lon", s.origin.lon}, {"h", s.origin.h}}},
        {"observations", s.observations}, {"targets", s.targets}, {"references", s.references},
        {"calibration", s.calibration ? nlohmann::ordered_json(*s.calibration) : nullptr},
        {"sensor_model", ops::to_json(s.sensor_model)},
        {"calibrated_sensor_model", s.calibrated_model ? ops::to_json(*s.calibrated_model) : nullptr}});
    }
    ops::print_json(out);
    return;
  }
  if (sessions.empty())
  {
    std::cout << "no sessions\n";
    return;
  }
  std::string text = fmt::format("{:<24} {:>12} {:>8} {:>10}  {:<12} {}\n", "session", "observations", "targets",
    "references", "calibration", "created");
  for (const storage::SessionInfo& s : sessions)
  {
    text += fmt::format("{:<24} {:>12} {:>8} {:>10}  {:<12} {}\n", escaped(s.name), s.observations, s.targets, s.references,
      s.calibration.value_or("none"), s.created);
  }
  std::cout << text;
}

} // namespace

void add_sessions(CLI::App& app)
{
  auto opts = std::make_shared<SessionsOptions>();
  CLI::App* cmd = app.add_subcommand("sessions", "List the survey sessions of a project");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg)")->required();
  cmd->add_flag("--json", opts->json,
    "Print a JSON array: name, id, created, origin, observations, targets, references, calibration, "
    "sensor_model (as imported), calibrated_sensor_model (after the active calibration, or null)");
  cmd->callback([opts] { run_sessions(*opts); });
}

} // namespace tnav::app
