// tnav repair: a copy of a project file without the triggers, views and virtual tables that
// neither tnav nor GDAL makes (which `Project::open` refuses), written safely beside OUT.

#include "cli.hpp"

#include <tnav/core/validate.hpp>
#include <tnav/ops/write_file.hpp>
#include <tnav/storage/repair.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct RepairOptions
{
  std::string file;
  std::string out;
};

void run_repair(const RepairOptions& o)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(o.file, ec))
  {
    throw Error(fmt::format("{}: no such project file (expected an existing *.gpkg to repair)", o.file));
  }
  const ops::KeptFile keep[] = {{o.file, "the project file"}};
  std::vector<storage::ForeignObject> removed;
  ops::write_file(
    o.out, [&](ops::PendingFile& f) { removed = storage::write_repaired_copy(o.file, f.path()); }, keep);
  if (removed.empty())
  {
    std::cout << fmt::format("wrote {}: a copy of {}, which held nothing to remove\n", o.out, o.file);
    return;
  }
  std::cout << fmt::format("wrote {}: a copy of {} without {} object{}:\n", o.out, o.file, removed.size(),
    removed.size() == 1 ? "" : "s");
  for (const storage::ForeignObject& r : removed)
  {
    std::cout << (r.type == "trigger" ? fmt::format("  trigger {} on {}\n", quoted_value(r.name), quoted_value(r.table))
                                      : fmt::format("  {} {}\n", r.type, quoted_value(r.name)));
  }
  std::cout << "(what a removed trigger already did to the rows stays as it is)\n";
}

} // namespace

void add_repair(CLI::App& app)
{
  auto opts = std::make_shared<RepairOptions>();
  CLI::App* cmd = app.add_subcommand("repair",
    "Write a copy of a project file without the triggers, views and virtual tables that neither tnav nor "
    "GDAL makes (a file holding one is refused on open)");
  cmd->add_option("FILE", opts->file, "The project file to repair (*.gpkg); it is not changed")->required();
  cmd->add_option("-o,--out", opts->out, "The copy to write (*.gpkg); not FILE itself")->required()->type_name("OUT");
  cmd->callback([opts] { run_repair(*opts); });
}

} // namespace tnav::app
