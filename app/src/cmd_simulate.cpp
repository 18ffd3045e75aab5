// tnav simulate paper: the paper's figures 3, 4 and 5 from tnav's own positioning and calibration.

#include "cli.hpp"
#include "progress.hpp"

#include <tnav/ops/output.hpp>
#include <tnav/ops/write_file.hpp>

#include <tnav/core/error.hpp>
#include <tnav/simulation/simulation.hpp>
#include <tnav/viz/plot.hpp>

#include <fmt/format.h>
#include <fmt/os.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct SimulateOptions
{
  std::string scenario;
  std::string out;
  std::uint64_t seed = 1;
  int trials = 2000;
  std::string plot_size = "1000x650";
  bool no_plots = false;
  double reference_bearing = 10;
  bool json = false;
  int stations = 1;
  bool no_references = false;
  int seeds = 200;
  double baseline = 500;
  std::vector<double> station_height_errors;
};

// Writes `text` to `dir/name` through ops::write_file: an interrupted run never leaves a
// half-written file under the final name.
void write_file(const std::filesystem::path& dir, const std::string& name, const std::string& text)
{
  ops::write_file(dir / name, [&](ops::PendingFile& f) { f.stream() << text; });
}

std::string fig3_csv(const std::vector<RangeErrorRow>& rows, const char* what)
{
  std::string s = fmt::format("range_m,cond1_{0}_m,cond2_{0}_m,cond3_{0}_m\n", what);
  for (const RangeErrorRow& r : rows)
  {
    s += fmt::format("{},{:.9g},{:.9g},{:.9g}\n", r.range, r.error[0], r.error[1], r.error[2]);
  }
  return s;
}

std::string fig4_csv(const std::vector<CalibrationResidualRow>& rows)
{
  std::string s = "time_s,true_heading_error_static_deg,true_pitch_error_static_deg,true_heading_error_varying_deg,"
                  "true_pitch_error_varying_deg";
  for (int c = 1; c <= 6; ++c)
  {
    s += fmt::format(",cond{0}_heading_residual_deg,cond{0}_pitch_residual_deg", c);
  }
  s += '\n';
  for (const CalibrationResidualRow& r : rows)
  {
    s += fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g}", r.time, r.true_heading_static, r.true_pitch_static,
      r.true_heading_varying, r.true_pitch_varying);
    for (std::size_t c = 0; c < 6; ++c)
    {
      s += fmt::format(",{:.9g},{:.9g}", r.heading_residual[c], r.pitch_residual[c]);
    }
    s += '\n';
  }
  return s;
}

// The paper's conditions (docs/method.md section 8), as the plots' legends name them.
constexpr std::array<const char*, 3> kFig3Conditions{"1: observer position 0.2 m N and E",
  "2: + LDS 0.15 % of range", "3: + heading 0.2 deg, pitch 0.1 deg"};
constexpr std::array<const char*, 6> kFig4Conditions{"1: attitude + reference error, d_oR 200 m",
  "2: all errors, d_oR 200 m", "3: all errors, d_oR 400 m", "4: as 1, errors varying in time",
  "5: as 2, varying", "6: as 3, varying"};
constexpr std::array<const char*, 3> kFig5Conditions{"1: attitude + reference error, d_oR 400 m",
  "2: all errors, d_oR 400 m", "3: all errors, d_oR 200 m"};

viz::LinePlot range_plot(const std::vector<RangeErrorRow>& rows, const std::string& title,
  const std::array<const char*, 3>& conditions)
{
  viz::LinePlot plot;
  plot.title = title;
  plot.x_title = "target range d (m)";
  plot.y_title = "target position error (m)";
  for (std::size_t c = 0; c < 3; ++c)
  {
    viz::PlotSeries s;
    s.name = conditions[c];
    for (const RangeErrorRow& r : rows)
    {
      s.x.push_back(r.range);
      s.y.push_back(r.error[c]);
    }
    plot.series.push_back(std::move(s));
  }
  return plot;
}

