#include <tnav/core/calibrate.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>

#include "calibrate_geometry.hpp"

#include <GeographicLib/Math.hpp>

#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tnav
{

using namespace calibrate_detail;

namespace
{

// Baarda's critical value for alpha = 0.001, two-sided.
constexpr double kWCritical = 3.29;

// Parameter indices of the full model (radians for the angles).
enum Param : int
{
  kHeading = 0,
  kPitch,
  kScale, // range scale - 1
  kEast,
  kNorth,
  kUp,
  kParams
};
constexpr const char* kParamNames[kParams] = {
  "heading_bias_deg", "pitch_bias_deg", "range_scale", "offset_east_m", "offset_north_m", "offset_up_m"};

// Residuals (measured - predicted) and the Jacobian of the predicted heading, pitch, range with
// respect to all parameters, at parameters `x`.
void model_of(const Geometry& g, const Eigen::Matrix<double, kParams, 1>& x, Eigen::Vector3d& residual,
  Eigen::Matrix<double, 3, kParams>& jacobian)
{
  const Observation& o = g.sighting->observation;
  // The unit measures its attitude in the frame at the true observer (measured + offset), which
  // is tilted from the measured observer's by |offset| / R: rebuild the frame there.
  const Vector3 offset = x.segment<3>(kEast);
  const Vector3 v = offset.isZero(0)
    ? g.reference_enu
    : LocalFrame(LocalFrame(o.observer).geodetic(offset)).enu(g.sighting->reference);
  const double h2 = v.x() * v.x() + v.y() * v.y();
  const double h = std::sqrt(h2);
  const double s2 = h2 + v.z() * v.z();
  const double s = std::sqrt(s2);
  const double true_heading = std::atan2(v.x(), v.y());
  const double true_pitch = std::atan2(v.z(), h);
  residual[0] = GeographicLib::Math::AngDiff(true_heading / kDeg + x[kHeading] / kDeg, o.attitude.heading) * kDeg;
  residual[1] = o.attitude.pitch * kDeg - (true_pitch + x[kPitch]);
  residual[2] = o.range - (1 + x[kScale]) * s;
  jacobian.setZero();
  jacobian(0, kHeading) = 1;
  jacobian(1, kPitch) = 1;
  jacobian(2, kScale) = s;
  // d(heading)/dv = (v_n, -v_e, 0) / h^2, d(pitch)/dv = (-v_e v_u, -v_n v_u, h^2) / (s^2 h), and
  // v = reference - offset, so the offset columns carry the opposite sign.
  if (h > 1e-9 * s)
  {
    jacobian.block<1, 3>(0, kEast) = -Eigen::RowVector3d(v.y(), -v.x(), 0) / h2;
    jacobian.block<1, 3>(1, kEast) = -Eigen::RowVector3d(-v.x() * v.z(), -v.y() * v.z(), h2) / (s2 * h);
  }
  jacobian.block<1, 3>(2, kEast) = -(1 + x[kScale]) * v.transpose() / s;
}

std::vector<int> active_parameters(const Unknowns& u)
{
  std::vector<int> p{kHeading, kPitch};
  if (u.scale)
  {
    p.push_back(kScale);
  }
  if (u.offset)
  {
    p.push_back(kEast);
    p.push_back(kNorth);
  }
  if (u.offset_up)
  {
    p.push_back(kUp);
  }
  return p;
}

// Wilson-Hilferty: the 99 % quantile of chi-square with k degrees of freedom (within 0.5 % for
// k >= 1 at this probability).
double chi_square_99(int k)
{
  const double z = 2.3263478740408408; // standard normal 99 % quantile
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

// Checks what the geometry can determine before any estimation, with messages a surveyor can act
// on, then the rank of the weighted Jacobian as the general backstop.
void check_observability(const std::vector<Geometry>& g, const Unknowns& u)
{
  std::vector<Vector3> directions;
  double min_distance = std::numeric_limits<double>::infinity();
  double max_distance = 0;
  for (const Geometry& x : g)
  {
    const Vector3 dir = x.reference_enu.normalized();
    const bool known = std::any_of(directions.begin(), directions.end(),
      [&](const Vector3& d) { return std::acos(std::clamp(d.dot(dir), -1.0, 1.0)) < 1 * kDeg; });
    if (!known)
    {
      directions.push_back(dir);
    }
    const double h = x.reference_enu.head<2>().norm();
    min_distance = std::min(min_distance, h);
    max_distance = std::max(max_distance, h);
  }
  if (u.offset && directions.size() < 2)
  {
    throw ParseError("cannot estimate offset: the sightings see the reference point(s) in one direction only, where an "
                     "observer offset across the line of sight cannot be told from a heading bias (sight two or more "
                     "reference points at least a few degrees apart)");
  }
  if (u.offset_up && max_distance < 1.2 * min_distance)
  {
    throw ParseError(fmt::format("cannot estimate offset-up: the reference points are all at one range ({:.0f} to "
                                 "{:.0f} m), where a vertical offset cannot be told from a pitch bias (sight "
                                 "references at clearly different ranges, e.g. one twice as far as another)",
      min_distance, max_distance));
  }
}

// The linearised observation system at parameters `x`: residuals v (measured - predicted), the
// Jacobian A of the predicted observations with respect to the active parameters, and the full
// covariance C of the observations. C is not diagonal: every sighting of one reference point shares
// that point's coordinate error, and every sighting shares the observer's systematic position and
// range errors that are not estimated. The system is whitened with the Cholesky factor of C, so
// that least squares on (A_w, v_w) is the generalised least squares of the correlated model.
struct System
{
  Eigen::MatrixXd a;   // whitened Jacobian
  Eigen::VectorXd v;   // whitened residuals
  Eigen::MatrixXd c_inv_a; // C^-1 A (unwhitened), for the w-test
  Eigen::VectorXd c_inv_v; // C^-1 v
  Eigen::MatrixXd c_inv;   // C^-1
  std::vector<int> first_row; // row of each used sighting's first observation, -1 if excluded
};

System build_system(const std::vector<Geometry>& g, const std::vector<char>& used, const Eigen::Matrix<double, kParams, 1>& x,
  const Unknowns& u, const SensorModel& m, const std::vector<int>& active, int per_sighting, bool for_test)
{
  System sys;
  sys.first_row.assign(g.size(), -1);
  int n_obs = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
  {
    if (used[i])
    {
      sys.first_row[i] = n_obs;
      n_obs += per_sighting;
    }
  }
  const auto n_params = static_cast<Eigen::Index>(active.size());
  Eigen::MatrixXd a(n_obs, n_params);
  Eigen::VectorXd v(n_obs);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n_obs, n_obs);
  // Shared error sources: 3 per distinct reference point, 3 for the observer's systematic
  // position, 2 for the range's systematic parts.
  std::vector<std::string> ref_keys;
  std::vector<double> ref_sigma;
  std::vector<int> ref_of(g.size(), -1);
  for (std::size_t i = 0; i < g.size(); ++i)
  {
    const ReferenceSighting& rs = *g[i].sighting;
    const std::string key = fmt::format("{}|{:.9f}|{:.9f}|{:.4f}", rs.name, rs.reference.lat, rs.reference.lon, rs.reference.h);
    auto it = std::find(ref_keys.begin(), ref_keys.end(), key);
    if (it == ref_keys.end())
    {
      ref_keys.push_back(key);
      ref_sigma.push_back(rs.reference_sigma);
      it = ref_keys.end() - 1;
    }
    ref_of[i] = static_cast<int>(it - ref_keys.begin());
  }
  const int n_shared = 3 * static_cast<int>(ref_keys.size()) + 5;
  Eigen::MatrixXd gs = Eigen::MatrixXd::Zero(n_obs, n_shared); // sensitivities times 1-sigma
  const double pos_e = u.offset ? 0.0 : m.east.bias;
  const double pos_n = u.offset ? 0.0 : m.north.bias;
  const double pos_u = u.offset_up ? 0.0 : m.up.bias;
  for (std::size_t i = 0; i < g.size(); ++i)
  {
    if (!used[i])
    {
      continue;
    }
    Eigen::Vector3d res;
    Eigen::Matrix<double, 3, kParams> jac;
    model_of(g[i], x, res, jac);
    // Sensitivity of the predicted (heading, pitch, range) to the reference point's position is
    // minus that to the observer offset (columns kEast..kUp).
    const Eigen::Matrix3d to_reference = -jac.block<3, 3>(0, kEast);
    const Eigen::Matrix3d to_observer = -to_reference;
    const double s = g[i].reference_enu.norm();
    Eigen::Matrix3d own = Eigen::Matrix3d::Zero();
    own(0, 0) = std::pow(m.heading.sigma * kDeg, 2);
    own(1, 1) = std::pow(m.pitch.sigma * kDeg, 2);
    own(2, 2) = std::pow(m.range.constant.sigma, 2) + std::pow(m.range.proportional.sigma * s, 2);
    own += to_observer * Eigen::Vector3d(m.east.sigma * m.east.sigma, m.north.sigma * m.north.sigma, m.up.sigma * m.up.sigma).asDiagonal() *
           to_observer.transpose();
    // Every instrument has a resolution: 0.001 deg in angle and 1 mm in range stand for it, and
    // keep C well conditioned when the sensor model gives no random errors at all (the paper's
    // model), where repeated sightings of one point would otherwise get near-infinite weight.
    own += Eigen::Vector3d(std::pow(kResolutionDeg * kDeg, 2), std::pow(kResolutionDeg * kDeg, 2),
      kResolutionM * kResolutionM)
             .asDiagonal();
    const int row = sys.first_row[i];
    for (int k = 0; k < per_sighting; ++k)
    {
      for (Eigen::Index col = 0; col < n_params; ++col)
      {
        a(row + k, col) = jac(k, active[static_cast<std::size_t>(col)]);
      }
      v[row + k] = res[k];
      for (int l = 0; l < per_sighting; ++l)
      {
        c(row + k, row + l) = own(k, l);
      }
      const int r = ref_of[i];
      gs.block(row + k, 3 * r, 1, 3) = to_reference.row(k) * ref_sigma[static_cast<std::size_t>(r)];
      const int base = 3 * static_cast<int>(ref_keys.size());
      gs.block(row + k, base, 1, 3) = to_observer.row(k).cwiseProduct(Eigen::RowVector3d(pos_e, pos_n, pos_u));
      if (k == 2 && !u.scale)
      {
        gs(row + k, base + 3) = m.range.constant.bias;
        gs(row + k, base + 4) = m.range.proportional.bias * s;
      }
    }
  }
  c.noalias() += gs * gs.transpose();
  const Eigen::LLT<Eigen::MatrixXd> llt(c);
  sys.a = llt.matrixL().solve(a);
  sys.v = llt.matrixL().solve(v);
  if (for_test)
  {
    sys.c_inv = llt.solve(Eigen::MatrixXd::Identity(n_obs, n_obs));
    sys.c_inv_a = sys.c_inv * a;
    sys.c_inv_v = sys.c_inv * v;
  }
  return sys;
}

bool uses_range(const Unknowns& u)
{
  // The range observations carry information only when the scale or an offset is estimated;
  // otherwise their residuals only show the unmodelled scale error.
  return u.scale || u.offset || u.offset_up;
}

// Builds the result at parameters `x` from the sightings marked `used`; the others were excluded
// as blunders by data snooping and are reported with the w they had when they were removed.
CalibrationResult finish(CalibrationMethod method, const std::vector<Geometry>& g, const Unknowns& u,
  const SensorModel& model, const Eigen::Matrix<double, kParams, 1>& x, const std::vector<int>& active,
  const std::vector<double>& removed_w)
{
  CalibrationResult r;
  r.method = method;
  r.calibration.heading_bias = x[kHeading] / kDeg;
  r.calibration.pitch_bias = x[kPitch] / kDeg;
  r.calibration.range_scale = 1 + x[kScale];
  r.calibration.observer_offset_enu = x.segment<3>(kEast);
  const auto n_params = static_cast<Eigen::Index>(active.size());
  const int per_sighting = uses_range(u) ? 3 : 2;
  std::vector<char> used(g.size());
  for (std::size_t i = 0; i < g.size(); ++i)
  {
    used[i] = std::isnan(removed_w[i]) ? 1 : 0;
  }
  const System sys = build_system(g, used, x, u, model, active, per_sighting, true);
  const auto n_obs = sys.v.size();
  const Eigen::MatrixXd normal = sys.a.transpose() * sys.a;
  const Eigen::MatrixXd q = normal.ldlt().solve(Eigen::MatrixXd::Identity(n_params, n_params));
  r.degrees_of_freedom = static_cast<int>(n_obs - n_params);
  r.chi_square = sys.v.squaredNorm();
  r.chi_square_limit = r.degrees_of_freedom > 0 ? chi_square_99(r.degrees_of_freedom) : 0;
  r.variance_factor = r.degrees_of_freedom > 0 ? r.chi_square / r.degrees_of_freedom : std::nan("");
  // Do not claim more precision than the data show: when the sightings scatter more than the
  // sensor model says, scale the covariance by the variance factor.
  const double scale = r.degrees_of_freedom > 0 ? std::max(1.0, r.variance_factor) : 1.0;
  r.covariance = q * scale;
  for (Eigen::Index col = 0; col < n_params; ++col)
  {
    r.parameters.emplace_back(kParamNames[active[static_cast<std::size_t>(col)]]);
    const double unit = active[static_cast<std::size_t>(col)] <= kPitch ? 1 / kDeg : 1.0;
    r.covariance.row(col) *= unit;
    r.covariance.col(col) *= unit;
  }
  // Baarda's w for each observation: w_i = (C^-1 v)_i / sqrt((C^-1 - C^-1 A N^-1 A^T C^-1)_ii).
  const Eigen::VectorXd m_diag =
    sys.c_inv.diagonal() - (sys.c_inv_a * q).cwiseProduct(sys.c_inv_a).rowwise().sum();
  const bool global_fails = r.degrees_of_freedom > 0 && r.chi_square > r.chi_square_limit;

  std::vector<std::string> flagged;
  std::vector<std::string> excluded;
  double sum_sq = 0;
  int n_used = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
  {
    const ReferenceSighting& s = *g[i].sighting;
    Eigen::Vector3d res;
    Eigen::Matrix<double, 3, kParams> jac;
    model_of(g[i], x, res, jac);
    SightingResidual sr;
    sr.name = s.name;
    sr.line = s.line;
    sr.heading_deg = res[0] / kDeg;
    sr.pitch_deg = res[1] / kDeg;
    sr.range_m = res[2];
    const TargetFix fix = locate(apply(r.calibration, s.observation));
    sr.position_enu = LocalFrame(s.observation.observer).rotate_to_enu(fix.ecef - to_ecef(s.reference));
    if (!used[i])
    {
      sr.w_max = removed_w[i];
      sr.blunder = true;
      excluded.push_back(fmt::format("{} (w = {:.1f})", sighting_label(s), sr.w_max));
      r.residuals.push_back(std::move(sr));
      continue;
    }
    for (int k = 0; k < per_sighting; ++k)
    {
      const int row = sys.first_row[i] + k;
      if (m_diag[row] > 1e-12 * sys.c_inv(row, row))
      {
        sr.w_max = std::max(sr.w_max, std::abs(sys.c_inv_v[row]) / std::sqrt(m_diag[row]));
      }
    }
    // A blunder only where the global test fails and this sighting's w stands out against the
    // scatter of the others (w over the variance factor of the rest, Pope's tau in
    // leave-one-out form), so that a sensor model with too-small random errors does not turn
    // every sighting into a blunder.
    const double rest_dof = r.degrees_of_freedom - per_sighting;
    const double rest_factor = rest_dof > 0 ? std::max(1.0, (r.chi_square - sr.w_max * sr.w_max) / rest_dof) : 1.0;
    sr.blunder = global_fails && sr.w_max / std::sqrt(rest_factor) > kWCritical;
    if (sr.blunder)
    {
      flagged.push_back(fmt::format("{} (w = {:.1f})", sighting_label(s), sr.w_max));
    }
    sum_sq += sr.position_enu.squaredNorm();
    ++n_used;
    r.residuals.push_back(std::move(sr));
  }
  r.residual_rms_m = std::sqrt(sum_sq / std::max(1, n_used));
  const auto join = [](const std::vector<std::string>& items) {
    std::string list;
    for (const std::string& f : items)
    {
      list += (list.empty() ? "" : ", ") + f;
    }
    return list;
  };
  const std::string excluded_note =
    excluded.empty() ? "" : fmt::format("; blunders excluded from the estimate: {}", join(excluded));
  if (r.degrees_of_freedom <= 0)
  {
    r.verdict = "ok, but nothing checks it: no redundant sightings (add sightings or reference points)" + excluded_note;
  }
  else if (!flagged.empty())
  {
    r.verdict = fmt::format("blunder suspected in {}: chi-square {:.1f} with {} dof (99 % limit {:.1f}); remove or "
                            "re-shoot and calibrate again{}",
      join(flagged), r.chi_square, r.degrees_of_freedom, r.chi_square_limit, excluded_note);
  }
  else if (global_fails)
  {
    r.verdict = fmt::format("model does not fit: chi-square {:.1f} with {} dof exceeds the 99 % limit {:.1f}, variance "
                            "factor {:.2f} (the sensor model's random errors are too small: set --sigma-heading, "
                            "--sigma-pitch, --sigma-range; or an unknown is missing); the covariance is scaled by "
                            "the variance factor{}",
      r.chi_square, r.degrees_of_freedom, r.chi_square_limit, r.variance_factor, excluded_note);
  }
  else if (!excluded.empty())
  {
    r.verdict = fmt::format("ok after excluding blunders: {}; check those sightings and their reference "
                            "coordinates",
      join(excluded));
  }
  else
  {
    r.verdict = "ok";
  }
  return r;
}

Eigen::Matrix<double, kParams, 1> exact_start(const std::vector<Geometry>& g)
{
  Eigen::Matrix<double, kParams, 1> x = Eigen::Matrix<double, kParams, 1>::Zero();
  for (const Geometry& s : g)
  {
    const Observation& o = s.sighting->observation;
    const Vector3& v = s.reference_enu;
    const double true_heading = GeographicLib::Math::atan2d(v.x(), v.y());
    const double true_pitch = GeographicLib::Math::atan2d(v.z(), std::hypot(v.x(), v.y()));
    x[kHeading] += GeographicLib::Math::AngDiff(true_heading, o.attitude.heading) * kDeg;
    x[kPitch] += (o.attitude.pitch - true_pitch) * kDeg;
    x[kScale] += o.range / v.norm() - 1;
  }
  return x / static_cast<double>(g.size());
}

Eigen::Matrix<double, kParams, 1> gauss_newton(const std::vector<Geometry>& g, const Unknowns& unknowns,
  const SensorModel& model, const std::vector<int>& active, int& iterations)
{
  const auto n_params = static_cast<Eigen::Index>(active.size());
  Eigen::Matrix<double, kParams, 1> x = exact_start(g);
  if (!unknowns.scale)
  {
    x[kScale] = 0;
  }
  const std::vector<char> all(g.size(), 1);
  for (iterations = 0; iterations < 50; ++iterations)
  {
    const System sys = build_system(g, all, x, unknowns, model, active, uses_range(unknowns) ? 3 : 2, false);
    // Rank check on the column-scaled Jacobian: an unknown the geometry cannot separate from the
    // others shows as a tiny singular value; refuse rather than let Gauss-Newton wander.
    if (iterations == 0)
    {
      const Eigen::VectorXd norms = sys.a.colwise().norm();
      const Eigen::MatrixXd scaled = sys.a * norms.cwiseInverse().asDiagonal();
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinV);
      const Eigen::VectorXd sv = svd.singularValues();
      if (sv.size() < n_params || sv[n_params - 1] < 1e-6 * sv[0])
      {
        const Eigen::VectorXd null = svd.matrixV().col(n_params - 1);
        std::string involved;
        for (Eigen::Index col = 0; col < n_params; ++col)
        {
          if (std::abs(null[col]) > 0.3)
          {
            involved += std::string(involved.empty() ? "" : ", ") + kParamNames[active[static_cast<std::size_t>(col)]];
          }
        }
        throw ParseError(fmt::format("cannot estimate all of the requested unknowns: the sightings cannot tell {} "
                                     "apart (add sightings of reference points in other directions and at other "
                                     "ranges, or estimate fewer unknowns)",
          involved));
      }
    }
    const Eigen::MatrixXd normal = sys.a.transpose() * sys.a;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
    Eigen::VectorXd step = ldlt.solve(sys.a.transpose() * sys.v);
    // Backtrack while the step makes the fit worse (far from the solution the linearisation can
    // overshoot).
    const double chi2 = sys.v.squaredNorm();
    for (int halving = 0; halving < 20; ++halving)
    {
      Eigen::Matrix<double, kParams, 1> trial = x;
      for (Eigen::Index col = 0; col < n_params; ++col)
      {
        trial[active[static_cast<std::size_t>(col)]] += step[col];
      }
      if (build_system(g, all, trial, unknowns, model, active, uses_range(unknowns) ? 3 : 2, false).v.squaredNorm() <=
          chi2 * (1 + 1e-12) + 1e-12)
      {
        break;
      }
      step *= 0.5;
    }
    for (Eigen::Index col = 0; col < n_params; ++col)
    {
      x[active[static_cast<std::size_t>(col)]] += step[col];
    }
    // Converged when the step is far below the a-priori sigma of every parameter.
    const Eigen::VectorXd sigma = ldlt.solve(Eigen::MatrixXd::Identity(n_params, n_params)).diagonal().cwiseSqrt();
    if ((step.cwiseAbs().array() <= 1e-6 * sigma.array() + 1e-15).all())
    {
      ++iterations;
      break;
    }
  }
  return x;
}

// `calibrate` with the track method: the smoothed bias track over the sightings in time order.
CalibrationResult calibrate_track(std::span<const ReferenceSighting> sightings, Unknowns unknowns, const SensorModel& model)
{
  if (unknowns.scale || unknowns.offset || unknowns.offset_up)
  {
    throw ParseError("the track method follows heading and pitch bias only (use --method full or exact for the range "
                     "scale and offsets)");
  }
  std::vector<ReferenceSighting> sorted(sightings.begin(), sightings.end());
  std::ranges::stable_sort(sorted, {}, [](const ReferenceSighting& s) { return s.observation.time; });
  std::size_t times = 1;
  for (std::size_t i = 1; i < sorted.size(); ++i)
  {
    times += sorted[i].observation.time != sorted[i - 1].observation.time ? 1 : 0;
  }
  if (times < 2)
  {
    throw ParseError(fmt::format("the track method follows the bias over time and needs reference sightings at 2 "
                                 "distinct times at least (got {} sighting{} at {} time; use --method exact or full "
                                 "for a constant bias)",
      sorted.size(), sorted.size() == 1 ? "" : "s", times));
  }
  CalibrationResult r;
  r.method = CalibrationMethod::track;
  r.calibration.track = track_bias(sorted, model);
  const auto n = static_cast<double>(r.calibration.track.size());
  double var_h = 0;
  double var_p = 0;
  for (const BiasEstimate& e : r.calibration.track)
  {
    r.calibration.heading_bias += e.heading_bias_deg / n;
    r.calibration.pitch_bias += e.pitch_bias_deg / n;
    var_h += e.heading_sigma_deg * e.heading_sigma_deg / n;
    var_p += e.pitch_sigma_deg * e.pitch_sigma_deg / n;
  }
  r.parameters = {"heading_bias_deg", "pitch_bias_deg"};
  r.covariance = Eigen::MatrixXd::Zero(2, 2);
  r.covariance(0, 0) = var_h;
  r.covariance(1, 1) = var_p;
  double sum_sq = 0;
  for (const ReferenceSighting& s : sorted)
  {
    // What is left of each sighting after the bias at its own time.
    const Calibration at = r.calibration.at(s.observation.time);
    const Vector3 v = LocalFrame(s.observation.observer).enu(s.reference);
    SightingResidual sr;
    sr.name = s.name;
    sr.line = s.line;
    sr.heading_deg = GeographicLib::Math::AngDiff(GeographicLib::Math::atan2d(v.x(), v.y()),
                       s.observation.attitude.heading) - at.heading_bias;
    sr.pitch_deg = s.observation.attitude.pitch - GeographicLib::Math::atan2d(v.z(), std::hypot(v.x(), v.y())) -
                   at.pitch_bias;
    sr.range_m = s.observation.range - v.norm();
    const TargetFix fix = locate(apply(at, s.observation));
    sr.position_enu = LocalFrame(s.observation.observer).rotate_to_enu(fix.ecef - to_ecef(s.reference));
    sum_sq += sr.position_enu.squaredNorm();
    r.residuals.push_back(std::move(sr));
  }
  r.residual_rms_m = std::sqrt(sum_sq / n);
  r.variance_factor = std::nan("");
  r.verdict = fmt::format("ok: bias followed over {} sightings in {:.0f} s (random walk, smoothed); no redundancy "
                          "test for a drifting bias",
    sorted.size(), sorted.back().observation.time - sorted.front().observation.time);
  return r;
}

} // namespace

