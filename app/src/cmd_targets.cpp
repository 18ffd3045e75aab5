// tnav targets: the positioned targets of a session, or the track of one; the operation is
// ops/targets.hpp.

#include "cli.hpp"

#include <tnav/ops/project_io.hpp>
#include <tnav/ops/targets.hpp>

#include <memory>

namespace tnav::app
{

void add_targets(CLI::App& app)
{
  auto opts = std::make_shared<ops::TargetsOptions>();
  CLI::App* cmd = app.add_subcommand("targets");
  ops::define_targets(*cmd, *opts, ops::Front::subcommand);
  cmd->callback([opts] {
    const storage::Project project = ops::open_project(opts->file, false);
    ops::run_targets(project, ops::choose_session(project, opts->session), *opts);
  });
}

} // namespace tnav::app
