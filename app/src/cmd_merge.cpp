// tnav merge: field units' project files joined into one; the operation is ops/merge.hpp.

#include "cli.hpp"

#include <tnav/core/validate.hpp>
#include <tnav/ops/merge.hpp>
#include <tnav/ops/output.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string_view>
#include <vector>

namespace tnav::app
{
namespace
{

struct MergeOptions
{
  std::string out;
  std::vector<std::string> inputs;
  bool json = false;
};

void run_merge(const MergeOptions& o)
{
  const std::vector<std::filesystem::path> inputs(o.inputs.begin(), o.inputs.end());
  const storage::MergePlan plan = ops::merge_files(o.out, inputs);
  for (const storage::CrsDisagreement& d : plan.crs_disagreements)
  {
    std::cerr << fmt::format("tnav: warning: {}: its project CRS {} is not {}, the CRS of {}, which {} keeps (its "
                             "sessions are merged and shown in {}; change it with 'tnav crs {} CODE')\n",
      d.file, d.code, d.kept, d.other, o.out, d.kept, o.out);
  }
  if (o.json)
  {
    nlohmann::ordered_json sessions = nlohmann::ordered_json::array();
    for (const storage::MergeAction& a : plan.actions)
    {
      sessions.push_back({{"file", a.file}, {"from", a.from}, {"as", a.as}, {"action", storage::action_name(a.kind)},
        {"observations", a.observations}, {"calibrations", a.calibrations}, {"deletions", a.deletions}});
    }
    nlohmann::ordered_json matched = nlohmann::ordered_json::array();
    for (const storage::MatchedReference& m : plan.matched)
    {
      matched.push_back({{"name", m.name}, {"file", m.file}, {"other", m.other}, {"distance", m.distance_m}});
    }
    nlohmann::ordered_json disagreements = nlohmann::ordered_json::array();
    for (const storage::CrsDisagreement& d : plan.crs_disagreements)
    {
      disagreements.push_back({{"file", d.file}, {"code", d.code}, {"kept", d.kept}, {"from", d.other}});
    }
    ops::print_json({{"out", o.out}, {"changed", plan.changes()}, {"sessions", sessions},
      {"matched_references", matched}, {"tolerance", storage::kReferenceMatchTolerance},
      {"crs", plan.crs ? nlohmann::ordered_json(plan.crs->code) : nlohmann::ordered_json(nullptr)},
      {"crs_disagreements", disagreements}});
    return;
  }
  std::string text;
  for (const storage::MergeAction& a : plan.actions)
  {
    text += fmt::format("{} session {} -> {}: {} ({} observations, {} calibrations, {} deletion entries{})\n",
      a.file, escaped(a.from), escaped(a.as), storage::action_name(a.kind), a.observations, a.calibrations, a.deletions,
      a.kind == storage::MergeAction::Kind::same ? "" : " added");
  }
  for (const storage::MatchedReference& m : plan.matched)
  {
    text += fmt::format("reference point {} of {} is the one of {} ({:.3f} m apart, within {} m)\n", escaped(m.name),
      m.file, m.other, m.distance_m, storage::kReferenceMatchTolerance);
  }
  if (plan.crs)
  {
    text += fmt::format("project CRS {} recorded (from the first input that has one)\n", plan.crs->code);
  }
  text += plan.changes() ? fmt::format("wrote {}\n", o.out)
                         : fmt::format("{}: nothing to merge (every session is there already); not written\n", o.out);
  std::cout << text;
}

} // namespace

void add_merge(CLI::App& app)
{
  auto opts = std::make_shared<MergeOptions>();
  CLI::App* cmd = app.add_subcommand("merge",
    "Join project files into one: each session kept apart (renamed STEM/NAME when its name is taken), reference "
    "points of one name within 0.05 m taken as one point, derived layers recomputed, the project CRS kept (OUT's, "
    "else the first input's; another is a warning); atomic and idempotent");
  cmd->add_option("OUT", opts->out, "The merged project (*.gpkg): an existing one is merged into, else it is made")
    ->required();
  cmd->add_option("FILES", opts->inputs, "The project files to merge into OUT (*.gpkg), in order; they are not changed")
    ->required();
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: out, changed, sessions (file, from, as, action, observations, calibrations, "
    "deletions), matched_references (name, file, other, distance), tolerance, crs (the project CRS recorded, or "
    "null), crs_disagreements (file, code, kept, from)");
  cmd->callback([opts] { run_merge(*opts); });
}

} // namespace tnav::app
