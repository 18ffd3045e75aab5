#pragma once
/// @file
/// The all-pairs measure table (`tnav measure --all`) as one batch: for every pair i < j of a set
/// of targets, the inverse of inverse.hpp from i to j and its 1-sigma uncertainty from the
/// covariance of the difference (shot.hpp `difference_covariance`, uncertainty.hpp `inverse_uncertainty`),
/// split across threads. Per target, its ECEF position, its ENU frame and its errors
/// (`EstimateErrors`) are computed once instead of once per pair; the geodesic (GeographicLib
/// `Geodesic::Inverse`) is the per-pair cost that remains. Agrees with the pair-by-pair
/// computation to rounding (tests/core/pairs_test.cpp).
///
/// Thread safety: reentrant.

#include <tnav/core/inverse.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/uncertainty.hpp>

#include <cstddef>
#include <span>
#include <vector>

namespace tnav
{

/// One row of the table.
struct PairMeasure
{
  std::size_t from = 0; ///< index of the first target
  std::size_t to = 0;   ///< index of the second
  Inverse inverse;
  InverseUncertainty sigma;
};

/// Every pair (i, j), i < j, in the order i then j, of the targets at `positions` (WGS84), each
/// with the errors of its estimate (shot.hpp `EstimateErrors`: `shot_errors` of a shot, or a named
/// target's), the sigmas those of shot.hpp's `measure_uncertainty`. Throws std::invalid_argument
/// when the sizes differ.
[[nodiscard]] std::vector<PairMeasure> measure_all_pairs(
  std::span<const Geodetic> positions, std::span<const EstimateErrors> targets, BatchOptions options = {});

/// The pairs at positions [first, first + count) of that order (fewer at its end), each computed
/// as measure_all_pairs computes it: a table written a block at a time. Throws
/// std::invalid_argument when the sizes differ.
[[nodiscard]] std::vector<PairMeasure> measure_pairs(std::span<const Geodetic> positions,
  std::span<const EstimateErrors> targets, std::size_t first, std::size_t count, BatchOptions options = {});

} // namespace tnav
