#include <tnav/ops/snapshot.hpp>

#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/uncertainty.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <iostream>

namespace tnav::ops
{
namespace
{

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

} // namespace

void define_snapshot(CLI::App& cmd, SnapshotCommandOptions& o, Front front)
{
  cmd.description("Render a session to a PNG off-screen (EGL, no window or X server needed)");
  if (front == Front::subcommand)
  {
    cmd.add_option("SOURCE", o.sources,
         "Project file (FILE.gpkg) or observation file (OBS.csv); several: their sessions in one picture, each in "
         "its own colour")
      ->type_name("FILE.gpkg|OBS.csv")
      ->required();
  }
  else
  {
    cmd.add_option("OUT", o.out_word, "The PNG to write, as --out gives it")->type_name("OUT.png");
    cmd.add_option("VIEW", o.view_word, "The camera, as --view gives it")->type_name("VIEW");
  }
  CLI::Option* out =
    cmd.add_option("-o,--out", o.out, "The PNG to write (its folder must exist)")->type_name("OUT.png");
  if (front == Front::subcommand)
  {
    out->required();
    cmd.add_option("--session", o.sessions,
         "Project: the session to show (default: the only one); may repeat, each name looked up in every project "
         "given. One CSV: the name shown (default: the file's stem)")
      ->type_name("S")
      ->allow_extra_args(false);
    cmd.add_option("--references", o.references,
         "CSV only: reference points with known positions (CSV name,lat,lon,h)")
      ->type_name("REF.csv");
  }
  cmd.add_option("--size", o.size, "Picture size in pixels (default 1280x800)")->type_name("WxH");
  cmd.add_option("--view", o.view, "Camera: top, iso (default), side or observer")->type_name("VIEW");
  cmd.add_flag("--ellipsoids", o.ellipsoids,
    "Draw each target's 90 % error ellipsoid under the sensor model (--sensor and its options)");
  cmd.add_flag("--one-sigma", o.one_sigma, "With --ellipsoids: draw 1-sigma ellipsoids instead of 90 %");
  cmd.add_flag("--raw", o.raw, "Draw raw (uncalibrated) positions (and track the raw shots)");
  cmd.add_flag("--no-labels", o.no_labels, "Leave out the name labels");
  cmd.add_flag("-v,--verbose", o.verbose, "Print the timings and the renderer");
  if (front == Front::subcommand)
  {
    cmd.add_flag("--json", o.json,
      "Print what the picture shows, one object: its sessions and each target drawn (name as labelled, session, "
      "file, lat, lon, h, and with --ellipsoids ce90, le90)");
    add_ground_options(cmd, o.ground);
  }
  add_sensor_options(cmd, o.sensor);
}

std::filesystem::path snapshot_output(const SnapshotCommandOptions& o)
{
  const std::string out = positional_or_option(o.out_word, o.out, "--out");
  if (out.empty())
  {
    throw UsageError("snapshot needs the PNG to write (expected 'snapshot OUT.png' or 'snapshot -o OUT.png')");
  }
  return out;
}

viz::SnapshotOptions snapshot_options(const SnapshotCommandOptions& o)
{
  viz::SnapshotOptions options;
  if (!o.size.empty())
  {
    options.size = usage_value([&] { return viz::parse_image_size(o.size, "--size"); });
  }
  const std::string view = positional_or_option(o.view_word, o.view, "--view");
  options.scene.view = usage_value([&] { return viz::parse_view_preset(view.empty() ? "iso" : view, "--view"); });
  options.scene.ellipsoids = o.ellipsoids;
  options.scene.ellipsoid_scale = o.one_sigma ? viz::EllipsoidScale::one_sigma : viz::EllipsoidScale::p90;
  options.scene.raw = o.raw;
  options.scene.labels = !o.no_labels;
  return options;
}

bool picture_options_given(const SnapshotCommandOptions& o)
{
  return !o.size.empty() || !o.view.empty() || !o.view_word.empty() || o.ellipsoids || o.one_sigma || o.raw ||
         o.no_labels || o.verbose || given(o.sensor);
}

nlohmann::ordered_json snapshot_json(const LoadedScene& loaded, const viz::SnapshotOptions& options,
  const std::filesystem::path& out, const std::vector<std::string>& files)
{
  const viz::SceneData& scene = loaded.scene;
  std::vector<viz::SceneSession> sessions = scene.sessions;
  if (sessions.empty())
  {
    sessions.push_back({scene.session, files.empty() ? std::string() : std::filesystem::path(files.front()).filename().string(),
      scene.calibration});
  }
  nlohmann::ordered_json j;
  j["out"] = out.string();
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < sessions.size(); ++k)
  {
    const auto count = [k](const auto& items) {
      return std::count_if(items.begin(), items.end(), [k](const auto& x) { return x.session == k; });
    };
    list.push_back({{"name", sessions[k].name}, {"file", sessions[k].file}, {"targets", count(scene.targets)},
      {"stations", count(scene.observers)}, {"references", count(scene.references)}, {"tracks", count(scene.tracks)}});
  }
  j["sessions"] = std::move(list);
  nlohmann::ordered_json targets = nlohmann::ordered_json::array();
  for (const viz::SceneTarget& t : scene.targets)
  {
    const bool raw = options.scene.raw && t.raw_position.has_value();
    const Geodetic& g = raw ? *t.raw_position : t.position;
    const viz::SceneSession& s = sessions[t.session < sessions.size() ? t.session : 0];
    nlohmann::ordered_json o{{"name", t.name}, {"session", s.name}, {"file", s.file}, {"lat", g.lat}, {"lon", g.lon},
      {"h", g.h}, {"calibrated", t.state == viz::TargetState::calibrated && !raw}};
    if (t.covariance_enu)
    {
      const TargetFigures f = target_figures(*t.covariance_enu); // the figures `targets` prints
      o["ce90"] = f.ce90;
      o["le90"] = f.le90;
    }
    targets.push_back(std::move(o));
  }
  j["targets"] = std::move(targets);
  return j;
}

viz::SnapshotOptions write_snapshot(
  const LoadedScene& loaded, const SnapshotCommandOptions& o, std::span<const KeptFile> keep)
{
  const viz::SnapshotOptions options = snapshot_options(o);
  const std::filesystem::path out = snapshot_output(o);
  viz::SnapshotStats stats;
  write_file(out, [&](PendingFile& f) { stats = viz::write_snapshot(loaded.scene, options, f.path()); }, keep);
  const viz::SceneData& scene = loaded.scene;
  if (scene.targets_in_session > scene.targets.size())
  {
    std::cout << fmt::format("{}: drew {} of the session's {} targets ({})\n", out.string(), scene.targets.size(),
      scene.targets_in_session, scene.thinned);
  }
  if (o.verbose)
  {
    std::cout << fmt::format("{}: {}x{}, {} targets; scene {:.3f} s, render {:.3f} s, write {:.3f} s; {}, {}\n",
      out.string(), options.size.width, options.size.height, loaded.scene.targets.size(), stats.build_seconds,
      stats.render_seconds, stats.write_seconds, stats.renderer.method, stats.renderer.renderer);
  }
  return options;
}

} // namespace tnav::ops
