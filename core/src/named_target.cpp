#include <tnav/core/named_target.hpp>

#include <tnav/core/error.hpp>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace tnav
{
namespace
{

// The motion given with the shots: the latest shot's that gives one.
std::optional<Motion> given_motion(std::span<const TargetShot> shots, std::span<const std::size_t> by_time)
{
  std::optional<Motion> given;
  for (const std::size_t i : by_time)
  {
    if (shots[i].given)
    {
      given = shots[i].given;
    }
  }
  return given;
}

void take_static(TargetEstimate& out, const StaticAdjustment& adj)
{
  out.motion = Motion::static_target;
  out.used = adj.used;
  out.fix.geodetic = adj.position;
  out.fix.ecef = adj.ecef;
  out.covariance = adj.covariance;
  out.figures = adj.figures;
  out.errors = adj.errors;
  for (std::size_t i = 0; i < adj.shots.size(); ++i)
  {
    out.outcomes[i] = {adj.shots[i].residual_enu, adj.shots[i].test,
      adj.shots[i].blunder ? ShotUse::blunder : ShotUse::used};
  }
}

// A moving target: the track of its shots and its latest smoothed fix, whose covariance adds the
// latest shot's systematic errors (they move the whole track, so the filter leaves them out).
bool take_track(TargetEstimate& out, std::span<const TargetShot> shots, std::span<const std::size_t> by_time,
  const LocalFrame& frame, const TrackOptions& options)
{
  std::vector<Sighting> sightings;
  std::vector<SensorModel> models;
  for (const std::size_t i : by_time)
  {
    sightings.push_back({shots[i].shot.corrected, SightingKind::target, {}, shots[i].line});
    models.push_back(shots[i].shot.model);
  }
  Track track;
  try
  {
    track = track_target(sightings, models, frame, options);
  }
  catch (const Error&)
  {
    return false; // two shots at one time
  }
  out.motion = Motion::moving;
  out.used = 0;
  for (std::size_t k = 0; k < track.smoothed.size() && k < by_time.size(); ++k)
  {
    const TrackEpoch& e = track.smoothed[k];
    ShotOutcome& o = out.outcomes[by_time[k]];
    o.residual_enu = e.measured_enu - e.position_enu();
    o.test = track.filtered[k].nis;
    o.use = track.filtered[k].gated ? ShotUse::gated : ShotUse::used;
    out.used += o.use == ShotUse::used ? 1 : 0;
  }
  const TrackEpoch& last = track.smoothed.back();
  const TargetShot& latest = shots[by_time.back()];
  out.fix.ecef = frame.ecef_from_enu(last.position_enu());
  out.fix.geodetic = to_geodetic(out.fix.ecef);
  const LocalFrame at(out.fix.geodetic);
  const Matrix3 frame_to_at = at.rotation().transpose() * frame.rotation();
  const ShotTerms terms = shot_terms(latest.shot, latest.setup);
  const Matrix3 observer_to_at = at.rotation().transpose() * enu_to_ecef_rotation(latest.shot.corrected.observer);
  const Covariance3 systematic = terms.jacobian * terms.systematic.asDiagonal() * terms.jacobian.transpose();
  out.covariance = frame_to_at * last.covariance.topLeftCorner<3, 3>() * frame_to_at.transpose() +
                   observer_to_at * systematic * observer_to_at.transpose();
  out.covariance = (0.5 * (out.covariance + out.covariance.transpose())).eval();
  out.figures = target_figures(out.covariance);
  out.errors.covariance_ecef = at.rotation() * out.covariance * at.rotation().transpose();
  SharedError shared;
  shared.setup = latest.setup;
  shared.gain = enu_to_ecef_rotation(latest.shot.corrected.observer) * terms.jacobian;
  shared.variance = terms.systematic;
  out.errors.shared = {shared};
  out.track = std::move(track);
  return true;
}

} // namespace

TargetEstimate estimate_target(
  std::span<const TargetShot> shots, const LocalFrame& frame, const AdjustOptions& adjust, const TrackOptions& track)
{
  if (shots.empty())
  {
    throw std::invalid_argument("estimate_target: no shot");
  }
  TargetEstimate out;
  out.shots = shots.size();
  out.outcomes.assign(shots.size(), ShotOutcome{});
  std::vector<std::size_t> by_time(shots.size());
  std::iota(by_time.begin(), by_time.end(), std::size_t{0});
  std::stable_sort(by_time.begin(), by_time.end(),
    [&](std::size_t a, std::size_t b) { return shots[a].shot.corrected.time < shots[b].shot.corrected.time; });
  out.first_time = shots[by_time.front()].shot.corrected.time;
  out.last_time = shots[by_time.back()].shot.corrected.time;
  const std::optional<Motion> given = given_motion(shots, by_time);
  out.motion_given = given.has_value();

  if (shots.size() == 1)
  {
    // The target is its shot: the same numbers as the shot's, exactly.
    const DerivedShot& shot = shots[0].shot;
    out.motion = given.value_or(Motion::static_target);
    out.used = 1;
    out.fix = shot_fix(shot);
    out.covariance = shot_covariance(shot);
    out.figures = shot_figures(shot);
    out.errors = shot_errors(shot_terms(shot, shots[0].setup));
    return out;
  }

  std::vector<Vector3> ecef;
  std::vector<ShotTerms> terms;
  ecef.reserve(shots.size());
  terms.reserve(shots.size());
  for (const TargetShot& s : shots)
  {
    ecef.push_back(shot_fix(s.shot).ecef);
    terms.push_back(shot_terms(s.shot, s.setup));
  }
  // The global test runs on every target: its statistic is shown beside the motion either way.
  const StaticAdjustment adj = adjust_static(ecef, terms, adjust, true);
  out.chi_square = adj.chi_square;
  out.dof = adj.dof;
  out.chi_square_limit = adj.chi_square_limit;
  const Motion motion = given.value_or(adj.consistent() ? Motion::static_target : Motion::moving);
  if (motion == Motion::moving && take_track(out, shots, by_time, frame, track))
  {
    return out;
  }
  take_static(out, adj);
  return out;
}

} // namespace tnav
