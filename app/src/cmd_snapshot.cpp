// tnav snapshot: a picture of a session, rendered off-screen (no window, no X server needed).

#include "cli.hpp"

#include <tnav/ops/scene_source.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/error.hpp>
#include <tnav/viz/render.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct SnapshotCommandOptions
{
  std::string source;
  std::string out;
  std::string session;
  std::string references;
  std::string size = "1280x800";
  std::string view = "iso";
  bool ellipsoids = false;
  bool one_sigma = false;
  bool raw = false;
  bool no_labels = false;
  bool verbose = false;
  ops::SensorOptions sensor;
};

template <typename F>
auto usage_value(F&& f)
{
  try
  {
    return f();
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

void run_snapshot(const SnapshotCommandOptions& o)
{
  viz::SnapshotOptions options;
  options.size = usage_value([&] { return viz::parse_image_size(o.size, "--size"); });
  options.scene.view = usage_value([&] { return viz::parse_view_preset(o.view, "--view"); });
  options.scene.ellipsoids = o.ellipsoids;
  options.scene.ellipsoid_scale = o.one_sigma ? viz::EllipsoidScale::one_sigma : viz::EllipsoidScale::p90;
  options.scene.raw = o.raw;
  options.scene.labels = !o.no_labels;

  ops::SceneRequest request;
  request.source = o.source;
  request.session = o.session;
  request.references = o.references;
  request.raw = o.raw;
  if (o.ellipsoids)
  {
    request.model = ops::sensor_model_from(o.sensor);
  }
  const ops::LoadedScene loaded = ops::load_scene(request);
  const viz::SnapshotStats stats = viz::write_snapshot(loaded.scene, options, o.out);
  if (o.verbose)
  {
    std::cout << fmt::format("{}: {}x{}, {} targets; scene {:.3f} s, render {:.3f} s, write {:.3f} s; {}, {}\n",
      o.out, options.size.width, options.size.height, loaded.scene.targets.size(), stats.build_seconds,
      stats.render_seconds, stats.write_seconds, stats.renderer.method, stats.renderer.renderer);
  }
}

} // namespace

void add_snapshot(CLI::App& app)
{
  auto opts = std::make_shared<SnapshotCommandOptions>();
  CLI::App* cmd = app.add_subcommand("snapshot",
    "Render a session to a PNG off-screen (EGL, no window or X server needed)");
  cmd->add_option("SOURCE", opts->source, "Project file (FILE.gpkg) or observation file (OBS.csv)")
    ->type_name("FILE.gpkg|OBS.csv")
    ->required();
  cmd->add_option("-o,--out", opts->out, "The PNG to write (its folder must exist)")->type_name("OUT.png")->required();
  cmd->add_option("--session", opts->session, "Project: the session to show (default: the only one). CSV: the name shown (default: the file's stem)")->type_name("S");
  cmd->add_option("--references", opts->references, "CSV only: reference points with known positions (CSV name,lat,lon,h)")
    ->type_name("REF.csv");
  cmd->add_option("--size", opts->size, "Picture size in pixels (default 1280x800)")->type_name("WxH");
  cmd->add_option("--view", opts->view, "Camera: top, iso (default), side or observer")->type_name("VIEW");
  cmd->add_flag("--ellipsoids", opts->ellipsoids,
    "Draw each target's 90 % error ellipsoid under the sensor model (--sensor and its options)");
  cmd->add_flag("--one-sigma", opts->one_sigma, "With --ellipsoids: draw 1-sigma ellipsoids instead of 90 %");
  cmd->add_flag("--raw", opts->raw, "Draw raw (uncalibrated) positions (and track the raw shots)");
  cmd->add_flag("--no-labels", opts->no_labels, "Leave out the name labels");
  cmd->add_flag("-v,--verbose", opts->verbose, "Print the timings and the renderer");
  ops::add_sensor_options(*cmd, opts->sensor);
  cmd->callback([opts] { run_snapshot(*opts); });
}

} // namespace tnav::app