std::string_view to_string(CalibrationMethod method)
{
  switch (method)
  {
    case CalibrationMethod::paper:
      return "paper";
    case CalibrationMethod::exact:
      return "exact";
    case CalibrationMethod::track:
      return "track";
    case CalibrationMethod::self:
      return "self";
    case CalibrationMethod::full:
      break;
  }
  return "full";
}

CalibrationMethod parse_calibration_method(std::string_view text, std::string_view field)
{
  if (text == "paper")
  {
    return CalibrationMethod::paper;
  }
  if (text == "exact")
  {
    return CalibrationMethod::exact;
  }
  if (text == "full")
  {
    return CalibrationMethod::full;
  }
  if (text == "track")
  {
    return CalibrationMethod::track;
  }
  if (text == "self")
  {
    return CalibrationMethod::self;
  }
  throw ParseError(
    fmt::format("{}: '{}' is not a calibration method (expected paper, exact, full, track or self)", field, text));
}

Unknowns Unknowns::parse(std::string_view text, std::string_view field)
{
  Unknowns u;
  std::string_view rest = text;
  while (!rest.empty())
  {
    const auto comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    if (item == "scale")
    {
      u.scale = true;
    }
    else if (item == "offset")
    {
      u.offset = true;
    }
    else if (item == "offset-up")
    {
      u.offset_up = true;
    }
    else
    {
      throw ParseError(fmt::format(
        "{}: '{}' is not an unknown tnav can estimate (expected a list of scale, offset, offset-up)", field, item));
    }
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
  }
  return u;
}

