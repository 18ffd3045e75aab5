// tnav view: the session in an interactive 3D window.

#include "cli.hpp"

#include <tnav/ops/ground.hpp>
#include <tnav/ops/scene_source.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/viz/viewer.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace tnav::app
{
namespace
{

struct ViewCommandOptions
{
  std::vector<std::string> sources;
  std::vector<std::string> sessions;
  std::string references;
  std::string size = "1280x800";
  std::string view = "iso";
  ops::SensorOptions sensor;
  ops::GroundOptions ground;
};

void run_view(const ViewCommandOptions& o)
{
  viz::ViewerOptions options;
  try
  {
    options.size = viz::parse_image_size(o.size, "--size");
    options.scene.view = viz::parse_view_preset(o.view, "--view");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
  ops::SceneRequest request;
  request.references = o.references;
  request.model = ops::sensor_model_from(o.sensor);
  (void)ops::ground_request(o.ground); // its usage errors before the source is read
  auto loaded = std::make_shared<ops::LoadedScene>(ops::load_scenes(o.sources, o.sessions, request));
  ops::add_scene_ground(loaded->scene, o.ground, ops::ground_source(o.sources));

  const std::filesystem::path source(o.sources.front());
  options.screenshot_dir = source.has_parent_path() ? source.parent_path() : std::filesystem::path(".");
  options.screenshot_stem = source.stem().string();
  // The difference of two targets' derived shots (core shot.hpp): what `tnav measure` gives.
  options.difference_covariance = [loaded](std::size_t a, std::size_t b) { return loaded->difference(a, b); };
  viz::Viewer viewer(loaded->scene, std::move(options));
  viewer.run();
}

} // namespace

void add_view(CLI::App& app)
{
  auto opts = std::make_shared<ViewCommandOptions>();
  CLI::App* cmd = app.add_subcommand("view", "Show a session, or several in one scene, in an interactive 3D window "
                                             "(needs an X display; press h in the window for the keys)");
  cmd->add_option("SOURCE", opts->sources,
       "Project file (FILE.gpkg) or observation file (OBS.csv); several: their sessions in one window, each in its "
       "own colour")
    ->type_name("FILE.gpkg|OBS.csv")
    ->required();
  cmd->add_option("--session", opts->sessions,
       "Project: the session to show (default: the only one); may repeat, each name looked up in every project "
       "given. One CSV: the name shown (default: the file's stem)")
    ->type_name("S")
    ->allow_extra_args(false);
  cmd->add_option("--references", opts->references, "CSV only: reference points with known positions (CSV name,lat,lon,h)")
    ->type_name("REF.csv");
  cmd->add_option("--size", opts->size, "Window size in pixels (default 1280x800)")->type_name("WxH");
  cmd->add_option("--view", opts->view, "Initial camera: top, iso (default), side or observer")->type_name("VIEW");
  ops::add_ground_options(*cmd, opts->ground);
  ops::add_sensor_options(*cmd, opts->sensor);
  cmd->footer("\n" + viz::viewer_help() + "\n");
  cmd->callback([opts] { run_view(*opts); });
}

} // namespace tnav::app
