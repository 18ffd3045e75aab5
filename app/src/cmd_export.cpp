// tnav export: the targets (and the tracks of moving targets) as CSV, GeoJSON, KML or Cursor-on-Target;
// the operation is ops/export.hpp.

#include "cli.hpp"

#include <tnav/ops/export.hpp>
#include <tnav/ops/project_io.hpp>

#include <memory>

namespace tnav::app
{

void add_export(CLI::App& app)
{
  auto opts = std::make_shared<ops::ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export");
  ops::define_export(*cmd, *opts, ops::Front::subcommand);
  cmd->callback([opts] {
    const storage::Project project = ops::open_project(opts->file, false);
    ops::run_export(project, opts->session.empty() ? std::nullopt : std::optional(opts->session), *opts);
  });
}

} // namespace tnav::app