double CalibrationResult::sigma_of(std::string_view parameter) const
{
  for (std::size_t i = 0; i < parameters.size(); ++i)
  {
    if (parameters[i] == parameter)
    {
      const auto k = static_cast<Eigen::Index>(i);
      return std::sqrt(covariance(k, k));
    }
  }
  return std::nan("");
}

CalibrationResult calibrate(
  std::span<const ReferenceSighting> sightings, CalibrationMethod method, Unknowns unknowns, const SensorModel& model)
{
  if (sightings.empty())
  {
    throw ParseError("no reference sightings to calibrate with (expected at least one shot of kind 'reference' at a "
                     "known reference point)");
  }
  if (method == CalibrationMethod::track)
  {
    return calibrate_track(sightings, unknowns, model);
  }
  if (method == CalibrationMethod::self)
  {
    throw ParseError("the self method calibrates from static targets shot from several stations of a stored session "
                     "(tnav calibrate FILE.gpkg --session S --method self), not from reference sightings alone");
  }
  const std::vector<Geometry> g = geometry_of(sightings);

  if (method == CalibrationMethod::paper)
  {
    if (unknowns.scale || unknowns.offset || unknowns.offset_up)
    {
      throw ParseError("the paper method estimates heading and pitch bias only (use --method full for scale and "
                       "offsets, or --method exact for the scale)");
    }
    // Eq. 38: [dp, dH] = (C^T C)^-1 C^T delta, C the derivatives of the line of sight with respect
    // to pitch and heading at the measured attitude, delta the computed minus the known position
    // of the reference (ENU here; the paper's ECEF form differs by a rotation, which leaves the
    // least-squares solution unchanged).
    Eigen::MatrixXd c(3 * static_cast<Eigen::Index>(g.size()), 2);
    Eigen::VectorXd delta(c.rows());
    for (std::size_t i = 0; i < g.size(); ++i)
    {
      const Observation& o = g[i].sighting->observation;
      const TargetJacobian j = target_jacobian(o);
      const auto row = 3 * static_cast<Eigen::Index>(i);
      c.block(row, 0, 3, 1) = j.col(4);
      c.block(row, 1, 3, 1) = j.col(3);
      delta.segment<3>(row) = line_of_sight_enu(o.attitude, o.range) - g[i].reference_enu;
    }
    const Eigen::Vector2d dp_dh = (c.transpose() * c).ldlt().solve(c.transpose() * delta);
    Eigen::Matrix<double, kParams, 1> x = Eigen::Matrix<double, kParams, 1>::Zero();
    x[kPitch] = dp_dh[0];
    x[kHeading] = dp_dh[1];
    return finish(method, g, unknowns, model, x, active_parameters(unknowns), std::vector<double>(g.size(), std::nan("")));
  }

  if (method == CalibrationMethod::exact)
  {
    if (unknowns.offset || unknowns.offset_up)
    {
      throw ParseError("the exact method estimates heading and pitch bias and the range scale (use --method full for "
                       "observer offsets)");
    }
    // The closed form of every sighting, averaged; the scale is always part of the closed form.
    Unknowns u = unknowns;
    u.scale = true;
    return finish(method, g, u, model, exact_start(g), active_parameters(u), std::vector<double>(g.size(), std::nan("")));
  }

  check_observability(g, unknowns);
  const std::vector<int> active = active_parameters(unknowns);
  // Data snooping: solve, and while the global chi-square test fails, exclude the sighting with
  // the largest w above the critical value and solve again (at most a third of the sightings).
  std::vector<double> removed_w(g.size(), std::nan(""));
  for (std::size_t round = 0;; ++round)
  {
    std::vector<Geometry> used;
    for (std::size_t i = 0; i < g.size(); ++i)
    {
      if (std::isnan(removed_w[i]))
      {
        used.push_back(g[i]);
      }
    }
    int iterations = 0;
    const Eigen::Matrix<double, kParams, 1> x = gauss_newton(used, unknowns, model, active, iterations);
    CalibrationResult r = finish(method, g, unknowns, model, x, active, removed_w);
    r.iterations = iterations;
    std::size_t worst = g.size();
    for (std::size_t i = 0; i < g.size(); ++i)
    {
      if (std::isnan(removed_w[i]) && r.residuals[i].blunder &&
          (worst == g.size() || r.residuals[i].w_max > r.residuals[worst].w_max))
      {
        worst = i;
      }
    }
    const int per_sighting = uses_range(unknowns) ? 3 : 2;
    const bool can_remove = 3 * (round + 1) <= g.size() &&
                            r.degrees_of_freedom - per_sighting > 0;
    if (worst == g.size() || !can_remove)
    {
      return r;
    }
    removed_w[worst] = r.residuals[worst].w_max;
  }
}

