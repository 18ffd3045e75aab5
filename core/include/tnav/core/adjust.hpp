#pragma once
/// @file
/// A static target adjusted from all its shots, and whether its shots say it is static at all.
///
/// The model of the shots of one static target at X (ECEF): shot i of set-up s measures
/// `y_i = X + M_i b_s + e_i`, where
/// - `b_s` are the systematic errors of set-up s (the error parameters of uncertainty.hpp with a
///   systematic part: observer position, heading, pitch, range), shared by all its shots, with the
///   prior covariance `P_s` of their systematic variances; set-ups are independent;
/// - `M_i = R_i J_i` maps them to the shot's target in ECEF (`J_i` the shot's Jacobian in its
///   observer's ENU frame, `R_i` that frame's rotation);
/// - `e_i` is the shot's own noise, `R_i J_i N_i J_i^T R_i^T` with `N_i` its random variances (and
///   a floor of 1 mm^2 per axis). The tests below count, for a source with no random part, its
///   systematic variance as noise as well (track.hpp `track_noise_model`: the model says nothing of
///   how that source varies from shot to shot, so a scatter it does not explain is not a motion).
///
/// The estimate is generalised least squares with that full covariance (`C_s = D_s + M_s P_s
/// M_s^T` per set-up, inverted with the Woodbury identity, so the cost is linear in the number of
/// shots): five shots from one tripod leave the shared heading bias as it was, shots from two
/// stations at different bearings average it down. Its covariance is `(sum_s A^T C_s^-1 A)^-1`.
///
/// Tests (docs/method.md, "Static targets"):
/// - global: the shots agree with one point when `r^T C^-1 r` (r the residuals) is below the
///   chi-square quantile of `3 (n - 1)` degrees of freedom at `motion_probability` (99 %);
/// - each shot: `w_i = r_i^T (C_ii - Q)^-1 r_i` (Q the estimate's covariance) against the
///   chi-square quantile of 3 degrees of freedom at `blunder_probability` (99.9 %, 16.27); the
///   worst shot over it is flagged and left out and the adjustment repeated (data snooping, as
///   `calibrate` does with Baarda's test), while at least three shots remain and at most
///   `max_blunder_fraction` of them are left out.

#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>

#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace tnav
{

struct AdjustOptions
{
  /// The global test's probability: the shots agree with one point below this quantile.
  double motion_probability = 0.99;
  /// Each shot's test (3 degrees of freedom).
  double blunder_probability = 0.999;
  /// At most this fraction of the shots is left out as blunders.
  double max_blunder_fraction = 0.2;
};

/// One shot's part in an adjustment.
struct AdjustedShot
{
  Vector3 residual_enu = Vector3::Zero(); ///< shot minus estimate, ENU at the estimate (metres)
  double test = 0;      ///< w_i, chi-square of 3 degrees of freedom under no blunder
  bool blunder = false; ///< flagged and left out
};

struct StaticAdjustment
{
  Vector3 ecef = Vector3::Zero();
  Geodetic position;
  Covariance3 covariance = Covariance3::Zero(); ///< ENU at `position` (square metres)
  TargetFigures figures;
  std::vector<AdjustedShot> shots; ///< one per shot, in the order given
  std::size_t used = 0;            ///< shots not left out
  double chi_square = 0;           ///< the global test statistic over the used shots
  int dof = 0;                     ///< 3 (used - 1)
  double chi_square_limit = 0;     ///< its quantile at `motion_probability` (0 for one shot)
  /// The used shots agree with one point: the global test passed (always, for one shot).
  [[nodiscard]] bool consistent() const { return chi_square <= chi_square_limit || dof == 0; }
  /// The estimate's errors that another estimate may share (shot.hpp): set-up s's systematic
  /// errors through `Q A^T C_s^-1 M_s = Q g_s^T K_s^-1 P_s^-1` (g_s = sum M_i^T D_i^-1, K_s =
  /// P_s^-1 + sum M_i^T D_i^-1 M_i), each used shot's observer fix through `Q (D_i^-1 - g_s^T
  /// K_s^-1 M_i^T D_i^-1)`.
  EstimateErrors errors;
};

/// Adjusts one point from its shots: `target_ecef[i]` is shot i's target (shot.hpp `shot_fix`),
/// `terms[i]` its terms (`shot_terms`, whose `setup` says which shots share systematic errors).
/// With `snoop`, blunders are found and left out as described above. Throws std::invalid_argument
/// when the sizes differ or there is no shot.
[[nodiscard]] StaticAdjustment adjust_static(std::span<const Vector3> target_ecef, std::span<const ShotTerms> terms,
  const AdjustOptions& options = {}, bool snoop = true);

} // namespace tnav
