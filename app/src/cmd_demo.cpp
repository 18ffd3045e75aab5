// tnav demo: the whole workflow on a simulated survey of the paper's scenario, in one command.
//
// Simulate (observer at 45 N 126 E with the paper's unit errors, two reference points 400 m away,
// a dozen static targets within 1 km, one moving target), import into a project file, calibrate
// against the reference points, and show what the calibration bought: each target's error against
// the simulated truth before and after, the calibration report, a snapshot and two plots.

#include "cli.hpp"
#include "progress.hpp"

#include <tnav/ops/calibrate.hpp>
#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/ground.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/scene_source.hpp>
#include <tnav/ops/sensor_options.hpp>
#include <tnav/ops/write_file.hpp>

#include <tnav/core/grid.hpp>
#include <tnav/core/calibrate.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/simulation/simulation.hpp>
#include <tnav/storage/project.hpp>
#include <tnav/viz/plot.hpp>
#include <tnav/viz/render.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <numeric>
#include <system_error>

namespace tnav::app
{
namespace
{

namespace fs = std::filesystem;

constexpr const char* kSession = "demo";

struct DemoOptions
{
  std::string out = "tnav-demo";
  std::uint64_t seed = 1;
  bool pictures = true;
  bool self_calibration = false; ///< three stations, no reference point, --method self
};

void write_text(const fs::path& file, const std::string& text)
{
  ops::write_file(file, [&](ops::PendingFile& f) { f.stream() << text; });
}

/// Error of one located target against its truth, in the ENU frame at the truth.
struct TargetError
{
  double horizontal = 0;
  double vertical = 0; ///< signed: located - true
  double total = 0;
};

TargetError error_of(const Geodetic& located, const Geodetic& truth)
{
  const Vector3 d = LocalFrame(truth).enu(located);
  return {std::hypot(d.x(), d.y()), d.z(), d.norm()};
}

/// One line of the before/after table: a static target, or the moving one summarised (RMS over
/// its shots).
struct DemoRow
{
  std::string name;
  std::size_t shots = 0;
  double range = 0; ///< slant range (metres), mean over the shots
  double before = 0;
  double after = 0;
  double after_horizontal = 0;
  double ce90 = 0;  ///< mean over the shots; NaN when not stored
};

double rms(const std::vector<double>& v)
{
  const double s = std::accumulate(v.begin(), v.end(), 0.0, [](double a, double x) { return a + x * x; });
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

struct DemoResult
{
  std::vector<DemoRow> rows;
  std::vector<double> range_before_x, range_before_y, range_after_y; ///< per static target, by range
  std::vector<double> track_t, track_before, track_after;             ///< moving target per shot
  std::string after_label = "after calibration (full, scale and offset)";
};

DemoResult compare(const SimulatedSurvey& survey, const std::vector<storage::TargetRow>& before,
  const std::vector<storage::TargetRow>& after)
{
  // The project lists targets in observation order, as the simulator made them.
  std::vector<std::size_t> target_index;
  for (std::size_t i = 0; i < survey.sightings.size(); ++i)
  {
    if (survey.sightings[i].kind == SightingKind::target)
    {
      target_index.push_back(i);
    }
  }
  if (before.size() != target_index.size() || after.size() != target_index.size())
  {
    throw Error(fmt::format("demo: the project holds {} and {} targets, the simulation made {}", before.size(),
      after.size(), target_index.size()));
  }
  DemoResult out;
  std::map<std::string, std::vector<std::size_t>> by_name;
  std::vector<std::string> order;
  for (std::size_t k = 0; k < target_index.size(); ++k)
  {
    const std::string& name = survey.sightings[target_index[k]].name;
    if (before[k].name != name || after[k].name != name)
    {
      throw Error(fmt::format("demo: target {} of the project is '{}', the simulation's is '{}'", k + 1, before[k].name, name));
    }
    if (!by_name.contains(name))
    {
      order.push_back(name);
    }
    by_name[name].push_back(k);
  }
  const double t0 = survey.sightings.empty() ? 0 : survey.sightings.front().observation.time;
  std::vector<std::pair<double, std::pair<double, double>>> by_range;
  for (const std::string& name : order)
  {
    const std::vector<std::size_t>& ks = by_name[name];
    std::vector<double> b, a, ah;
    DemoRow row;
    row.name = name;
    row.shots = ks.size();
    double ce90_sum = 0;
    bool ce90_known = true;
    for (std::size_t k : ks)
    {
      const Sighting& s = survey.sightings[target_index[k]];
      const Geodetic& truth = survey.truth[target_index[k]];
      b.push_back(error_of(before[k].position, truth).total);
      const TargetError e = error_of(after[k].position, truth);
      a.push_back(e.total);
      ah.push_back(e.horizontal);
      row.range += s.observation.range / static_cast<double>(ks.size());
      ce90_known = ce90_known && after[k].ce90.has_value();
      ce90_sum += after[k].ce90.value_or(0);
      if (ks.size() > 1 && name.starts_with("M"))
      {
        out.track_t.push_back(s.observation.time - t0);
        out.track_before.push_back(b.back());
        out.track_after.push_back(a.back());
      }
    }
    row.before = rms(b);
    row.after = rms(a);
    row.after_horizontal = rms(ah);
    row.ce90 = ce90_known ? ce90_sum / static_cast<double>(ks.size()) : std::nan("");
    if (!name.starts_with("M"))
    {
      by_range.push_back({row.range, {row.before, row.after}});
    }
    out.rows.push_back(row);
  }
  std::sort(by_range.begin(), by_range.end());
  for (const auto& [range, e] : by_range)
  {
    out.range_before_x.push_back(range);
    out.range_before_y.push_back(e.first);
    out.range_after_y.push_back(e.second);
  }
  return out;
}

void print_table(const DemoResult& r)
{
  std::cout << fmt::format("{:<6} {:>5} {:>8}  {:>12} {:>12}  {:>14} {:>7}\n", "target", "shots", "range m",
    "error before", "error after", "horizontal after", "CE90 m");
  std::vector<double> all_before, all_after, all_horizontal;
  for (const DemoRow& row : r.rows)
  {
    std::cout << fmt::format("{:<6} {:>5} {:>8.1f}  {:>10.3f} m {:>10.3f} m  {:>14.3f} m {:>7}\n", row.name, row.shots,
      row.range, row.before, row.after, row.after_horizontal,
      std::isnan(row.ce90) ? std::string("-") : fmt::format("{:.3f}", row.ce90));
    all_before.push_back(row.before);
    all_after.push_back(row.after);
    all_horizontal.push_back(row.after_horizontal);
  }
  std::cout << fmt::format("{:<6} {:>5} {:>8}  {:>10.3f} m {:>10.3f} m  {:>14.3f} m\n", "RMS", "", "", rms(all_before),
    rms(all_after), rms(all_horizontal));
  std::cout << "(error: 3D distance from the simulated truth; horizontal: its east-north part, which CE90, the "
               "radius holding 90 % of the horizontal error under the calibrated sensor model, bounds; a target "
               "shot several times is shown shot by shot: its errors the RMS of each shot's against the truth at "
               "its time, its CE90 the mean of the shots' own; `tnav targets` gives its adjusted position or, "
               "moving, its latest smoothed fix)\n";
}

void write_pictures(const DemoResult& r, const fs::path& gpkg, const fs::path& dir, std::vector<fs::path>& written)
{
  // The calibrated session as `tnav snapshot demo.gpkg --ellipsoids` draws it.
  ops::SceneRequest request;
  request.source = gpkg.string();
  request.session = kSession;
  request.model = SensorModel::paper(); // a project's covariances are under the session's own model
  ops::LoadedScene loaded = ops::load_scene(request);
  // Over the terrain and imagery the project remembers, as `tnav snapshot` draws them.
  ops::add_scene_ground(loaded.scene, {}, gpkg.string());
  viz::SnapshotOptions snapshot;
  snapshot.scene.view = viz::ViewPreset::iso;
  snapshot.scene.ellipsoids = true;
  const fs::path png = dir / "demo.png";
  ops::write_file(png, [&](ops::PendingFile& f) { (void)viz::write_snapshot(loaded.scene, snapshot, f.path()); });
  written.push_back(png);

  viz::LinePlot by_range;
  by_range.title = "tnav demo: static targets, error against the simulated truth";
  by_range.x_title = "slant range (m)";
  by_range.y_title = "3D position error (m)";
  // One mark a target: the targets are separate things, so nothing joins them.
  by_range.series = {
    {"before calibration (paper's unit errors)", r.range_before_x, r.range_before_y, viz::PlotStyle::points},
    {r.after_label, r.range_before_x, r.range_after_y, viz::PlotStyle::points}};
  const fs::path errors_png = dir / "demo-errors.png";
  ops::write_file(errors_png, [&](ops::PendingFile& f) { viz::write_line_plot(by_range, f.path()); });
  written.push_back(errors_png);

  if (!r.track_t.empty())
  {
    viz::LinePlot track;
    track.title = "tnav demo: moving target M1, error per shot";
    track.x_title = "time since the first shot (s)";
    track.y_title = "3D position error (m)";
    track.series = {{"before calibration", r.track_t, r.track_before}, {"after calibration", r.track_t, r.track_after}};
    const fs::path track_png = dir / "demo-track.png";
    ops::write_file(track_png, [&](ops::PendingFile& f) { viz::write_line_plot(track, f.path()); });
    written.push_back(track_png);
  }
}

void run_demo(const DemoOptions& o)
{
  const fs::path dir(o.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
  {
    throw Error(fmt::format("{}: cannot create the output directory ({})", dir.string(),
      ec ? ec.message() : "a file of that name is in the way"));
  }

  // 1. Simulate.
  Progress progress("demo: simulating a survey");
  const auto say = [&progress](const std::string& text) { progress.without_line([&text] { std::cout << text << std::flush; }); };
  SurveySimulationOptions simulation;
  simulation.seed = o.seed;
  if (o.self_calibration)
  {
    // Three stations about 500 m apart, six targets shot three times from each, no reference point.
    simulation.stations = 3;
    simulation.static_targets = 6;
    simulation.references = false;
  }
  const SimulatedSurvey survey = simulate_survey(simulation);
  const fs::path obs_csv = dir / "demo-observations.csv";
  const fs::path ref_csv = dir / "demo-references.csv";
  write_text(obs_csv, observations_csv(survey.sightings));
  write_text(ref_csv, references_csv(survey.references));
  const fs::path truth_file = dir / "demo-truth.csv";
  write_text(truth_file, truth_csv(survey));
  say(fmt::format("1. simulated a survey of the paper's scenario (seed {}): {} shots from {} station(s), {} reference "
                  "points\n",
    o.seed, survey.sightings.size(), survey.true_stations.size(), survey.references.size()));
  say(fmt::format("   the unit's true errors: heading {:+.3f} deg, pitch {:+.3f} deg, range scale {:.5f}, "
                           "GNSS offset E {:+.3f} N {:+.3f} m\n",
    survey.true_errors.heading_bias, survey.true_errors.pitch_bias, survey.true_errors.range_scale,
    -survey.true_errors.observer_offset_enu.x(), -survey.true_errors.observer_offset_enu.y()));

  // 2. Import into a fresh project, built beside the final name and moved there when complete, so
  //    an earlier demo.gpkg is replaced whole or not at all.
  const fs::path gpkg = dir / "demo.gpkg";
  const fs::path partial = dir / "demo.gpkg.partial";
  fs::remove(partial, ec);
  fs::remove(fs::path(partial.string() + "-journal"), ec);
  DemoResult result;
  CalibrationResult calibration;
  std::string unobservable;
  try
  {
    storage::Project project = storage::Project::create(partial, storage::CreateOptions{.name = "tnav demo"});
    storage::ImportOptions import;
    import.session = kSession;
    import.source = obs_csv.string();
    import.references_source = ref_csv.string();
    import.sensor_model = survey.model;
    progress.phase("demo: importing into the project file");
    const storage::ImportResult imported = project.import(survey.sightings, survey.references, import);
    say(fmt::format("2. imported {} observations ({} targets) and {} reference points into session '{}'\n",
      imported.observations, imported.targets, imported.references, kSession));
    {
      // The one grid of the session (ops with_session_crs, as targets, export and the viewer show it).
      const storage::SessionInfo info = project.session(std::string(kSession));
      const SessionGrid grid = session_grid(info.origin);
      say(fmt::format("   grid: UTM zone {} for every target of the session (the zone of its origin, {:.6f} N "
                      "{:.6f} E; {} with EGM96 heights; 126 E is the boundary of zones 51N and 52N)\n",
        grid.zone_name(), info.origin.lat, info.origin.lon, grid.crs_code()));
    }
    progress.phase("demo: calibrating");
    const std::vector<storage::TargetRow> before = project.targets(std::string(kSession));

    // 3. Calibrate against the reference points, as `tnav calibrate --method full --estimate
    // scale,offset` does, under the simulated unit's model.
    // With --self-calibration, as `tnav calibrate --method self --estimate scale` does.
    Unknowns unknowns;
    unknowns.scale = true;
    unknowns.offset = !o.self_calibration;
    const ops::SessionCalibration c = ops::calibrate_session(project, std::string(kSession),
      o.self_calibration ? CalibrationMethod::self : CalibrationMethod::full, unknowns, survey.model);
    calibration = c.result;
    unobservable = c.extra.value("unobservable", std::string());
    const std::vector<storage::TargetRow> after = project.targets(std::string(kSession));
    result = compare(survey, before, after);
    if (o.self_calibration)
    {
      result.after_label = "after self-calibration (no reference point)";
    }
  }
  catch (...)
  {
    // The project is closed (it went out of scope): leave nothing half-made behind.
    fs::remove(partial, ec);
    throw;
  }
  fs::rename(partial, gpkg, ec);
  if (ec)
  {
    throw Error(fmt::format("{}: cannot move the finished project to {} ({})", partial.string(), gpkg.string(), ec.message()));
  }
  progress.done();
  if (o.self_calibration)
  {
    std::cout << fmt::format("3. self-calibrated session '{}' without a reference point, from the targets shot from "
                             "every station (method self, estimating heading, pitch and range scale):\n\n",
      kSession);
  }
  else
  {
    std::cout << fmt::format("3. calibrated session '{}' against its reference points (method full, estimating "
                             "heading, pitch, range scale and GNSS offset):\n\n",
      kSession);
  }
  ops::print_report(calibration);
  std::cout << "\n";
  print_table(result);
  if (o.self_calibration)
  {
    std::cout << fmt::format("not seen by the self-calibration: {}; the simulated one is {:.3f} m, which the errors "
                             "after hold\n",
      unobservable, survey.true_errors.observer_offset_enu.norm());
  }

  // 4. A synthetic ground under the survey (a height model with a few hills, an image), which the
  //    project remembers: its snapshot, `tnav view` and `tnav report` show them.
  const fs::path dem = dir / "demo-dem.tif";
  const fs::path imagery = dir / "demo-imagery.tif";
  {
    ops::SceneRequest request;
    request.source = gpkg.string();
    request.session = kSession;
    ops::write_synthetic_ground(ops::load_scene(request).scene, dem, imagery);
    storage::Project project = storage::Project::open(gpkg, storage::OpenMode::read_write);
    ops::GroundOptions ground;
    ground.terrain = dem.string();
    ground.imagery = imagery.string();
    ground.heights = "geoid";
    ops::remember_ground(project, ground);
  }
  std::vector<fs::path> written{gpkg, obs_csv, ref_csv, truth_file, dem, imagery};
  if (o.pictures)
  {
    Progress rendering("demo: rendering the snapshot and the plots");
    try
    {
      write_pictures(result, gpkg, dir, written);
    }
    catch (const viz::RenderError& e)
    {
      rendering.done();
      std::cerr << fmt::format("tnav: warning: no pictures: {}\n", e.what());
    }
  }
  std::cout << "\nwrote:\n";
  for (const fs::path& f : written)
  {
    std::cout << "  " << f.string() << "\n";
  }
  std::cout << fmt::format("\nnext: tnav targets {0} --session {1}; tnav measure {0} T01 T02 --session {1}; "
                           "tnav view {0}; ogrinfo {0}\n",
    gpkg.string(), kSession);
}

} // namespace

void add_demo(CLI::App& app)
{
  auto opts = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand("demo",
    "Simulate a survey of the paper's scenario, import it into a project file, calibrate it, and show each "
    "target's error before and after, with a snapshot and plots");
  cmd->add_option("--out", opts->out, "Directory to write demo.gpkg, the CSVs and the pictures to (created if needed)")
    ->type_name("DIR")
    ->capture_default_str();
  cmd->add_option("--seed", opts->seed, "Seed of the simulation")->capture_default_str();
  cmd->add_flag("!--no-pictures", opts->pictures, "Skip the snapshot and the plots");
  cmd->add_flag("--self-calibration", opts->self_calibration,
    "Three stations about 500 m apart and no reference point: calibrate with --method self from six targets shot "
    "from every station");
  cmd->callback([opts] { run_demo(*opts); });
}

} // namespace tnav::app
