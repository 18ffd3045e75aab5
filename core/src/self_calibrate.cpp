#include <tnav/core/self_calibrate.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/track.hpp>

#include "calibrate_geometry.hpp"

#include <GeographicLib/Math.hpp>

#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace tnav
{

using calibrate_detail::kDeg;
using calibrate_detail::kResolutionDeg;
using calibrate_detail::kResolutionM;

namespace
{

// Baarda's critical value for alpha = 0.001, two-sided (as calibrate.cpp).
constexpr double kWCritical = 3.29;
// Stations closer than this (horizontally) are one place: no baseline between them (metres).
constexpr double kMinBaselineM = 10.0;
// Lines of sight to one target from two stations that meet at less than this (degrees) do not
// cross: the stations stand on one line through the target.
constexpr double kMinIntersectionDeg = 5.0;
// The smallest eigenvalue of the reduced normal matrix scaled to unit diagonal (a correlation
// matrix) below which an unknown is not separated from the others.
constexpr double kMinEigen = 1e-8;

// The global unknowns, in this order; the active ones are estimated, the nuisance ones are the
// systematic errors that are not (with their prior).
enum Global : int
{
  kHeading = 0,
  kPitch,
  kScale,
  kEast,
  kNorth,
  kUp,
  kRangeConstant, // nuisance: the range's constant systematic error (metres)
  kRangeProportional, // nuisance: its proportional one
  kGnssEast, // nuisance: the GNSS error common to every station (metres, ENU of the frame)
  kGnssNorth,
  kGnssUp,
  kGlobals // then, with offset-up and several stations, each station's height offset but the first's
};
constexpr const char* kGlobalNames[kGlobals] = {"heading_bias_deg", "pitch_bias_deg", "range_scale", "offset_east_m",
  "offset_north_m", "offset_up_m", "range_constant_bias_m", "range_scale_bias", "gnss_east_m", "gnss_north_m",
  "gnss_up_m"};

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

struct Point
{
  std::string name;
  bool reference = false;
  Vec3 known = Vec3::Zero(); // reference: its known position (frame ENU)
  double sigma = 0;          // reference: its 1-sigma per axis
  Vec3 p = Vec3::Zero();     // the estimate (frame ENU)
  std::set<std::int64_t> stations;
  std::size_t shots = 0;
};

struct Shot
{
  const SelfShot* in = nullptr;
  std::size_t point = 0;
  Vec3 observer = Vec3::Zero();            // measured observer, frame ENU
  Mat3 to_observer_enu = Mat3::Identity(); // frame ENU -> the observer's ENU
  int up_column = -1; // its station's own height offset in the unknowns (-1: none)
  bool used = true;
  double removed_w = 0; // the w it had when data snooping left it out
};

// One shot linearised: residual (measured - predicted), the Jacobians of the prediction with
// respect to the globals and the point, and the covariance of the observations.
struct Linear
{
  Vec3 r = Vec3::Zero();
  Eigen::Matrix<double, 3, Eigen::Dynamic> ag;
  Mat3 ap = Mat3::Zero();
  Mat3 d = Mat3::Zero();
};

// The fixed globals, then the stations' own height offsets.
using Globals = Eigen::VectorXd;

Linear linearise(const Shot& s, const Point& pt, const Globals& x, const SensorModel& m)
{
  const Observation& o = s.in->observation;
  // The true observer is the measured one plus the offset and the common GNSS error's correction
  // (both in the frame's ENU); v is the target from it, in the observer's own ENU, where the unit
  // measures its attitude.
  const Mat3& t = s.to_observer_enu;
  const double own_up = s.up_column >= 0 ? x[s.up_column] : 0.0;
  const Vec3 v = t * (pt.p - s.observer - x.segment<3>(kEast) - x.segment<3>(kGnssEast) - Vec3(0, 0, own_up));
  const double h2 = v.x() * v.x() + v.y() * v.y();
  const double h = std::sqrt(h2);
  const double s2 = h2 + v.z() * v.z();
  const double dist = std::sqrt(s2);
  const double scale = 1 + x[kScale] + x[kRangeProportional];
  Linear l;
  l.ag = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, x.size());
  l.r[0] = GeographicLib::Math::AngDiff(std::atan2(v.x(), v.y()) / kDeg + x[kHeading] / kDeg, o.attitude.heading) * kDeg;
  l.r[1] = o.attitude.pitch * kDeg - (std::atan2(v.z(), h) + x[kPitch]);
  l.r[2] = o.range - (scale * dist + x[kRangeConstant]);
  Mat3 jv = Mat3::Zero(); // d(heading, pitch, range) / dv
  if (h > 1e-9 * dist)
  {
    jv.row(0) = Eigen::RowVector3d(v.y(), -v.x(), 0) / h2;
    jv.row(1) = Eigen::RowVector3d(-v.x() * v.z(), -v.y() * v.z(), h2) / (s2 * h);
  }
  jv.row(2) = scale * v.transpose() / dist;
  l.ap = jv * t;
  l.ag(0, kHeading) = 1;
  l.ag(1, kPitch) = 1;
  l.ag(2, kScale) = dist;
  l.ag.block<3, 3>(0, kEast) = -l.ap;
  l.ag(2, kRangeConstant) = 1;
  l.ag(2, kRangeProportional) = dist;
  l.ag.block<3, 3>(0, kGnssEast) = -l.ap;
  if (s.up_column >= 0)
  {
    l.ag.col(s.up_column) = -l.ap.col(2);
  }
  // The random parts, the observer position's carried into the three observations, and the
  // resolution floor of calibrate.cpp.
  l.d.diagonal() << std::pow(m.heading.sigma * kDeg, 2) + std::pow(kResolutionDeg * kDeg, 2),
    std::pow(m.pitch.sigma * kDeg, 2) + std::pow(kResolutionDeg * kDeg, 2),
    std::pow(m.range.constant.sigma, 2) + std::pow(m.range.proportional.sigma * dist, 2) + kResolutionM * kResolutionM;
  l.d += jv * Vec3(m.east.sigma * m.east.sigma, m.north.sigma * m.north.sigma, m.up.sigma * m.up.sigma).asDiagonal() *
         jv.transpose();
  return l;
}

std::string shot_label(const SelfShot& s)
{
  return s.line ? fmt::format("{} (line {})", s.name, s.line) : s.name;
}

std::string join(const std::vector<std::string>& items)
{
  std::string out;
  for (const std::string& i : items)
  {
    out += (out.empty() ? "" : ", ") + i;
  }
  return out;
}

// The adjustment at one set of used shots: Gauss-Newton to convergence, then the covariance and
// the tests.
struct Solution
{
  Globals x;
  Eigen::MatrixXd q_gg;                  // over the columns in `columns`
  std::vector<Eigen::MatrixXd> q_gp;     // per point: columns x 3
  std::vector<Mat3> q_pp;                // per point
  double chi_square = 0;
  int dof = 0;
  int iterations = 0;
};

class Adjustment
{
public:
  // `own_up`: the stations whose own height offset is an unknown (column kGlobals + its index);
  // `common_up`: the height offset common to every station is one too (only a known point sees it).
  Adjustment(std::vector<Point>& points, std::vector<Shot>& shots, const Unknowns& u, const SensorModel& m,
    const std::vector<std::int64_t>& own_up, bool common_up)
    : points_(points), shots_(shots), model_(m), unknowns_(kGlobals + static_cast<int>(own_up.size()))
  {
    names_.assign(std::begin(kGlobalNames), std::end(kGlobalNames));
    for (const std::int64_t station : own_up)
    {
      names_.push_back(fmt::format("offset_up_m_station_{}", station));
    }
    columns_ = {kHeading, kPitch};
    if (u.scale)
    {
      columns_.push_back(kScale);
    }
    if (u.offset)
    {
      columns_.push_back(kEast);
      columns_.push_back(kNorth);
    }
    if (u.offset_up && common_up)
    {
      columns_.push_back(kUp);
    }
    for (int k = 0; k < static_cast<int>(own_up.size()); ++k)
    {
      columns_.push_back(kGlobals + k);
    }
    calibration_columns_ = static_cast<int>(columns_.size());
    // The systematic parts that are not estimated, with their prior 1-sigma.
    const auto nuisance = [&](Global g, double sigma) {
      if (sigma > 0)
      {
        columns_.push_back(g);
        prior_.emplace(g, sigma);
      }
    };
    if (!u.scale)
    {
      nuisance(kRangeConstant, m.range.constant.bias);
      nuisance(kRangeProportional, m.range.proportional.bias);
    }
    if (!u.offset)
    {
      nuisance(kGnssEast, m.east.bias);
      nuisance(kGnssNorth, m.north.bias);
    }
    if (!(u.offset_up && common_up))
    {
      nuisance(kGnssUp, m.up.bias);
    }
  }

  [[nodiscard]] const std::vector<int>& columns() const { return columns_; }
  [[nodiscard]] int calibration_columns() const { return calibration_columns_; }
  [[nodiscard]] const std::string& name(int g) const { return names_[static_cast<std::size_t>(g)]; }

  // Solves from the points' current positions and x = 0; throws when the geometry cannot
  // separate an unknown.
  Solution solve()
  {
    Solution sol;
    sol.x = Globals::Zero(unknowns_);
    for (sol.iterations = 1; sol.iterations <= 30; ++sol.iterations)
    {
      const bool converged = step(sol, sol.iterations == 1);
      if (converged)
      {
        break;
      }
    }
    step(sol, false, true);
    return sol;
  }

  [[nodiscard]] Linear linear(const Shot& s, const Globals& x) const
  {
    return linearise(s, points_[s.point], x, model_);
  }

private:
  // One Gauss-Newton step (or, with `final_pass`, only the covariance and chi-square at the
  // current estimate). Returns true when the step was far below the sigmas.
  bool step(Solution& sol, bool check, bool final_pass = false)
  {
    const auto ng = static_cast<Eigen::Index>(columns_.size());
    const std::size_t np = points_.size();
    Eigen::MatrixXd ngg = Eigen::MatrixXd::Zero(ng, ng);
    Eigen::VectorXd bg = Eigen::VectorXd::Zero(ng);
    std::vector<Eigen::MatrixXd> ngp(np, Eigen::MatrixXd::Zero(ng, 3));
    std::vector<Mat3> npp(np, Mat3::Zero());
    std::vector<Vec3> bp(np, Vec3::Zero());
    double chi2 = 0;
    int n_obs = 0;
    for (const Shot& s : shots_)
    {
      if (!s.used)
      {
        continue;
      }
      const Linear l = linear(s, sol.x);
      const Eigen::LLT<Mat3> llt(l.d);
      Eigen::MatrixXd ag(3, ng);
      for (Eigen::Index c = 0; c < ng; ++c)
      {
        ag.col(c) = l.ag.col(columns_[static_cast<std::size_t>(c)]);
      }
      const Eigen::MatrixXd wg = llt.matrixL().solve(ag);
      const Mat3 wp = llt.matrixL().solve(l.ap);
      const Vec3 wr = llt.matrixL().solve(l.r);
      ngg.noalias() += wg.transpose() * wg;
      bg.noalias() += wg.transpose() * wr;
      ngp[s.point].noalias() += wg.transpose() * wp;
      npp[s.point].noalias() += wp.transpose() * wp;
      bp[s.point].noalias() += wp.transpose() * wr;
      chi2 += wr.squaredNorm();
      n_obs += 3;
    }
    for (Eigen::Index c = 0; c < ng; ++c)
    {
      const auto it = prior_.find(columns_[static_cast<std::size_t>(c)]);
      if (it != prior_.end())
      {
        const double w = 1 / (it->second * it->second);
        ngg(c, c) += w;
        bg[c] -= w * sol.x[it->first];
        chi2 += w * sol.x[it->first] * sol.x[it->first];
        ++n_obs;
      }
    }
    for (std::size_t j = 0; j < np; ++j)
    {
      if (points_[j].reference)
      {
        const double w = 1 / (points_[j].sigma * points_[j].sigma);
        npp[j] += w * Mat3::Identity();
        bp[j] += w * (points_[j].known - points_[j].p);
        chi2 += w * (points_[j].known - points_[j].p).squaredNorm();
        n_obs += 3;
      }
    }
    // Schur complement of the points' blocks.
    Eigen::MatrixXd schur = ngg;
    Eigen::VectorXd rhs = bg;
    std::vector<Mat3> npp_inv(np);
    for (std::size_t j = 0; j < np; ++j)
    {
      const Eigen::LDLT<Mat3> ldlt(npp[j]);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || npp[j].determinant() <= 0)
      {
        throw ParseError(fmt::format("cannot self-calibrate: the position of target '{}' is not determined by its "
                                     "shots (check them)",
          points_[j].name));
      }
      npp_inv[j] = npp[j].inverse();
      const Eigen::MatrixXd k = ngp[j] * npp_inv[j];
      schur.noalias() -= k * ngp[j].transpose();
      rhs.noalias() -= k * bp[j];
    }
    if (check)
    {
      check_rank(schur);
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(schur);
    const Eigen::MatrixXd q_gg = ldlt.solve(Eigen::MatrixXd::Identity(ng, ng));
    if (final_pass)
    {
      sol.q_gg = q_gg;
      sol.q_gp.assign(np, Eigen::MatrixXd());
      sol.q_pp.assign(np, Mat3::Zero());
      for (std::size_t j = 0; j < np; ++j)
      {
        sol.q_gp[j] = -q_gg * ngp[j] * npp_inv[j];
        sol.q_pp[j] = npp_inv[j] - npp_inv[j] * ngp[j].transpose() * sol.q_gp[j];
      }
      sol.chi_square = chi2;
      sol.dof = n_obs - static_cast<int>(ng) - 3 * static_cast<int>(np);
      return true;
    }
    const Eigen::VectorXd dg = ldlt.solve(rhs);
    bool small = true;
    for (Eigen::Index c = 0; c < ng; ++c)
    {
      sol.x[columns_[static_cast<std::size_t>(c)]] += dg[c];
      small = small && std::abs(dg[c]) <= 1e-6 * std::sqrt(q_gg(c, c)) + 1e-15;
    }
    for (std::size_t j = 0; j < np; ++j)
    {
      const Vec3 dp = npp_inv[j] * (bp[j] - ngp[j].transpose() * dg);
      points_[j].p += dp;
      small = small && dp.norm() <= 1e-6 + 1e-6 * std::sqrt(npp_inv[j].trace());
    }
    return small;
  }

  // An unknown the geometry cannot separate shows as a near-zero eigenvalue of the reduced normal
  // matrix scaled to unit diagonal; its eigenvector names the unknowns involved.
  void check_rank(const Eigen::MatrixXd& schur) const
  {
    const Eigen::VectorXd diag = schur.diagonal();
    if ((diag.array() <= 0).any())
    {
      throw ParseError("cannot self-calibrate: the shots carry no information on an unknown (check the stations and "
                       "targets)");
    }
    const Eigen::VectorXd inv = diag.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd corr = inv.asDiagonal() * schur * inv.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(corr);
    if (eig.eigenvalues()[0] < kMinEigen)
    {
      const Eigen::VectorXd null = eig.eigenvectors().col(0);
      std::vector<std::string> involved;
      for (Eigen::Index c = 0; c < null.size(); ++c)
      {
        if (std::abs(null[c]) > 0.3)
        {
          involved.emplace_back(name(columns_[static_cast<std::size_t>(c)]));
        }
      }
      throw ParseError(fmt::format("cannot self-calibrate: the geometry of the stations and targets cannot tell {} "
                                   "apart (smallest eigenvalue {:.1e} of the normal equations scaled to unit diagonal; "
                                   "shoot the common targets from stations farther apart and in other directions, "
                                   "or estimate fewer unknowns)",
        join(involved), eig.eigenvalues()[0]));
    }
  }

  std::vector<Point>& points_;
  std::vector<Shot>& shots_;
  const SensorModel& model_;
  std::vector<int> columns_;
  std::map<int, double> prior_;
  int unknowns_ = kGlobals;
  std::vector<std::string> names_;
  int calibration_columns_ = 2;
};

// Each station's own calibration when each has its own height offset: the common heading, pitch
// and scale, and its offset (the common one plus its own; the first station has none of its own).
// The 1-sigma of its height offset: with known points, that of the common offset and its own
// together; without, its own against the first station's and the GNSS height error common to all
// (which no shot sees), so the first station's is left to the sensor model.
std::vector<StationCalibration> station_offsets(const CalibrationResult& r, const Globals& x,
  const std::vector<std::int64_t>& stations, const std::vector<std::int64_t>& own_up, bool common_up,
  const SensorModel& model)
{
  const auto index = [&r](const std::string& name) -> Eigen::Index {
    const auto it = std::ranges::find(r.parameters, name);
    return it == r.parameters.end() ? -1 : static_cast<Eigen::Index>(it - r.parameters.begin());
  };
  const Eigen::Index common = common_up ? index("offset_up_m") : -1;
  std::vector<StationCalibration> out;
  for (const std::int64_t station : stations)
  {
    StationCalibration sc = station_calibration(station, r);
    std::erase_if(sc.sigmas, [](const auto& s) { return s.first.starts_with("offset_up_m"); });
    const auto at = std::ranges::find(own_up, station);
    const Eigen::Index own = at == own_up.end() ? -1 : index(fmt::format("offset_up_m_station_{}", station));
    if (own >= 0)
    {
      sc.observer_offset_enu.z() += x[kGlobals + (at - own_up.begin())];
    }
    double variance = common >= 0 ? r.covariance(common, common) : 0.0;
    if (own >= 0)
    {
      variance += r.covariance(own, own) + (common >= 0 ? 2 * r.covariance(common, own) : 0.0);
      variance += common >= 0 ? 0.0 : model.up.bias * model.up.bias;
    }
    if (common >= 0 || own >= 0)
    {
      sc.sigmas.emplace_back("offset_up_m", std::sqrt(variance));
    }
    out.push_back(std::move(sc));
  }
  return out;
}

} // namespace

