// tnav measure: what separates two targets (or every pair); the operation is ops/measure.hpp.

#include "cli.hpp"

#include <tnav/ops/measure.hpp>
#include <tnav/ops/project_io.hpp>

#include <memory>

namespace tnav::app
{

void add_measure(CLI::App& app)
{
  auto opts = std::make_shared<ops::MeasureOptions>();
  CLI::App* cmd = app.add_subcommand("measure");
  ops::define_measure(*cmd, *opts, ops::Front::subcommand);
  cmd->callback([opts] {
    const storage::Project project = ops::open_project(opts->file, false);
    ops::run_measure(project, ops::choose_session(project, opts->session).name, *opts);
  });
}

} // namespace tnav::app
