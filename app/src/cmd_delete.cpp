// tnav delete and tnav restore: delete a shot or sighting of a session, or restore it; the
// operation is ops/edit.hpp.

#include "cli.hpp"

#include <tnav/ops/edit.hpp>
#include <tnav/ops/project_io.hpp>

#include <memory>

namespace tnav::app
{

namespace
{

void add_delete_or_restore(CLI::App& app, bool restore)
{
  auto opts = std::make_shared<ops::DeleteOptions>();
  CLI::App* cmd = app.add_subcommand(restore ? "restore" : "delete");
  ops::define_delete(*cmd, *opts, ops::Front::subcommand, restore);
  cmd->callback([opts, restore] {
    storage::Project project = ops::open_project(opts->file, true);
    ops::run_delete(project, ops::choose_session(project, opts->session).name, *opts, restore);
  });
}

} // namespace

void add_delete(CLI::App& app)
{
  add_delete_or_restore(app, false);
}

void add_restore(CLI::App& app)
{
  add_delete_or_restore(app, true);
}

} // namespace tnav::app
