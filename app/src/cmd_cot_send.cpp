// tnav cot-send: every named target's Cursor-on-Target event to a team (UDP multicast or unicast,
// TCP, TLS); the sender is ops/cot_send.hpp.

#include "cli.hpp"

#include <tnav/ops/cot_send.hpp>
#include <tnav/ops/project_io.hpp>

#include <memory>

namespace tnav::app
{

void add_cot_send(CLI::App& app)
{
  auto opts = std::make_shared<ops::CotSendOptions>();
  CLI::App* cmd = app.add_subcommand("cot-send");
  ops::define_cot_send(*cmd, *opts);
  cmd->callback([opts] {
    const storage::Project project = ops::open_project(opts->file, false);
    ops::run_cot_send(project, *opts);
  });
}

} // namespace tnav::app