namespace
{

// `model` with each parameter `sigma_of` knows replaced by its 1-sigma (NaN: not estimated).
template <typename SigmaOf>
SensorModel replace_estimated(const SensorModel& model, const SigmaOf& sigma_of)
{
  SensorModel m = model;
  const auto replace = [&](ErrorSource& e, std::string_view name) {
    const double s = sigma_of(name);
    if (!std::isnan(s))
    {
      e.bias = s;
    }
  };
  replace(m.heading, "heading_bias_deg");
  replace(m.pitch, "pitch_bias_deg");
  replace(m.range.proportional, "range_scale");
  if (!std::isnan(sigma_of("range_scale")))
  {
    m.range.constant.bias = 0;
  }
  replace(m.east, "offset_east_m");
  replace(m.north, "offset_north_m");
  replace(m.up, "offset_up_m");
  return m;
}

} // namespace

SensorModel calibrated_model(const SensorModel& model, const CalibrationResult& result)
{
  return replace_estimated(model, [&](std::string_view name) { return result.sigma_of(name); });
}

SensorModel calibrated_model(const SensorModel& model, const StationCalibration& station)
{
  return replace_estimated(model, [&](std::string_view name) {
    const auto it = std::ranges::find(station.sigmas, name, &std::pair<std::string, double>::first);
    return it == station.sigmas.end() ? std::nan("") : it->second;
  });
}

StationCalibration station_calibration(std::int64_t station, const CalibrationResult& result)
{
  StationCalibration s;
  s.station = station;
  s.heading_bias = result.calibration.heading_bias;
  s.pitch_bias = result.calibration.pitch_bias;
  s.range_scale = result.calibration.range_scale;
  s.observer_offset_enu = result.calibration.observer_offset_enu;
  for (const std::string& p : result.parameters)
  {
    s.sigmas.emplace_back(p, result.sigma_of(p));
  }
  return s;
}

} // namespace tnav
