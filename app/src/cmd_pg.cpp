// tnav push and tnav pull: a project's sessions in a PostgreSQL/PostGIS schema; the operations are
// ops/pg.hpp.

#include "cli.hpp"

#include <tnav/core/validate.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/pg.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string_view>

namespace tnav::app
{
namespace
{

struct PushOptions
{
  std::string file;
  std::string target;
  std::string schema{ops::kPgSchema};
  bool json = false;
};

struct PullOptions
{
  std::string source;
  std::string out;
  std::string schema{ops::kPgSchema};
  std::string session;
  std::string project;
  bool json = false;
};

void run_push(const PushOptions& o)
{
  const ops::PushReport r = ops::push_project(o.file, o.target, o.schema);
  if (o.json)
  {
    nlohmann::ordered_json tables = nlohmann::ordered_json::object();
    for (const ops::PushedTable& t : r.tables)
    {
      tables[t.table] = {{"rows", t.rows}, {"written", t.written}, {"removed", t.removed}};
    }
    ops::print_json({{"project_id", r.project_id}, {"schema", o.schema}, {"changed", r.changed()}, {"tables", tables}});
    return;
  }
  std::string text = fmt::format("{:<20} {:>10} {:>10} {:>10}\n", "table", "rows", "written", "removed");
  for (const ops::PushedTable& t : r.tables)
  {
    text += fmt::format("{:<20} {:>10} {:>10} {:>10}\n", t.table, t.rows, t.written, t.removed);
  }
  text += r.changed() ? fmt::format("pushed project {} to schema {}\n", r.project_id, quoted_value(o.schema))
                      : fmt::format("project {} is in schema {} as the file has it: nothing written\n", r.project_id,
                          quoted_value(o.schema));
  std::cout << text;
}

void run_pull(const PullOptions& o)
{
  ops::PullOptions options;
  options.schema = o.schema;
  if (!o.session.empty())
  {
    options.session = o.session;
  }
  if (!o.project.empty())
  {
    options.project = o.project;
  }
  const storage::MergePlan plan = ops::pull_projects(o.source, o.out, options);
  if (o.json)
  {
    nlohmann::ordered_json sessions = nlohmann::ordered_json::array();
    for (const storage::MergeAction& a : plan.actions)
    {
      sessions.push_back({{"from", a.file}, {"session", a.from}, {"as", a.as}, {"action", storage::action_name(a.kind)},
        {"observations", a.observations}, {"calibrations", a.calibrations}, {"deletions", a.deletions}});
    }
    ops::print_json({{"out", o.out}, {"changed", plan.changes()}, {"sessions", sessions}});
    return;
  }
  std::string text;
  for (const storage::MergeAction& a : plan.actions)
  {
    text += fmt::format("{} session {} -> {}: {} ({} observations)\n", a.file, escaped(a.from), escaped(a.as),
      storage::action_name(a.kind), a.observations);
  }
  text += plan.changes() ? fmt::format("wrote {}\n", o.out) : fmt::format("{}: nothing new; not written\n", o.out);
  std::cout << text;
}

} // namespace

void add_push(CLI::App& app)
{
  auto opts = std::make_shared<PushOptions>();
  CLI::App* cmd = app.add_subcommand("push",
    "Upsert a project's sessions, observations, calibrations, deletions, reference points and derived layers into a "
    "PostgreSQL/PostGIS schema (EPSG:4979), in one transaction; a second push of the same file writes nothing");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg)")->required();
  cmd->add_option("TARGET", opts->target, "PG:CONNINFO: libpq's connection string or URI after 'PG:'")->required();
  cmd->add_option("--schema", opts->schema, "The PostgreSQL schema (made when missing)")->capture_default_str();
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: project_id, schema, changed, tables (each: rows, written, removed)");
  cmd->callback([opts] { run_push(*opts); });
}

void add_pull(CLI::App& app)
{
  auto opts = std::make_shared<PullOptions>();
  CLI::App* cmd = app.add_subcommand("pull",
    "Bring pushed sessions back into a project file (new or existing) as merge does: atomic, idempotent, the "
    "derived layers recomputed");
  cmd->add_option("SOURCE", opts->source, "PG:CONNINFO: libpq's connection string or URI after 'PG:'")->required();
  cmd->add_option("OUT", opts->out, "The project file to write (*.gpkg): an existing one is merged into")->required();
  cmd->add_option("--session", opts->session, "Only the sessions of this name")->type_name("S");
  cmd->add_option("--project", opts->project, "Only the project of this id (push prints it)")->type_name("ID");
  cmd->add_option("--schema", opts->schema, "The PostgreSQL schema")->capture_default_str();
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: out, changed, sessions (from, session, as, action, observations, calibrations, "
    "deletions)");
  cmd->callback([opts] { run_pull(*opts); });
}

} // namespace tnav::app
