#include <tnav/core/adjust.hpp>

#include <tnav/core/track.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace tnav
{

namespace
{

// Sized by a set-up's systematic parameters (at most kErrorParameters): on the stack, so that the
// loops over the shots allocate nothing.
using MatrixK = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kErrorParameters, kErrorParameters>;
using MatrixK3 = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kErrorParameters, 3>;
using VectorK = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kErrorParameters, 1>;
using Matrix3K = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kErrorParameters>;

// A floor under each shot's noise (square metres): a model with no error at all would make the
// weights infinite.
constexpr double kNoiseFloor = 1e-6;

// What the adjustment needs of one shot, in ECEF.
struct ShotModel
{
  Matrix3 noise;      // D_i: the random parts (the estimate and its covariance)
  Matrix3 weight;     // D_i^-1
  Matrix3 test_noise; // the random parts, a source with none counting its systematic one (the tests)
  Matrix3 test_weight;
  Matrix3K shared;    // M_i restricted to the set-up's systematic parameters
  Matrix3 rotation;   // ENU to ECEF at the observer
};

// The shots of one set-up: their systematic parameters with a prior, and the Woodbury terms.
struct Setup
{
  std::vector<std::size_t> shots;
  std::vector<int> parameters; // indices into the error vector with a systematic variance
  VectorK prior;               // their variances
};

Matrix3 inverse3(const Matrix3& m)
{
  return m.ldlt().solve(Matrix3::Identity());
}

} // namespace

StaticAdjustment adjust_static(
  std::span<const Vector3> target_ecef, std::span<const ShotTerms> terms, const AdjustOptions& options, bool snoop)
{
  const std::size_t n = target_ecef.size();
  if (n == 0 || terms.size() != n)
  {
    throw std::invalid_argument("adjust_static: one set of terms per shot, at least one shot");
  }

  std::vector<ShotModel> model(n);
  std::map<std::int64_t, Setup> setups;
  for (std::size_t i = 0; i < n; ++i)
  {
    setups[terms[i].setup].shots.push_back(i);
  }
  for (auto& [key, setup] : setups)
  {
    const ShotTerms& first = terms[setup.shots.front()];
    for (int p = 0; p < kErrorParameters; ++p)
    {
      if (first.systematic[p] > 0)
      {
        setup.parameters.push_back(p);
      }
    }
    setup.prior.resize(static_cast<Eigen::Index>(setup.parameters.size()));
    for (std::size_t k = 0; k < setup.parameters.size(); ++k)
    {
      setup.prior[static_cast<Eigen::Index>(k)] = first.systematic[setup.parameters[k]];
    }
    for (const std::size_t i : setup.shots)
    {
      const ShotTerms& t = terms[i];
      const Matrix3 r = enu_to_ecef_rotation(to_geodetic(t.observer_ecef));
      ErrorVector noise = t.random;
      for (int p = 0; p < kErrorParameters; ++p)
      {
        if (!(noise[p] > 0))
        {
          noise[p] = t.systematic[p];
        }
      }
      model[i].noise = r * t.own * r.transpose() + kNoiseFloor * Matrix3::Identity();
      model[i].weight = inverse3(model[i].noise);
      model[i].rotation = r;
      model[i].test_noise =
        r * (t.jacobian * noise.asDiagonal() * t.jacobian.transpose()) * r.transpose() + kNoiseFloor * Matrix3::Identity();
      model[i].test_weight = inverse3(model[i].test_noise);
      const TargetJacobian m = r * t.jacobian;
      model[i].shared.resize(3, static_cast<Eigen::Index>(setup.parameters.size()));
      for (std::size_t k = 0; k < setup.parameters.size(); ++k)
      {
        model[i].shared.col(static_cast<Eigen::Index>(k)) = m.col(setup.parameters[k]);
      }
    }
  }

  StaticAdjustment out;
  out.shots.assign(n, AdjustedShot{});
  std::vector<bool> used(n, true);
  const Vector3 origin = target_ecef[0];

  Matrix3 q_used = Matrix3::Zero(); // the estimate's covariance (ECEF) over the shots used last
  std::size_t left_out = 0;
  const auto max_left_out = static_cast<std::size_t>(std::floor(options.max_blunder_fraction * static_cast<double>(n)));
  while (true)
  {
    // Normal equations over the used shots, a set-up at a time.
    Matrix3 normal = Matrix3::Zero();
    Vector3 rhs = Vector3::Zero();
    std::size_t count = 0;
    for (auto& [key, setup] : setups)
    {
      const auto k = static_cast<Eigen::Index>(setup.parameters.size());
      Matrix3 s0 = Matrix3::Zero();
      MatrixK3 g = MatrixK3::Zero(k, 3);
      MatrixK kk = MatrixK::Zero(k, k);
      Vector3 v = Vector3::Zero();
      VectorK w = VectorK::Zero(k);
      bool any = false;
      for (const std::size_t i : setup.shots)
      {
        if (!used[i])
        {
          continue;
        }
        any = true;
        ++count;
        const Vector3 y = target_ecef[i] - origin;
        const MatrixK3 mtw = model[i].shared.transpose() * model[i].weight;
        s0 += model[i].weight;
        g += mtw;
        kk += mtw * model[i].shared;
        v += model[i].weight * y;
        w += mtw * y;
      }
      if (!any)
      {
        continue;
      }
      kk.diagonal() += setup.prior.cwiseInverse();
      const Eigen::LDLT<MatrixK> solve(kk);
      normal += s0 - g.transpose() * solve.solve(g);
      rhs += v - g.transpose() * solve.solve(w);
    }
    const Matrix3 q = inverse3(normal);
    const Vector3 x = q * rhs;
    q_used = q;

    // The residuals and the global statistic r^T C^-1 r, under the tests' noise.
    double chi_square = 0;
    for (auto& [key, setup] : setups)
    {
      const auto k = static_cast<Eigen::Index>(setup.parameters.size());
      VectorK mtwr = VectorK::Zero(k);
      MatrixK kk = MatrixK::Zero(k, k);
      bool any = false;
      for (const std::size_t i : setup.shots)
      {
        if (!used[i])
        {
          continue;
        }
        any = true;
        const Vector3 r = target_ecef[i] - origin - x;
        const MatrixK3 mtw = model[i].shared.transpose() * model[i].test_weight;
        chi_square += r.dot(model[i].test_weight * r);
        mtwr += mtw * r;
        kk += mtw * model[i].shared;
      }
      if (!any)
      {
        continue;
      }
      kk.diagonal() += setup.prior.cwiseInverse();
      chi_square -= mtwr.dot(Eigen::LDLT<MatrixK>(kk).solve(mtwr));
    }
    const Vector3 ecef = origin + x;
    const Geodetic position = to_geodetic(ecef);
    const Matrix3 r_at = enu_to_ecef_rotation(position);
    std::size_t worst = n;
    double worst_test = 0;
    for (auto& [key, setup] : setups)
    {
      const MatrixK prior = setup.prior.asDiagonal();
      for (const std::size_t i : setup.shots)
      {
        const Vector3 r = target_ecef[i] - ecef;
        const Matrix3 c_ii = model[i].test_noise + model[i].shared * prior * model[i].shared.transpose();
        // A left-out shot is tested against the estimate it had no part in: C_ii + Q.
        const Matrix3 c_r = used[i] ? Matrix3(c_ii - q) : Matrix3(c_ii + q);
        const Eigen::LDLT<Matrix3> c_r_ldlt(c_r + kNoiseFloor * 1e-3 * Matrix3::Identity());
        AdjustedShot& shot = out.shots[i];
        shot.residual_enu = r_at.transpose() * r;
        shot.test = std::max(0.0, r.dot(c_r_ldlt.solve(r)));
        shot.blunder = !used[i];
        if (used[i] && shot.test > worst_test)
        {
          worst_test = shot.test;
          worst = i;
        }
      }
    }
    out.ecef = ecef;
    out.position = position;
    out.covariance = r_at.transpose() * q * r_at;
    out.covariance = 0.5 * (out.covariance + out.covariance.transpose()).eval();
    out.used = count;
    out.chi_square = std::max(0.0, chi_square);
    out.dof = 3 * (static_cast<int>(count) - 1);
    out.chi_square_limit = out.dof > 0 ? chi_square_quantile(options.motion_probability, out.dof) : 0;

    const bool can_leave_out = snoop && count >= 3 && left_out < max_left_out;
    if (!can_leave_out || worst == n || worst_test <= chi_square_quantile(options.blunder_probability, 3))
    {
      break;
    }
    used[worst] = false;
    ++left_out;
  }

  out.figures = target_figures(out.covariance); // of the last pass, the one kept
  // What the estimate shares with others, over the shots it used.
  out.errors.covariance_ecef = q_used;
  out.errors.shared.reserve(setups.size() + n);
  for (auto& [key, setup] : setups)
  {
    const auto k = static_cast<Eigen::Index>(setup.parameters.size());
    MatrixK3 g = MatrixK3::Zero(k, 3);
    MatrixK kk = MatrixK::Zero(k, k);
    bool any = false;
    for (const std::size_t i : setup.shots)
    {
      if (used[i])
      {
        any = true;
        g += model[i].shared.transpose() * model[i].weight;
        kk += model[i].shared.transpose() * model[i].weight * model[i].shared;
      }
    }
    if (!any)
    {
      continue;
    }
    kk.diagonal() += setup.prior.cwiseInverse();
    const Eigen::LDLT<MatrixK> solve(kk);
    const MatrixK3 kinv_g = solve.solve(g); // K^-1 g (k x 3)
    if (k > 0)
    {
      const Matrix3K gain = q_used * kinv_g.transpose() * setup.prior.cwiseInverse().asDiagonal();
      SharedError systematic;
      systematic.setup = key;
      for (Eigen::Index c = 0; c < k; ++c)
      {
        systematic.gain.col(setup.parameters[static_cast<std::size_t>(c)]) = gain.col(c);
        systematic.variance[setup.parameters[static_cast<std::size_t>(c)]] = setup.prior[c];
      }
      out.errors.shared.push_back(systematic);
    }
    for (const std::size_t i : setup.shots)
    {
      const ShotTerms& t = terms[i];
      if (!used[i] || !(t.random.head<3>().sum() > 0))
      {
        continue;
      }
      // D_i^-1 - g^T K^-1 M_i^T D_i^-1 = (I - (K^-1 g)^T M_i^T) D_i^-1
      const Matrix3 through = q_used * (Matrix3::Identity() - kinv_g.transpose() * model[i].shared.transpose()) *
                              model[i].weight;
      const Matrix3& r = model[i].rotation;
      SharedError fix;
      fix.setup = key;
      fix.fix = true;
      fix.observer_ecef = t.observer_ecef;
      fix.gain.leftCols<3>() = through * r * t.jacobian.leftCols<3>();
      fix.variance.head<3>() = t.random.head<3>();
      out.errors.shared.push_back(fix);
    }
  }
  return out;
}

} // namespace tnav
