// tnav new: an empty project file.

#include "cli.hpp"

#include <tnav/storage/project.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct NewOptions
{
  std::string file;
  std::string name;
};

void run_new(const NewOptions& o)
{
  const storage::Project project = storage::Project::create(o.file, {.name = o.name});
  std::cout << fmt::format("created {} (GeoPackage 1.3, tnav project schema {})\n", o.file, project.schema_version());
}

} // namespace

void add_new(CLI::App& app)
{
  auto opts = std::make_shared<NewOptions>();
  CLI::App* cmd = app.add_subcommand("new", "Create an empty project file (a GeoPackage)");
  cmd->add_option("FILE", opts->file, "The project file to create (*.gpkg); it must not exist")->required();
  cmd->add_option("--name", opts->name, "A title for the project")->type_name("S");
  cmd->callback([opts] { run_new(*opts); });
}

} // namespace tnav::app
