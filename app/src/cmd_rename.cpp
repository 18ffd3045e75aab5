// tnav rename: rename a target of a session; the operation is ops/edit.hpp.

#include "cli.hpp"

#include <tnav/ops/edit.hpp>
#include <tnav/ops/project_io.hpp>

#include <memory>

namespace tnav::app
{

void add_rename(CLI::App& app)
{
  auto opts = std::make_shared<ops::RenameOptions>();
  CLI::App* cmd = app.add_subcommand("rename");
  ops::define_rename(*cmd, *opts, ops::Front::subcommand);
  cmd->callback([opts] {
    storage::Project project = ops::open_project(opts->file, true);
    ops::run_rename(project, ops::choose_session(project, opts->session).name, *opts);
  });
}

} // namespace tnav::app
