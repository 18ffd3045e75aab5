#include <tnav/simulation/simulation.hpp>

#include <tnav/core/calibrate.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/paper.hpp>
#include <tnav/core/batch.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/random.hpp>
#include <tnav/core/time.hpp>

#include <GeographicLib/Math.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <thread>

namespace tnav
{
namespace
{

constexpr double kPi = std::numbers::pi;
const Geodetic kObserver = paper::observer;
constexpr double kReferenceElevation = 1;                     // deg
constexpr double kReferenceSigma = paper::reference_sigma_m;  // m per axis
constexpr double kPositionError = paper::position_error_m;    // m north and east
constexpr double kRangeScaleError = paper::range_scale_error;
constexpr double kHeadingError = paper::heading_error_deg;    // deg
constexpr double kPitchError = paper::pitch_error_deg;        // deg
constexpr double kAttitudePeriod = paper::attitude_error_period_s; // s, of the varying errors

// Which errors a condition switches on.
struct Errors
{
  bool position = false;
  bool range = false;
  bool attitude = false;
  bool varying = false; // attitude errors 0.2 sin(2 pi t / 50), 0.1 sin(...) instead of constant
};

// The boresight's sway while following a moving target.
Attitude sway(double t)
{
  const double s = std::sin(2 * kPi * t / 7);
  return {30 + 7 * s, 2 + 1 * s, 0};
}

double heading_error(const Errors& e, double t)
{
  return !e.attitude ? 0.0 : e.varying ? kHeadingError * std::sin(2 * kPi * t / kAttitudePeriod) : kHeadingError;
}

double pitch_error(const Errors& e, double t)
{
  return !e.attitude ? 0.0 : e.varying ? kPitchError * std::sin(2 * kPi * t / kAttitudePeriod) : kPitchError;
}

// What the unit reports for a shot whose true geometry from the true observer is `truth`.
Observation measure(const Observation& truth, const Errors& e, double dh, double dp, const Vector3& position_error,
  double scale_error)
{
  Observation m = truth;
  if (e.position)
  {
    m.observer = LocalFrame(truth.observer).geodetic(position_error);
  }
  m.attitude.heading += dh;
  m.attitude.pitch += dp;
  if (e.range)
  {
    m.range *= 1 + scale_error;
  }
  return m;
}

Vector3 error_of(const Observation& measured, const TargetFix& truth)
{
  return locate(measured).ecef - truth.ecef;
}

// The true reference point at horizontal distance `distance` and bearing `bearing` from kObserver.
Geodetic reference_at(double distance, double bearing)
{
  const double b = bearing * kPi / 180;
  return LocalFrame(kObserver).geodetic(
    Vector3(distance * std::sin(b), distance * std::cos(b), distance * std::tan(kReferenceElevation * kPi / 180)));
}

// The sighting of `reference` the unit would report, with its known coordinates perturbed.
ReferenceSighting sight_reference(const Geodetic& reference, const Errors& e, double t, const Vector3& position_error,
  double dh, double dp, double scale_error, const Vector3& reference_error)
{
  const Inverse inv = inverse(kObserver, reference);
  const Observation truth{t, kObserver, {inv.azimuth, inv.elevation, 0}, inv.slant_range};
  ReferenceSighting s;
  s.observation = measure(truth, e, dh, dp, position_error, scale_error);
  s.reference = LocalFrame(reference).geodetic(reference_error);
  s.reference_sigma = kReferenceSigma;
  s.name = "R";
  return s;
}

double percentile(std::vector<double> v, double p)
{
  if (v.empty())
  {
    return std::nan("");
  }
  const auto k = static_cast<std::size_t>(std::clamp(p * static_cast<double>(v.size() - 1), 0.0, static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void accumulate(ResidualSummary& s, double heading, double pitch)
{
  s.heading_rms += heading * heading;
  s.pitch_rms += pitch * pitch;
  s.heading_max_abs = std::max(s.heading_max_abs, std::abs(heading));
  s.pitch_max_abs = std::max(s.pitch_max_abs, std::abs(pitch));
}

void finish(ResidualSummary& s, int n)
{
  s.heading_rms = std::sqrt(s.heading_rms / n);
  s.pitch_rms = std::sqrt(s.pitch_rms / n);
}

} // namespace

PaperSimulation simulate_paper(const PaperSimulationOptions& options)
{
  PaperSimulation out;
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> ref_noise(0, kReferenceSigma);
  const auto reference_error = [&] { return Vector3(ref_noise(rng), ref_noise(rng), ref_noise(rng)); };
  const Vector3 position_error(kPositionError, kPositionError, 0);
  const SensorModel model = SensorModel::paper();

  // Figure 3: error against range, the three error budgets, no calibration.
  const std::array<Errors, 3> fig3{Errors{true, false, false}, Errors{true, true, false}, Errors{true, true, true}};
  for (int k = 0; k <= 100; ++k)
  {
    const double t = k;
    const Observation truth{t, kObserver, sway(t), 10.0 * k};
    const TargetFix fix = locate(truth);
    RangeErrorRow row;
    row.range = truth.range;
    for (std::size_t c = 0; c < 3; ++c)
    {
      const Observation m = measure(truth, fig3[c], heading_error(fig3[c], t), pitch_error(fig3[c], t), position_error, kRangeScaleError);
      row.error[c] = error_of(m, fix).norm();
    }
    out.fig3.push_back(row);
  }
  out.fig3_at_1km = out.fig3.back().error;
  {
    const Attitude a = sway(100);
    const double d = 1000;
    out.analytic_fig3_cond3_at_1km = std::hypot(kPositionError, kPositionError) + kRangeScaleError * d +
      d * std::hypot(kHeadingError * kPi / 180 * std::cos(a.pitch * kPi / 180), kPitchError * kPi / 180);
  }

  // Figure 4: calibration residuals, one sighting per epoch, the paper's eq. 38.
  const std::array<Errors, 6> fig4{Errors{false, false, true, false}, Errors{true, true, true, false},
    Errors{true, true, true, false}, Errors{false, false, true, true}, Errors{true, true, true, true},
    Errors{true, true, true, true}};
  const std::array<double, 6> fig4_range{200, 200, 400, 200, 200, 400};
  std::array<std::vector<ReferenceSighting>, 3> varying_sightings;
  std::array<std::vector<std::array<double, 2>>, 3> varying_truth;
  for (int k = 0; k < options.fig4_epochs; ++k)
  {
    const double t = k;
    CalibrationResidualRow row;
    row.time = t;
    row.true_heading_static = kHeadingError;
    row.true_pitch_static = kPitchError;
    row.true_heading_varying = kHeadingError * std::sin(2 * kPi * t / kAttitudePeriod);
    row.true_pitch_varying = kPitchError * std::sin(2 * kPi * t / kAttitudePeriod);
    for (std::size_t c = 0; c < 6; ++c)
    {
      const double dh = heading_error(fig4[c], t);
      const double dp = pitch_error(fig4[c], t);
      const ReferenceSighting s = sight_reference(
        reference_at(fig4_range[c], options.reference_bearing), fig4[c], t, position_error, dh, dp, kRangeScaleError, reference_error());
      const CalibrationResult r = calibrate(std::span(&s, 1), CalibrationMethod::paper, {}, model);
      row.heading_residual[c] = r.calibration.heading_bias - dh;
      row.pitch_residual[c] = r.calibration.pitch_bias - dp;
      accumulate(out.fig4_summary[c], row.heading_residual[c], row.pitch_residual[c]);
      if (c >= 3)
      {
        varying_sightings[c - 3].push_back(s);
        varying_truth[c - 3].push_back({dh, dp});
      }
    }
    out.fig4.push_back(row);
  }
  for (auto& s : out.fig4_summary)
  {
    finish(s, options.fig4_epochs);
  }
  for (std::size_t c = 0; c < 3; ++c)
  {
    // The filter's measurement noise is the reference point's error alone: the observer position
    // and range errors are constant over the run, so no filter can average them away, and
    // counting them as noise would only make it lag.
    const auto track = track_bias(varying_sightings[c], SensorModel{});
    for (std::size_t k = 0; k < track.size(); ++k)
    {
      accumulate(out.fig4_filter_summary[c], track[k].heading_bias_deg - varying_truth[c][k][0],
        track[k].pitch_bias_deg - varying_truth[c][k][1]);
    }
    finish(out.fig4_filter_summary[c], static_cast<int>(track.size()));
  }

  // Figure 5: target error after calibration, calibrating at every epoch from that epoch's
  // reference sighting.
  const std::array<Errors, 3> fig5{Errors{false, false, true}, Errors{true, true, true}, Errors{true, true, true}};
  const std::array<double, 3> fig5_range{400, 400, 200};
  const auto corrected_error = [&](std::size_t c, const Observation& truth) {
    const double t = truth.time;
    const double dh = heading_error(fig5[c], t);
    const double dp = pitch_error(fig5[c], t);
    const ReferenceSighting s = sight_reference(
      reference_at(fig5_range[c], options.reference_bearing), fig5[c], t, position_error, dh, dp, kRangeScaleError, reference_error());
    const CalibrationResult r = calibrate(std::span(&s, 1), CalibrationMethod::paper, {}, model);
    const Observation measured = measure(truth, fig5[c], dh, dp, position_error, kRangeScaleError);
    return error_of(apply(r.calibration, measured), locate(truth)).norm();
  };
  for (int k = 0; k <= 100; ++k)
  {
    const Observation truth{static_cast<double>(k), kObserver, sway(k), 10.0 * k};
    RangeErrorRow row;
    row.range = truth.range;
    for (std::size_t c = 0; c < 3; ++c)
    {
      row.error[c] = corrected_error(c, truth);
    }
    out.fig5.push_back(row);
  }
  for (std::size_t c = 0; c < 3; ++c)
  {
    double sum = 0;
    for (int trial = 0; trial < options.monte_carlo_trials; ++trial)
    {
      const double e = corrected_error(c, Observation{100, kObserver, sway(100), 1000});
      sum += e * e;
    }
    out.fig5_at_1km_rms[c] = std::sqrt(sum / options.monte_carlo_trials);
  }

  // Beyond the paper: the paper's error figures as 1-sigma of random set-ups, a target at 1 km
  // while the boresight sways, and three ways to calibrate.
  std::normal_distribution<double> z;
  std::uniform_real_distribution<double> phase(0, 7);
  std::vector<double> paper_err;
  std::vector<double> exact_err;
  std::vector<double> full_err;
  std::vector<double> none_err;
  const Geodetic r1 = reference_at(400, -15);
  const Geodetic r2 = reference_at(400, 75);
  const Geodetic r_single = reference_at(400, options.reference_bearing);
  const Errors all{true, true, true};
  Unknowns scale_offset;
  scale_offset.scale = true;
  scale_offset.offset = true;
  for (int trial = 0; trial < options.monte_carlo_trials; ++trial)
  {
    const Vector3 pos(kPositionError * z(rng), kPositionError * z(rng), 0);
    const double dh = kHeadingError * z(rng);
    const double dp = kPitchError * z(rng);
    const double scale = kRangeScaleError * z(rng);
    const double t = phase(rng);
    const Observation truth{t, kObserver, sway(t), 1000};
    const TargetFix fix = locate(truth);
    const Observation measured = measure(truth, all, dh, dp, pos, scale);
    none_err.push_back(error_of(measured, fix).norm());
    const ReferenceSighting single = sight_reference(r_single, all, t, pos, dh, dp, scale, reference_error());
    const CalibrationResult paper = calibrate(std::span(&single, 1), CalibrationMethod::paper, {}, model);
    paper_err.push_back(error_of(apply(paper.calibration, measured), fix).norm());
    const CalibrationResult exact = calibrate(std::span(&single, 1), CalibrationMethod::exact, {}, model);
    exact_err.push_back(error_of(apply(exact.calibration, measured), fix).norm());
    const std::array<ReferenceSighting, 2> pair{sight_reference(r1, all, t, pos, dh, dp, scale, reference_error()),
      sight_reference(r2, all, t, pos, dh, dp, scale, reference_error())};
    const CalibrationResult full = calibrate(pair, CalibrationMethod::full, scale_offset, model);
    full_err.push_back(error_of(apply(full.calibration, measured), fix).norm());
  }
  out.beyond = {
    {"uncalibrated", "no calibration", percentile(none_err, 0.5), percentile(none_err, 0.95)},
    {"paper_1ref_400m", "paper eq. 38, one reference at 400 m", percentile(paper_err, 0.5), percentile(paper_err, 0.95)},
    {"exact_1ref_400m", "exact closed form (heading, pitch, scale), one reference at 400 m", percentile(exact_err, 0.5),
      percentile(exact_err, 0.95)},
    {"full_2ref_400m", "full Gauss-Newton (heading, pitch, scale, offset), two references at 400 m, 90 deg apart",
      percentile(full_err, 0.5), percentile(full_err, 0.95)},
  };
  return out;
}

Matrix3 monte_carlo_covariance(const Observation& truth, std::span<const double, 7> variances, std::size_t draws,
  std::uint64_t seed, unsigned threads)
{
  std::array<double, 7> sd{};
  for (std::size_t i = 0; i < 7; ++i)
  {
    sd[i] = std::sqrt(variances[i]);
  }
  // The two range parameters enter only as their sum, constant + proportional * range: one normal
  // with the summed variance has the same distribution.
  const double sd_range = std::sqrt(variances[5] + variances[6] * truth.range * truth.range);
  const double to_deg = 180 / kPi;
  // Each worker draws, locates and accumulates its own chunk, with its own generator (seeded from
  // `seed` and the chunk), in blocks that stay in cache: normals by the ziggurat (random.hpp), the
  // perturbed observations through the column kernel (batch.hpp), whose ENU output is the target
  // from the observer in the observer's frame, the frame of the result. The observer position
  // error is added in that frame, which is exact but for the tilt of the moved observer's frame
  // (|error| / R, 3e-8 rad for 0.2 m).
  constexpr std::size_t kBlock = 1024;
  const std::size_t n_threads = std::clamp<std::size_t>(
    threads != 0 ? threads : std::thread::hardware_concurrency(), 1, std::max<std::size_t>(1, draws / kBlock));
  // The unperturbed target through the same kernel, so that the kernel's rounding cancels.
  const auto enu_of = [](std::span<const double> lat, std::span<const double> lon, std::span<const double> h,
                        std::span<const double> heading, std::span<const double> pitch, std::span<const double> range,
                        std::array<std::vector<double>, 9>& out) {
    const std::size_t n = lat.size();
    const auto col = [n, &out](std::size_t k) { return std::span(out[k].data(), n); };
    const TargetColumns t{col(0), col(1), col(2), col(3), col(4), col(5), col(6), col(7), col(8)};
    locate(ObservationColumns{lat, lon, h, heading, pitch, range}, t, BatchOptions{.threads = 1});
  };
  Vector3 truth_enu;
  {
    std::array<std::vector<double>, 9> out;
    for (auto& c : out)
    {
      c.resize(1);
    }
    const std::array<double, 1> lat{truth.observer.lat};
    const std::array<double, 1> lon{truth.observer.lon};
    const std::array<double, 1> h{truth.observer.h};
    const std::array<double, 1> heading{truth.attitude.heading};
    const std::array<double, 1> pitch{truth.attitude.pitch};
    const std::array<double, 1> range{truth.range};
    enu_of(lat, lon, h, heading, pitch, range, out);
    truth_enu = Vector3(out[6][0], out[7][0], out[8][0]);
  }
  // Per-thread sums of the six products, each on its own cache line.
  struct alignas(64) Sums
  {
    std::array<double, 6> s{};
  };
  std::vector<Sums> partial(n_threads);
  const auto work = [&](std::size_t t) {
    NormalGenerator z(seed * 0x9E3779B97F4A7C15ULL + t);
    const std::size_t begin = draws * t / n_threads;
    const std::size_t end = draws * (t + 1) / n_threads;
    const std::vector<double> lat(kBlock, truth.observer.lat);
    const std::vector<double> lon(kBlock, truth.observer.lon);
    const std::vector<double> h(kBlock, truth.observer.h);
    std::vector<double> heading(kBlock);
    std::vector<double> pitch(kBlock);
    std::vector<double> range(kBlock);
    std::vector<double> normals(6 * kBlock);
    std::array<std::vector<double>, 9> out;
    for (auto& c : out)
    {
      c.resize(kBlock);
    }
    std::array<double, 6> sum{};
    for (std::size_t i = begin; i < end; i += kBlock)
    {
      const std::size_t n = std::min(kBlock, end - i);
      z.fill(std::span(normals.data(), 6 * n));
      const double* g = normals.data();
      for (std::size_t k = 0; k < n; ++k)
      {
        heading[k] = truth.attitude.heading + sd[3] * to_deg * g[3 * n + k];
        pitch[k] = truth.attitude.pitch + sd[4] * to_deg * g[4 * n + k];
        range[k] = truth.range + sd_range * g[5 * n + k];
      }
      const auto first = [n](const std::vector<double>& v) { return std::span(v.data(), n); };
      enu_of(first(lat), first(lon), first(h), first(heading), first(pitch), first(range), out);
      const double* east = out[6].data();
      const double* north = out[7].data();
      const double* up = out[8].data();
      for (std::size_t k = 0; k < n; ++k)
      {
        const double e = east[k] - truth_enu.x() + sd[0] * g[k];
        const double nn = north[k] - truth_enu.y() + sd[1] * g[n + k];
        const double u = up[k] - truth_enu.z() + sd[2] * g[2 * n + k];
        sum[0] += e * e;
        sum[1] += e * nn;
        sum[2] += e * u;
        sum[3] += nn * nn;
        sum[4] += nn * u;
        sum[5] += u * u;
      }
    }
    partial[t].s = sum;
  };
  {
    std::vector<std::jthread> workers;
    for (std::size_t t = 1; t < n_threads; ++t)
    {
      workers.emplace_back(work, t);
    }
    work(0);
  }
  std::array<double, 6> total{};
  for (const Sums& p : partial)
  {
    for (std::size_t k = 0; k < 6; ++k)
    {
      total[k] += p.s[k];
    }
  }
  Matrix3 c;
  c << total[0], total[1], total[2], total[1], total[3], total[4], total[2], total[4], total[5];
  return c / static_cast<double>(draws);
}

SimulatedSurvey simulate_survey(const SurveySimulationOptions& options)
{
  SimulatedSurvey out;
  out.true_errors.heading_bias = kHeadingError;
  out.true_errors.pitch_bias = kPitchError;
  out.true_errors.range_scale = 1 + kRangeScaleError;
  // The correction is true - measured: the GNSS reads 0.2 m east and north of the truth.
  out.true_errors.observer_offset_enu = Vector3(-kPositionError, -kPositionError, 0);
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> z;
  std::uniform_real_distribution<double> u(0, 1);
  const LocalFrame frame(kObserver);
  const Vector3 gnss_bias(kPositionError, kPositionError, 0);
  constexpr double kHeadingNoise = 0.01;
  constexpr double kPitchNoise = 0.01;
  constexpr double kRangeNoise = 0.02;
  constexpr double kGnssNoise = 0.02;
  out.model = SensorModel::paper();
  out.model.heading.sigma = kHeadingNoise;
  out.model.pitch.sigma = kPitchNoise;
  out.model.range.constant.sigma = kRangeNoise;
  out.model.east.sigma = out.model.north.sigma = out.model.up.sigma = kGnssNoise;
  double t = options.start_time;
  // The stations: the paper's observer alone, or a circle about it with neighbours about 500 m
  // apart.
  const int n_stations = std::max(1, options.stations);
  const double radius = n_stations == 1 ? 0.0 : options.baseline / 2 / std::sin(kPi / n_stations);
  for (int k = 0; k < n_stations; ++k)
  {
    const double b = 2 * kPi * k / n_stations;
    out.true_stations.push_back(
      n_stations == 1 ? kObserver : frame.geodetic(Vector3(radius * std::sin(b), radius * std::cos(b), 3.0 * k)));
  }
  out.true_observer = out.true_stations.front();

  const auto shoot = [&](const Geodetic& point, SightingKind kind, const std::string& name, double time, int station) {
    const Geodetic& at = out.true_stations[static_cast<std::size_t>(station)];
    const LocalFrame here(at);
    const Inverse truth = inverse(at, point);
    Sighting s;
    s.kind = kind;
    s.name = name;
    s.observation.time = time;
    const auto k = static_cast<std::size_t>(station);
    const double own_height = k < options.station_height_errors.size() ? options.station_height_errors[k] : 0.0;
    s.observation.observer =
      here.geodetic(gnss_bias + Vector3(0, 0, own_height) + kGnssNoise * Vector3(z(rng), z(rng), z(rng)));
    s.observation.attitude = {GeographicLib::Math::AngNormalize(truth.azimuth + kHeadingError + kHeadingNoise * z(rng)) + 0.0,
      truth.elevation + kPitchError + kPitchNoise * z(rng), 0.5 * z(rng)};
    if (s.observation.attitude.heading < 0)
    {
      s.observation.attitude.heading += 360;
    }
    s.observation.range = truth.slant_range * (1 + kRangeScaleError) + kRangeNoise * z(rng);
    s.line = out.sightings.size() + 2; // its line in observations_csv(), after the header
    if (n_stations > 1)
    {
      s.station = fmt::format("S{}", station + 1);
    }
    out.sightings.push_back(s);
    out.truth.push_back(point);
  };

  // Two reference points, 400 m away, 90 deg apart; their surveyed coordinates are off by 5 cm;
  // shot from the first station.
  const std::array<std::pair<const char*, double>, 2> refs{{{"R1", -15.0}, {"R2", 75.0}}};
  for (const auto& [name, bearing] : refs)
  {
    if (!options.references)
    {
      break;
    }
    const double b = bearing * kPi / 180;
    const Geodetic truth = LocalFrame(out.true_observer)
                             .geodetic(Vector3(400 * std::sin(b), 400 * std::cos(b), 400 * std::tan(kReferenceElevation * kPi / 180)));
    ReferencePoint r;
    r.name = name;
    r.position = LocalFrame(truth).geodetic(kReferenceSigma * Vector3(z(rng), z(rng), z(rng)));
    r.sigma = kReferenceSigma;
    out.references.push_back(r);
    for (int k = 0; k < options.reference_sightings; ++k)
    {
      shoot(truth, SightingKind::reference, name, t, 0);
      t += 2;
    }
  }
  // Static targets within 1 km (of every station); one station shoots each once as it is placed.
  std::vector<Geodetic> targets;
  for (int i = 0; i < options.static_targets; ++i)
  {
    const double bearing = 360.0 * i / std::max(1, options.static_targets) + 20 * u(rng);
    const double distance = n_stations == 1 ? 150 + 850 * u(rng) : 300 + 400 * u(rng);
    const double b = bearing * kPi / 180;
    targets.push_back(frame.geodetic(Vector3(distance * std::sin(b), distance * std::cos(b), -20 + 60 * u(rng))));
    if (n_stations == 1)
    {
      shoot(targets.back(), SightingKind::target, fmt::format("T{:02}", i + 1), t, 0);
      t += 2;
    }
  }
  for (int k = 0; k < n_stations; ++k)
  {
    for (std::size_t i = 0; i < targets.size() && n_stations > 1; ++i)
    {
      for (int n = 0; n < options.shots_per_station; ++n)
      {
        shoot(targets[i], SightingKind::target, fmt::format("T{:02}", i + 1), t, k);
        t += 2;
      }
    }
    // A target driving along a curve about 700 m away: 6 m/s, turning 1 deg per second (from
    // the first station).
    if (k == 0 && options.moving_target)
    {
      Vector3 position(300, 600, 5);
      double course = 100;
      for (int n = 0; n < 60; ++n)
      {
        shoot(frame.geodetic(position), SightingKind::target, "M1", t, 0);
        const double c = course * kPi / 180;
        position += 6.0 * Vector3(std::sin(c), std::cos(c), 0);
        course += 1;
        t += 1;
      }
    }
    t += 300; // the walk to the next station
  }
  return out;
}

std::string observations_csv(std::span<const Sighting> sightings)
{
  const bool stations = std::ranges::any_of(sightings, [](const Sighting& x) { return !x.station.empty(); });
  std::string s = stations ? "time,kind,name,lat,lon,h,heading,pitch,roll,range,station\n"
                           : "time,kind,name,lat,lon,h,heading,pitch,roll,range\n";
  for (const Sighting& x : sightings)
  {
    const Observation& o = x.observation;
    s += fmt::format("{},{},{},{:.10f},{:.10f},{:.4f},{:.6f},{:.6f},{:.3f},{:.4f}", format_time_iso8601(o.time),
      to_string(x.kind), x.name, o.observer.lat, o.observer.lon, o.observer.h, o.attitude.heading, o.attitude.pitch,
      o.attitude.roll, o.range);
    s += stations ? "," + x.station + "\n" : std::string("\n");
  }
  return s;
}

std::string truth_csv(const SimulatedSurvey& survey)
{
  std::string s = "time,kind,name,lat,lon,h\n";
  for (std::size_t i = 0; i < survey.sightings.size() && i < survey.truth.size(); ++i)
  {
    const Sighting& x = survey.sightings[i];
    s += fmt::format("{},{},{},{:.10f},{:.10f},{:.4f}\n", format_time_iso8601(x.observation.time), to_string(x.kind),
      x.name, survey.truth[i].lat, survey.truth[i].lon, survey.truth[i].h);
  }
  return s;
}

std::string references_csv(std::span<const ReferencePoint> references)
{
  std::string s = "name,lat,lon,h,sigma\n";
  for (const ReferencePoint& r : references)
  {
    s += fmt::format("{},{:.10f},{:.10f},{:.4f},{}\n", r.name, r.position.lat, r.position.lon, r.position.h, r.sigma);
  }
  return s;
}

} // namespace tnav
