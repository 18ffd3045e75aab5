// study_self_calibration: self-calibration over many seeds, beside a reference point.

#include <tnav/simulation/simulation.hpp>

#include <tnav/core/calibrate.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/self_calibrate.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace tnav
{
namespace
{

struct Tally
{
  std::vector<double> dh, dp, dk, sh, sp, sk, target, total;
  double horizontal_max = 0, vertical_max = 0;
  int within = 0;

  void add(const CalibrationResult& r, const Calibration& truth)
  {
    dh.push_back(r.calibration.heading_bias - truth.heading_bias);
    dp.push_back(r.calibration.pitch_bias - truth.pitch_bias);
    dk.push_back(r.calibration.range_scale - truth.range_scale);
    sh.push_back(r.sigma_of("heading_bias_deg"));
    sp.push_back(r.sigma_of("pitch_bias_deg"));
    sk.push_back(r.sigma_of("range_scale"));
    within += std::abs(dh.back()) < 0.02 && std::abs(dp.back()) < 0.02 && std::abs(dk.back()) < 3e-4 ? 1 : 0;
  }
  // A target's estimate against its truth: `offset` is the GNSS error common to every station
  // (the correction, true - measured).
  void add_target(const Geodetic& estimate, const Geodetic& truth, const Vector3& offset)
  {
    const Vector3 e = LocalFrame(truth).enu(estimate);
    total.push_back(e.norm());
    const Vector3 less = e + offset;
    target.push_back(less.norm());
    horizontal_max = std::max(horizontal_max, less.head<2>().norm());
    vertical_max = std::max(vertical_max, std::abs(less.z()));
  }

  static double rms(const std::vector<double>& v)
  {
    double s = 0;
    for (const double x : v)
    {
      s += x * x;
    }
    return v.empty() ? std::nan("") : std::sqrt(s / static_cast<double>(v.size()));
  }

  [[nodiscard]] StudyFigures figures() const
  {
    StudyFigures f;
    f.heading_rms = rms(dh);
    f.pitch_rms = rms(dp);
    f.scale_rms = rms(dk);
    f.heading_sigma = rms(sh);
    f.pitch_sigma = rms(sp);
    f.scale_sigma = rms(sk);
    f.within = dh.empty() ? 0 : within / static_cast<double>(dh.size());
    std::vector<double> sorted = target;
    std::ranges::sort(sorted);
    f.target_rms = rms(target);
    f.target_p95 = sorted.empty() ? std::nan("") : sorted[sorted.size() * 95 / 100];
    f.target_max = sorted.empty() ? std::nan("") : sorted.back();
    f.target_total_rms = rms(total);
    f.target_horizontal_max = horizontal_max;
    f.target_vertical_max = vertical_max;
    return f;
  }
};

} // namespace

SelfCalibrationStudy study_self_calibration(const SelfCalibrationStudyOptions& options)
{
  SelfCalibrationStudy out;
  Tally self;
  Tally reference;
  const Unknowns scale{.scale = true};
  for (int k = 0; k < options.seeds; ++k)
  {
    SurveySimulationOptions o;
    o.seed = options.first_seed + static_cast<std::uint64_t>(k);
    o.stations = options.stations;
    o.baseline = options.baseline;
    o.static_targets = 6;
    o.moving_target = false;
    o.references = false;
    const SimulatedSurvey survey = simulate_survey(o);
    std::map<std::string, std::int64_t> station;
    std::vector<SelfShot> shots;
    for (const Sighting& s : survey.sightings)
    {
      const auto it = station.try_emplace(s.station, static_cast<std::int64_t>(station.size() + 1)).first;
      shots.push_back({s.observation, s.name, it->second, s.line});
    }
    ++out.seeds;
    try
    {
      const SelfCalibration c = self_calibrate(shots, {}, scale, survey.model);
      self.add(c.result, survey.true_errors);
      for (const SelfTarget& t : c.targets)
      {
        const auto i = std::ranges::find(survey.sightings, t.name, &Sighting::name) - survey.sightings.begin();
        self.add_target(t.position, survey.truth[static_cast<std::size_t>(i)], survey.true_errors.observer_offset_enu);
      }
    }
    catch (const ParseError& e)
    {
      if (out.refused++ == 0)
      {
        out.refusal = e.what();
      }
    }

    // The same unit at the first station, against the reference point R1 (400 m, 5 cm).
    o.references = true;
    const SimulatedSurvey with = simulate_survey(o);
    std::vector<ReferenceSighting> pairs;
    for (const Sighting& s : with.sightings)
    {
      if (s.kind == SightingKind::reference && s.name == "R1")
      {
        pairs.push_back({s.observation, with.references.front().position, with.references.front().sigma, s.name, s.line});
      }
    }
    const CalibrationResult r = calibrate(pairs, CalibrationMethod::full, scale, with.model);
    reference.add(r, with.true_errors);
    // Its targets: the mean of the first station's corrected shots of each.
    std::map<std::string, std::pair<Vector3, int>> sum;
    std::map<std::string, Geodetic> truth;
    for (std::size_t i = 0; i < with.sightings.size(); ++i)
    {
      const Sighting& s = with.sightings[i];
      if (s.kind != SightingKind::target || !(s.station.empty() || s.station == "S1"))
      {
        continue;
      }
      auto& [ecef, n] = sum.try_emplace(s.name, Vector3::Zero(), 0).first->second;
      ecef += locate(apply(r.calibration, s.observation)).ecef;
      ++n;
      truth[s.name] = with.truth[i];
    }
    for (const auto& [name, v] : sum)
    {
      reference.add_target(to_geodetic(v.first / v.second), truth[name], with.true_errors.observer_offset_enu);
    }
  }
  out.self = self.figures();
  out.reference = reference.figures();
  return out;
}

} // namespace tnav