SelfCalibration self_calibrate(
  std::span<const SelfShot> shots, std::span<const ReferencePoint> references, Unknowns unknowns, const SensorModel& model)
{
  SelfCalibration out;
  std::map<std::string, const ReferencePoint*, std::less<>> known;
  for (const ReferencePoint& r : references)
  {
    known.emplace(r.name, &r);
  }
  // Which stations each name was shot from: a target seen from one station only says nothing of
  // the unit and is left out; a reference point counts from any.
  std::map<std::string, std::set<std::int64_t>, std::less<>> stations_of;
  for (const SelfShot& s : shots)
  {
    stations_of[s.name].insert(s.station);
  }
  std::vector<Point> points;
  std::map<std::string, std::size_t, std::less<>> index;
  std::vector<const SelfShot*> kept;
  std::set<std::string> single;
  for (const SelfShot& s : shots)
  {
    const bool reference = known.contains(s.name);
    if (!reference && stations_of[s.name].size() < 2)
    {
      single.insert(s.name);
      continue;
    }
    kept.push_back(&s);
  }
  out.single_station.assign(single.begin(), single.end());
  std::set<std::int64_t> stations;
  std::size_t common_targets = 0;
  for (const auto& [name, st] : stations_of)
  {
    if (!known.contains(name) && st.size() >= 2)
    {
      ++common_targets;
      stations.insert(st.begin(), st.end());
    }
  }
  const bool has_references = std::ranges::any_of(kept, [&](const SelfShot* s) { return known.contains(s->name); });
  if (stations_of.empty())
  {
    throw ParseError("cannot self-calibrate: no shots of static targets");
  }
  if (!has_references)
  {
    std::set<std::int64_t> all;
    for (const auto& [name, st] : stations_of)
    {
      all.insert(st.begin(), st.end());
    }
    if (all.size() < 2)
    {
      throw ParseError("cannot self-calibrate: every shot was taken from one station, and from one place a heading or "
                       "pitch bias turns every target about the observer and leaves the shots consistent with each "
                       "other (shoot the same targets from a second station a few hundred metres away, or sight "
                       "reference points and use --method full)");
    }
    if (common_targets == 0)
    {
      throw ParseError(fmt::format("cannot self-calibrate: no static target was shot from two stations (the {} "
                                   "stations each saw other targets; shoot the same targets from every station)",
        all.size()));
    }
    if (unknowns.offset)
    {
      throw ParseError("cannot estimate offset without a reference point: a horizontal observer offset common to "
                       "every station moves the whole survey and leaves every shot as it was, and one that differs "
                       "between stations cannot be told from a heading bias (or a range scale) over their baseline "
                       "(sight a reference point, or leave offset out of --estimate; offset-up, each station's height "
                       "against the first's, is seen without one)");
    }
  }
  // The frame: ENU at the first kept shot's observer.
  const LocalFrame frame(kept.front()->observation.observer);
  std::vector<Shot> adj;
  std::map<std::int64_t, std::pair<Vec3, int>> station_sum;
  for (const SelfShot* s : kept)
  {
    auto [it, added] = index.emplace(s->name, points.size());
    if (added)
    {
      Point p;
      p.name = s->name;
      if (const auto k = known.find(s->name); k != known.end())
      {
        p.reference = true;
        p.known = frame.enu(k->second->position);
        p.sigma = std::max(k->second->sigma, 1e-4);
      }
      points.push_back(std::move(p));
    }
    Point& p = points[it->second];
    p.stations.insert(s->station);
    ++p.shots;
    Shot sh;
    sh.in = s;
    sh.point = it->second;
    sh.observer = frame.enu(s->observation.observer);
    sh.to_observer_enu = LocalFrame(s->observation.observer).rotation().transpose() * frame.rotation();
    // Gauss-Newton from the uncalibrated positions: the mean of the raw shots' targets.
    p.p += frame.enu_from_ecef(locate(s->observation).ecef);
    adj.push_back(sh);
    // Eigen leaves a default vector uninitialised: each station's sum starts at zero.
    const auto at = station_sum.try_emplace(s->station, Vec3::Zero(), 0).first;
    at->second.first += sh.observer;
    ++at->second.second;
  }
  for (Point& p : points)
  {
    p.p /= static_cast<double>(p.shots);
  }
  out.stations = station_sum.size();
  // With offset-up and several stations, each station's own height offset is an unknown: every
  // station's but the first's without a known point (a height offset common to all moves the whole
  // survey up or down; the first station is the datum), on top of the common one with known points.
  std::vector<std::int64_t> own_up;
  if (unknowns.offset_up && station_sum.size() >= 2)
  {
    for (auto it = std::next(station_sum.begin()); it != station_sum.end(); ++it)
    {
      own_up.push_back(it->first);
    }
    for (Shot& sh : adj)
    {
      const auto at = std::ranges::find(own_up, sh.in->station);
      sh.up_column = at == own_up.end() ? -1 : kGlobals + static_cast<int>(at - own_up.begin());
    }
  }
  out.reference_points = static_cast<std::size_t>(std::ranges::count_if(points, [](const Point& p) { return p.reference; }));
  if (!has_references)
  {
    std::vector<Vec3> where;
    for (const auto& [station, sum] : station_sum)
    {
      where.push_back(sum.first / static_cast<double>(sum.second));
    }
    double baseline = 0;
    for (const Vec3& a : where)
    {
      for (const Vec3& b : where)
      {
        baseline = std::max(baseline, std::hypot(a.x() - b.x(), a.y() - b.y()));
      }
    }
    if (baseline < kMinBaselineM)
    {
      throw ParseError(fmt::format("cannot self-calibrate: the {} stations stand within {:.1f} m of each other "
                                   "horizontally, and without a baseline between them a heading bias turns every target "
                                   "about them all alike (move a few hundred metres between stations)",
        station_sum.size(), baseline));
    }
    // Stations on one line through the targets: the lines of sight to each target do not cross.
    // With ranges the unknowns are still formally separable (a heading bias moves a target by each
    // station's distance times the bias, and the distances differ by the baseline), but only by
    // that difference, weaker than a crossing by the ratio of distance to baseline and no better
    // than the stations' own GNSS errors over the baseline; the method rests on crossing lines.
    double widest = 0;
    std::string widest_at;
    for (const Point& p : points)
    {
      if (p.reference)
      {
        continue;
      }
      for (auto a = p.stations.begin(); a != p.stations.end(); ++a)
      {
        for (auto b = std::next(a); b != p.stations.end(); ++b)
        {
          const auto& [sa, na] = station_sum.at(*a);
          const auto& [sb, nb] = station_sum.at(*b);
          const Vec3 da = p.p - sa / static_cast<double>(na);
          const Vec3 db = p.p - sb / static_cast<double>(nb);
          const double angle =
            std::abs(std::atan2(da.x() * db.y() - da.y() * db.x(), da.x() * db.x() + da.y() * db.y())) / kDeg;
          const double between_lines = std::min(angle, 180 - angle);
          if (between_lines >= widest)
          {
            widest = between_lines;
            widest_at = p.name;
          }
        }
      }
    }
    if (widest < kMinIntersectionDeg)
    {
      throw ParseError(fmt::format("cannot self-calibrate: the lines of sight to a common target meet at {:.1f} deg "
                                   "at most (at '{}'), below {:.0f} deg: the stations stand on one line through the "
                                   "targets, or too close together for the distance to them, so no two shots cross and a "
                                   "heading or pitch bias shows only as a difference of distance along the line of sight, "
                                   "which the stations' GNSS errors blur (shoot the common targets from stations 30 deg "
                                   "or more apart as seen from them)",
        widest, widest_at, kMinIntersectionDeg));
    }
  }

  Adjustment adjustment(points, adj, unknowns, model, own_up, has_references);
  const auto ng = static_cast<Eigen::Index>(adjustment.columns().size());
  const int nc = adjustment.calibration_columns();
  std::vector<Point> start = points;
  std::size_t removed = 0;
  for (;;)
  {
    points = start;
    Solution sol = adjustment.solve();
    CalibrationResult& r = out.result;
    r = CalibrationResult{};
    r.method = CalibrationMethod::self;
    r.iterations = sol.iterations;
    r.calibration.heading_bias = sol.x[kHeading] / kDeg;
    r.calibration.pitch_bias = sol.x[kPitch] / kDeg;
    r.calibration.range_scale = 1 + sol.x[kScale];
    r.calibration.observer_offset_enu = sol.x.segment<3>(kEast);
    r.degrees_of_freedom = sol.dof;
    r.chi_square = sol.chi_square;
    r.chi_square_limit = sol.dof > 0 ? chi_square_quantile(0.99, sol.dof) : 0;
    r.variance_factor = sol.dof > 0 ? sol.chi_square / sol.dof : std::nan("");
    const double factor = sol.dof > 0 ? std::max(1.0, r.variance_factor) : 1.0;
    r.covariance = sol.q_gg.topLeftCorner(nc, nc) * factor;
    for (int c = 0; c < nc; ++c)
    {
      const int g = adjustment.columns()[static_cast<std::size_t>(c)];
      r.parameters.emplace_back(adjustment.name(g));
      const double unit = g <= kPitch ? 1 / kDeg : 1.0;
      r.covariance.row(c) *= unit;
      r.covariance.col(c) *= unit;
    }
    if (!own_up.empty())
    {
      std::vector<std::int64_t> ids;
      for (const auto& [station, sum] : station_sum)
      {
        ids.push_back(station);
      }
      r.calibration.stations = station_offsets(r, sol.x, ids, own_up, has_references, model);
    }
    const bool global_fails = sol.dof > 0 && r.chi_square > r.chi_square_limit;
    // Per shot: the residuals, Baarda's w of each observation, and the corrected shot's target
    // against the adjusted one.
    std::size_t worst = adj.size();
    double worst_w = 0;
    std::vector<std::string> flagged;
    std::vector<std::string> excluded;
    double sum_sq = 0;
    int n_used = 0;
    for (std::size_t i = 0; i < adj.size(); ++i)
    {
      const Shot& s = adj[i];
      const Point& p = points[s.point];
      const Linear l = adjustment.linear(s, sol.x);
      SightingResidual sr;
      sr.name = s.in->name;
      sr.line = s.in->line;
      sr.heading_deg = l.r[0] / kDeg;
      sr.pitch_deg = l.r[1] / kDeg;
      sr.range_m = l.r[2];
      const TargetFix fix = locate(apply(r.calibration, s.in->observation, s.in->station));
      sr.position_enu = LocalFrame(s.in->observation.observer).rotate_to_enu(fix.ecef - frame.ecef_from_enu(p.p));
      if (!s.used)
      {
        sr.w_max = s.removed_w;
        sr.blunder = true;
        excluded.push_back(fmt::format("{} (w = {:.1f})", shot_label(*s.in), sr.w_max));
        r.residuals.push_back(std::move(sr));
        continue;
      }
      // w_k = (D^-1 v)_k / sqrt((D^-1 - D^-1 A Q A^T D^-1)_kk), A over the globals and this point.
      Eigen::MatrixXd a(3, ng + 3);
      for (Eigen::Index c = 0; c < ng; ++c)
      {
        a.col(c) = l.ag.col(adjustment.columns()[static_cast<std::size_t>(c)]);
      }
      a.rightCols<3>() = l.ap;
      Eigen::MatrixXd q(ng + 3, ng + 3);
      q.topLeftCorner(ng, ng) = sol.q_gg;
      q.topRightCorner(ng, 3) = sol.q_gp[s.point];
      q.bottomLeftCorner(3, ng) = sol.q_gp[s.point].transpose();
      q.bottomRightCorner<3, 3>() = sol.q_pp[s.point];
      const Mat3 d_inv = l.d.inverse();
      const Vec3 dv = d_inv * l.r;
      const Eigen::MatrixXd da = d_inv * a;
      const Mat3 mm = d_inv - da * q * da.transpose();
      for (int k = 0; k < 3; ++k)
      {
        if (mm(k, k) > 1e-12 * d_inv(k, k))
        {
          sr.w_max = std::max(sr.w_max, std::abs(dv[k]) / std::sqrt(mm(k, k)));
        }
      }
      const double rest_dof = r.degrees_of_freedom - 3;
      const double rest_factor = rest_dof > 0 ? std::max(1.0, (r.chi_square - sr.w_max * sr.w_max) / rest_dof) : 1.0;
      sr.blunder = global_fails && sr.w_max / std::sqrt(rest_factor) > kWCritical;
      if (sr.blunder)
      {
        flagged.push_back(fmt::format("{} (w = {:.1f})", shot_label(*s.in), sr.w_max));
        if (sr.w_max > worst_w)
        {
          worst_w = sr.w_max;
          worst = i;
        }
      }
      sum_sq += sr.position_enu.squaredNorm();
      ++n_used;
      r.residuals.push_back(std::move(sr));
    }
    r.residual_rms_m = std::sqrt(sum_sq / std::max(1, n_used));
    // Data snooping: leave out the worst shot while the global test fails, at most a fifth of
    // them, and only while its target keeps two stations (or is a reference point).
    if (worst < adj.size() && 5 * (removed + 1) <= adj.size())
    {
      const Shot& w = adj[worst];
      std::set<std::int64_t> left;
      for (const Shot& s : adj)
      {
        if (s.used && s.point == w.point && &s != &w)
        {
          left.insert(s.in->station);
        }
      }
      if (points[w.point].reference ? !left.empty() : left.size() >= 2)
      {
        adj[worst].used = false;
        adj[worst].removed_w = worst_w;
        ++removed;
        continue;
      }
    }
    const std::string excluded_note = excluded.empty() ? "" : "; blunders excluded from the estimate: " + join(excluded);
    if (!flagged.empty())
    {
      r.verdict = fmt::format("blunder suspected in {}: chi-square {:.1f} with {} dof (99 % limit {:.1f}); remove or "
                              "re-shoot and calibrate again{}",
        join(flagged), r.chi_square, r.degrees_of_freedom, r.chi_square_limit, excluded_note);
    }
    else if (global_fails)
    {
      r.verdict = fmt::format("model does not fit: chi-square {:.1f} with {} dof exceeds the 99 % limit {:.1f}, "
                              "variance factor {:.2f} (the sensor model's random errors are too small, a target moved, "
                              "or an unknown is missing); the covariance is scaled by the variance factor{}",
        r.chi_square, r.degrees_of_freedom, r.chi_square_limit, r.variance_factor, excluded_note);
    }
    else if (!excluded.empty())
    {
      r.verdict = fmt::format("ok after excluding blunders: {}; check those shots", join(excluded));
    }
    else
    {
      r.verdict = "ok";
    }
    // The adjusted targets, in ENU at each (the frame rotated there).
    for (std::size_t j = 0; j < points.size(); ++j)
    {
      SelfTarget t;
      t.name = points[j].name;
      t.position = frame.geodetic(points[j].p);
      const Mat3 rot = LocalFrame(t.position).rotation().transpose() * frame.rotation();
      // The variance factor scales what the shots say, not the prior of the GNSS error common
      // to every station, which no shot sees without a reference point.
      const Mat3 common = out.reference_points == 0 && !unknowns.offset
                            ? Vec3(model.east.bias * model.east.bias, model.north.bias * model.north.bias,
                                model.up.bias * model.up.bias)
                                .asDiagonal()
                                .toDenseMatrix()
                            : Mat3::Zero();
      t.covariance = rot * ((sol.q_pp[j] - common) * factor + common) * rot.transpose();
      t.shots = points[j].shots;
      t.stations = points[j].stations.size();
      t.reference = points[j].reference;
      out.targets.push_back(std::move(t));
    }
    break;
  }
  out.unobservable =
    out.reference_points == 0
      ? fmt::format("a GNSS error common to every station moves the whole survey, stations and targets together, and "
                    "cannot be seen without a known point: it is not estimated and stays in every target's "
                    "uncertainty (the sensor model's GNSS systematic part, east {:.3f} north {:.3f} up {:.3f} m)",
          model.east.bias, model.north.bias, model.up.bias)
      : fmt::format("a GNSS error common to every station moves the whole survey; here {} reference point{} tie{} it, "
                    "as well as their coordinates' 1-sigma allow{}",
          out.reference_points, out.reference_points == 1 ? "" : "s", out.reference_points == 1 ? "s" : "",
          unknowns.offset ? " (the offset is estimated)" : "");
  return out;
}

} // namespace tnav