viz::LinePlot residual_plot(const std::vector<CalibrationResidualRow>& rows, bool heading)
{
  viz::LinePlot plot;
  plot.title = fmt::format("Fig. 4: {} calibration residual (estimated - true)", heading ? "heading" : "pitch");
  plot.x_title = "time t (s)";
  plot.y_title = fmt::format("{} residual (deg)", heading ? "heading" : "pitch");
  for (std::size_t c = 0; c < 6; ++c)
  {
    viz::PlotSeries s;
    s.name = kFig4Conditions[c];
    for (const CalibrationResidualRow& r : rows)
    {
      s.x.push_back(r.time);
      s.y.push_back(heading ? r.heading_residual[c] : r.pitch_residual[c]);
    }
    plot.series.push_back(std::move(s));
  }
  // Room above the curves for the legend of six conditions (top left).
  double lo = 0;
  double hi = 0;
  for (const viz::PlotSeries& s : plot.series)
  {
    for (const double y : s.y)
    {
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
  }
  if (hi > lo)
  {
    plot.y_range = std::array<double, 2>{lo, hi + 0.8 * (hi - lo)};
  }
  return plot;
}

// One PNG per figure (fig4 as two: heading and pitch), each written beside and renamed.
std::vector<std::filesystem::path> write_plots(const PaperSimulation& sim, const std::filesystem::path& dir,
  viz::ImageSize size)
{
  const std::vector<std::pair<std::string, viz::LinePlot>> plots{
    {"fig3.png", range_plot(sim.fig3, "Fig. 3: target position error against range", kFig3Conditions)},
    {"fig4.png", residual_plot(sim.fig4, true)},
    {"fig4_pitch.png", residual_plot(sim.fig4, false)},
    {"fig5.png", range_plot(sim.fig5, "Fig. 5: target position error after calibration", kFig5Conditions)},
  };
  std::vector<std::filesystem::path> written;
  for (const auto& [name, plot] : plots)
  {
    ops::write_file(dir / name, [&](ops::PendingFile& f) { viz::write_line_plot(plot, f.path(), size); });
    written.push_back(dir / name);
  }
  return written;
}

nlohmann::ordered_json summary_json(const PaperSimulation& sim, const SimulateOptions& o, double seconds)
{
  nlohmann::ordered_json j;
  for (std::size_t c = 0; c < 3; ++c)
  {
    j["fig3"][fmt::format("cond{}", c + 1)] = {{"error_at_1km_m", sim.fig3_at_1km[c]}};
  }
  j["fig3"]["cond3"]["section4_formula_at_1km_m"] = sim.analytic_fig3_cond3_at_1km;
  for (std::size_t c = 0; c < 6; ++c)
  {
    const ResidualSummary& s = sim.fig4_summary[c];
    auto& cond = j["fig4"][fmt::format("cond{}", c + 1)];
    cond = {{"heading_residual_rms_deg", s.heading_rms}, {"pitch_residual_rms_deg", s.pitch_rms},
      {"heading_residual_max_abs_deg", s.heading_max_abs}, {"pitch_residual_max_abs_deg", s.pitch_max_abs}};
    if (c >= 3)
    {
      const ResidualSummary& f = sim.fig4_filter_summary[c - 3];
      cond["kalman_heading_residual_rms_deg"] = f.heading_rms;
      cond["kalman_pitch_residual_rms_deg"] = f.pitch_rms;
    }
  }
  for (std::size_t c = 0; c < 3; ++c)
  {
    j["fig5"][fmt::format("cond{}", c + 1)] = {
      {"error_at_1km_m", sim.fig5_at_1km_rms[c]}, {"error_at_1km_this_run_m", sim.fig5.back().error[c]}};
  }
  for (const BeyondFigure& b : sim.beyond)
  {
    j["beyond"][b.name] = {{"error_at_1km_p50_m", b.p50}, {"error_at_1km_p95_m", b.p95}, {"method", b.method}};
  }
  j["run"] = {{"seed", o.seed}, {"monte_carlo_trials", o.trials}, {"reference_bearing_deg", o.reference_bearing},
    {"seconds", seconds}};
  return j;
}

void print_table(const PaperSimulation& sim)
{
  std::string t = "tnav simulate paper: the paper's figures from tnav's own code\n\n";
  t += fmt::format("{:<58} {:>14} {:>10}\n", "figure, condition, quantity", "paper", "tnav");
  const auto row = [&t](const std::string& what, const std::string& paper, double value) {
    t += fmt::format("{:<58} {:>14} {:>10.4f}\n", what, paper, value);
  };
  row("fig 3 cond 1 (position error) at 1 km, m", "0.283", sim.fig3_at_1km[0]);
  row("fig 3 cond 2 (+ LDS 0.15 %) at 1 km, m", "about 1.7", sim.fig3_at_1km[1]);
  row("fig 3 cond 3 (+ attitude) at 1 km, m", "about 4.4", sim.fig3_at_1km[2]);
  const char* paper_heading[6] = {"< 0.02", "about 0.07", "about 0.04", "< 0.02", "about 0.07", "about 0.04"};
  const char* paper_pitch[6] = {"< 0.02", "about 0.01", "about 0.005", "< 0.02", "about 0.01", "about 0.005"};
  for (std::size_t c = 0; c < 6; ++c)
  {
    row(fmt::format("fig 4 cond {} heading residual RMS, deg", c + 1), paper_heading[c], sim.fig4_summary[c].heading_rms);
    row(fmt::format("fig 4 cond {} pitch residual RMS, deg", c + 1), paper_pitch[c], sim.fig4_summary[c].pitch_rms);
  }
  for (std::size_t c = 0; c < 3; ++c)
  {
    row(fmt::format("fig 4 cond {} heading, Kalman over all epochs, deg", c + 4), "-", sim.fig4_filter_summary[c].heading_rms);
  }
  row("fig 5 cond 1 (attitude + reference, 400 m) at 1 km, m", "small", sim.fig5_at_1km_rms[0]);
  row("fig 5 cond 2 (all errors, reference 400 m) at 1 km, m", "< 2", sim.fig5_at_1km_rms[1]);
  row("fig 5 cond 3 (all errors, reference 200 m) at 1 km, m", "< 2, > cond 2", sim.fig5_at_1km_rms[2]);
  for (const BeyondFigure& b : sim.beyond)
  {
    row(fmt::format("beyond {} p95 at 1 km, m", b.name), b.name == "full_2ref_400m" ? "< 0.5" : "-", b.p95);
  }
  std::cout << t;
}

std::filesystem::path output_directory(const std::string& out)
{
  const std::filesystem::path dir(out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
  {
    throw Error(fmt::format("{}: cannot create the output directory{}", out, ec ? ": " + ec.message() : ""));
  }
  return dir;
}

void run_survey(const SimulateOptions& o)
{
  const std::filesystem::path dir = output_directory(o.out);
  SurveySimulationOptions options;
  options.seed = o.seed;
  options.stations = o.stations;
  options.references = !o.no_references;
  options.baseline = o.baseline;
  if (o.station_height_errors.size() > static_cast<std::size_t>(o.stations))
  {
    throw UsageError(fmt::format("--station-height-errors: {} values for {} station(s) (expected at most one per "
                                 "station, --stations N)",
      o.station_height_errors.size(), o.stations));
  }
  options.station_height_errors = o.station_height_errors;
  if (o.stations > 1)
  {
    options.static_targets = 6; // common targets, each shot three times from every station
  }
  Progress progress("simulate survey");
  const SimulatedSurvey survey = simulate_survey(options);
  progress.done();
  write_file(dir, "obs.csv", observations_csv(survey.sightings));
  write_file(dir, "ref.csv", references_csv(survey.references));
  write_file(dir, "truth.csv", truth_csv(survey));
  const Calibration& e = survey.true_errors;
  const nlohmann::ordered_json j{{"observations", (dir / "obs.csv").string()}, {"references", (dir / "ref.csv").string()},
    {"truth", (dir / "truth.csv").string()}, {"sightings", survey.sightings.size()},
    {"stations", survey.true_stations.size()}, {"reference_points", survey.references.size()},
    {"true_errors", {{"heading_bias_deg", e.heading_bias}, {"pitch_bias_deg", e.pitch_bias}, {"range_scale", e.range_scale},
                      {"observer_offset_enu_m", ops::json_array(e.observer_offset_enu)},
                      {"station_height_errors_m", o.station_height_errors}}}};
  if (o.json)
  {
    ops::print_json(j);
    return;
  }
  std::cout << fmt::format("wrote {} sightings from {} station(s) to {}, the reference points to {} and the truth to {}\n"
                           "the unit's true errors: heading {:+.3f} deg, pitch {:+.3f} deg, range scale {:.4f}, "
                           "observer offset E {:+.2f} N {:+.2f} m\n",
    survey.sightings.size(), survey.true_stations.size(), (dir / "obs.csv").string(), (dir / "ref.csv").string(), (dir / "truth.csv").string(),
    e.heading_bias, e.pitch_bias, e.range_scale, e.observer_offset_enu.x(), e.observer_offset_enu.y());
}

nlohmann::ordered_json figures_json(const StudyFigures& f)
{
  return {{"heading_error_rms_deg", f.heading_rms}, {"pitch_error_rms_deg", f.pitch_rms},
    {"range_scale_error_rms", f.scale_rms}, {"heading_sigma_deg", f.heading_sigma}, {"pitch_sigma_deg", f.pitch_sigma},
    {"range_scale_sigma", f.scale_sigma}, {"within_fraction", f.within},
    {"target_error_less_common_gnss_rms_m", f.target_rms}, {"target_error_less_common_gnss_p95_m", f.target_p95},
    {"target_error_less_common_gnss_max_m", f.target_max},
    {"target_error_less_common_gnss_horizontal_max_m", f.target_horizontal_max},
    {"target_error_less_common_gnss_vertical_max_m", f.target_vertical_max}, {"target_error_total_rms_m", f.target_total_rms}};
}

// tnav simulate selfcal: self-calibration over many seeds, beside a reference point.
void run_selfcal(const SimulateOptions& o)
{
  const std::filesystem::path dir = output_directory(o.out);
  SelfCalibrationStudyOptions options;
  options.first_seed = o.seed;
  options.seeds = o.seeds;
  options.stations = o.stations == 1 ? 3 : o.stations;
  options.baseline = o.baseline;
  Progress progress(fmt::format("simulate selfcal: {} seeds", o.seeds));
  const SelfCalibrationStudy study = study_self_calibration(options);
  progress.done();
  nlohmann::ordered_json j{{"seeds", study.seeds}, {"first_seed", o.seed}, {"stations", options.stations},
    {"baseline_m", options.baseline}, {"refused", study.refused}, {"refusal", study.refusal},
    {"self", figures_json(study.self)}, {"reference_400m_5cm", figures_json(study.reference)}};
  write_file(dir, "selfcal.json", j.dump(2) + "\n");
  if (o.json)
  {
    ops::print_json(j);
    return;
  }
  std::string t = fmt::format("tnav simulate selfcal: {} seeds, {} stations {:.0f} m apart, 6 common targets shot 3 "
                              "times from each, no reference point; beside it, the first station against one "
                              "reference point 400 m away good to 5 cm (full, with the scale)\n\n",
    study.seeds, options.stations, options.baseline);
  if (study.refused > 0)
  {
    t += fmt::format("refused {} of {} seeds: {}\n\n", study.refused, study.seeds, study.refusal);
  }
  t += fmt::format("{:<52} {:>12} {:>12}\n", "figure over the seeds", "self", "reference");
  const auto row = [&t](const std::string& what, double a, double b, int digits) {
    t += fmt::format("{:<52} {:>12.{}f} {:>12.{}f}\n", what, a, digits, b, digits);
  };
  const StudyFigures& a = study.self;
  const StudyFigures& b = study.reference;
  row("heading bias error RMS, deg", a.heading_rms, b.heading_rms, 5);
  row("heading bias sigma (estimated, RMS), deg", a.heading_sigma, b.heading_sigma, 5);
  row("pitch bias error RMS, deg", a.pitch_rms, b.pitch_rms, 5);
  row("pitch bias sigma (estimated, RMS), deg", a.pitch_sigma, b.pitch_sigma, 5);
  row("range scale error RMS", a.scale_rms, b.scale_rms, 6);
  row("range scale sigma (estimated, RMS)", a.scale_sigma, b.scale_sigma, 6);
  row("seeds within 0.02 deg and 3e-4, fraction", a.within, b.within, 3);
  row("target error less the common GNSS error, RMS, m", a.target_rms, b.target_rms, 3);
  row("target error less the common GNSS error, p95, m", a.target_p95, b.target_p95, 3);
  row("target error less the common GNSS error, max, m", a.target_max, b.target_max, 3);
  row("  its horizontal part, max, m", a.target_horizontal_max, b.target_horizontal_max, 3);
  row("  its vertical part, max, m", a.target_vertical_max, b.target_vertical_max, 3);
  row("target error (total), RMS, m", a.target_total_rms, b.target_total_rms, 3);
  std::cout << t << fmt::format("\nwrote {}\n", (dir / "selfcal.json").string());
}

void run_simulate(const SimulateOptions& o)
{
  if (o.scenario == "survey")
  {
    run_survey(o);
    return;
  }
  if (o.scenario == "selfcal")
  {
    run_selfcal(o);
    return;
  }
  viz::ImageSize plot_size;
  try
  {
    plot_size = viz::parse_image_size(o.plot_size, "--plot-size");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
  const std::filesystem::path dir = output_directory(o.out);
  const auto start = std::chrono::steady_clock::now();
  PaperSimulationOptions options;
  options.seed = o.seed;
  options.monte_carlo_trials = o.trials;
  options.reference_bearing = o.reference_bearing;
  Progress progress(fmt::format("simulate paper: {} Monte Carlo trials", o.trials));
  const PaperSimulation sim = simulate_paper(options);
  progress.done();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::ordered_json summary = summary_json(sim, o, seconds);
  write_file(dir, "fig3.csv", fig3_csv(sim.fig3, "error"));
  write_file(dir, "fig4.csv", fig4_csv(sim.fig4));
  write_file(dir, "fig5.csv", fig3_csv(sim.fig5, "error_after_calibration"));
  write_file(dir, "summary.json", summary.dump(2) + "\n");
  std::vector<std::filesystem::path> plots;
  if (!o.no_plots)
  {
    plots = write_plots(sim, dir, plot_size);
  }
  if (o.json)
  {
    nlohmann::ordered_json printed = summary;
    printed["plots"] = nlohmann::ordered_json::array();
    for (const std::filesystem::path& p : plots)
    {
      printed["plots"].push_back(p.string());
    }
    ops::print_json(printed);
    return;
  }
  print_table(sim);
  std::cout << fmt::format("\nwrote fig3.csv, fig4.csv, fig5.csv and summary.json to {} ({:.2f} s, seed {})\n",
    dir.string(), seconds, o.seed);
  for (const std::filesystem::path& p : plots)
  {
    std::cout << fmt::format("plot: {}\n", p.string());
  }
}

} // namespace

void add_simulate(CLI::App& app)
{
  auto opts = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand("simulate",
    "Run a simulation: 'paper' reproduces the paper's figures 3, 4 and 5; 'survey' writes a simulated survey "
    "(obs.csv, ref.csv, truth.csv); 'selfcal' self-calibrates simulated multi-station surveys over many seeds");
  cmd->add_option("scenario", opts->scenario, "The simulation to run: paper, survey or selfcal")
    ->required()
    ->check(CLI::IsMember({"paper", "survey", "selfcal"}));
  cmd->add_option("--out", opts->out, "Output directory (paper: a CSV and a PNG per figure, and summary.json)")
    ->type_name("DIR")
    ->required();
  cmd->add_option("--seed", opts->seed, "Seed of the random draws (the run is deterministic for a seed)")->type_name("N");
  cmd->add_option("--trials", opts->trials, "Monte Carlo trials for the figures at 1 km")
    ->type_name("N")
    ->check(CLI::Range(10, 10'000'000));
  cmd->add_option("--reference-bearing", opts->reference_bearing,
       "Bearing of the reference point in figures 4 and 5 (degrees from north; the paper does not give it)")
    ->type_name("DEG")
    ->check(CLI::Range(-360.0, 360.0));
  cmd->add_option("--plot-size", opts->plot_size, "paper: size of the figures' PNGs (default 1000x650)")
    ->type_name("WxH");
  cmd->add_flag("--no-plots", opts->no_plots, "paper: leave out the PNGs (they need an off-screen OpenGL context)");
  cmd->add_flag("--json", opts->json, "Print summary.json instead of the table");
  cmd->add_option("--stations", opts->stations,
       "survey: observer stations, about 500 m apart; with more than one, six static targets are each shot three "
       "times from every station (obs.csv gets a station column): a survey to calibrate with --method self")
    ->type_name("N")
    ->check(CLI::Range(1, 12));
  cmd->add_option("--seeds", opts->seeds, "selfcal: surveys simulated (seeds --seed, --seed + 1, ...)")
    ->type_name("N")
    ->check(CLI::Range(1, 100'000));
  cmd->add_option("--baseline", opts->baseline, "survey, selfcal: distance between neighbouring stations (metres)")
    ->type_name("M")
    ->check(CLI::Range(0.0, 5000.0));
  cmd->add_option("--station-height-errors", opts->station_height_errors,
       "survey: each station's own GNSS height error, measured - true (metres, comma-separated, S1 first; the "
       "stations beyond the list have none): a survey for calibrate --method self --estimate offset-up")
    ->type_name("H,H,...")
    ->delimiter(',');
  cmd->add_flag("--no-references", opts->no_references,
    "survey: no reference points and no reference sightings (ref.csv has the header only)");
  cmd->callback([opts] { run_simulate(*opts); });
}

} // namespace tnav::app
