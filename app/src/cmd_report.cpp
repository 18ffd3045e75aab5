// tnav report: a session's survey report as one self-contained HTML file (ops/report.hpp).

#include "cli.hpp"

#include <tnav/app/version.hpp>
#include <tnav/ops/report.hpp>

#include <memory>

namespace tnav::app
{

void add_report(CLI::App& app)
{
  auto opts = std::make_shared<ops::ReportOptions>();
  opts->version = version;
  CLI::App* cmd = app.add_subcommand("report");
  ops::define_report(*cmd, *opts);
  cmd->callback([opts] { ops::run_report(*opts); });
}

} // namespace tnav::app
