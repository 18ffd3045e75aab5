// tnav snapshot: a picture of a session, rendered off-screen (no window, no X server needed); the
// definition and the writing are ops/snapshot.hpp.

#include "cli.hpp"

#include <tnav/ops/ground.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/scene_source.hpp>
#include <tnav/ops/sensor_options.hpp>
#include <tnav/ops/snapshot.hpp>

#include <memory>
#include <string>
#include <vector>

namespace tnav::app
{

void add_snapshot(CLI::App& app)
{
  auto opts = std::make_shared<ops::SnapshotCommandOptions>();
  CLI::App* cmd = app.add_subcommand("snapshot");
  ops::define_snapshot(*cmd, *opts, ops::Front::subcommand);
  cmd->callback([opts] {
    const ops::SnapshotCommandOptions& o = *opts;
    (void)ops::snapshot_options(o); // its usage errors before the source is read
    ops::SceneRequest request;
    request.references = o.references;
    request.raw = o.raw;
    if (o.ellipsoids)
    {
      request.model = ops::sensor_model_from(o.sensor);
    }
    std::vector<ops::KeptFile> keep;
    for (const std::string& source : o.sources)
    {
      keep.push_back({source, "the source file"});
    }
    ops::check_output(o.out, keep);
    (void)ops::ground_request(o.ground); // its usage errors before the source is read
    ops::LoadedScene loaded = ops::load_scenes(o.sources, o.sessions, request);
    ops::add_scene_ground(loaded.scene, o.ground, ops::ground_source(o.sources));
    const viz::SnapshotOptions picture = ops::write_snapshot(loaded, o, keep);
    if (o.json)
    {
      ops::print_json(ops::snapshot_json(loaded, picture, ops::snapshot_output(o), o.sources));
    }
  });
}

} // namespace tnav::app
