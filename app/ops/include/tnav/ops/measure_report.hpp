#pragma once
/// @file
/// What separates two stored targets, as `tnav measure` prints it; shared with `tnav survey`'s
/// `measure` so both print the same numbers.

#include <tnav/ops/crs_output.hpp>

#include <tnav/core/inverse.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <nlohmann/json.hpp>

#include <map>
#include <span>
#include <string>
#include <vector>

namespace tnav::ops
{

/// Each named target (storage `name_targets`) as a row to measure from, in order of first
/// appearance: its latest shot with the position, ENU, figures and errors of the target's estimate
/// (a static target's adjusted position, a moving one's latest smoothed fix). A measure's
/// uncertainty is that of the two estimates (core `measure_uncertainty`), less what they share: the
/// systematic errors of a set-up both were shot from, the random error of a fix both were shot
/// from.
/// The row to measure named target `t` from (as LatestTargets holds it): its latest shot among
/// `shots` (the rows `t` was made from) with the position, ENU and figures of its estimate.
[[nodiscard]] storage::TargetRow latest_row(std::span<const storage::TargetRow> shots, const storage::NamedTarget& t);

struct LatestTargets
{
  explicit LatestTargets(const std::vector<storage::TargetRow>& rows);
  LatestTargets(const LatestTargets&) = delete;
  LatestTargets& operator=(const LatestTargets&) = delete;

  /// The latest fix named `name`. Throws tnav::Error naming `file`, `where` (e.g. "session 's1'")
  /// and the names there are when there is none.
  [[nodiscard]] const storage::TargetRow& find(
    const std::string& name, const std::string& file, const std::string& where) const;

  std::vector<storage::TargetRow> rows; ///< one per named target
  std::map<std::string, const storage::TargetRow*> latest;
  std::vector<const storage::TargetRow*> order;
};

/// 1-sigma of the measures from `a` to `b`: core `measure_uncertainty` of their estimates' errors
/// (storage `row_errors`; each shot under its own model, shots of one set-up sharing its
/// systematic errors).
[[nodiscard]] InverseUncertainty measure_uncertainty(const storage::TargetRow& a, const storage::TargetRow& b);

/// `{"from", "to", "slant_range", "horizontal_range", "height_difference", "azimuth", "elevation",
/// "sigma": {...}}`.
[[nodiscard]] nlohmann::ordered_json measure_json(
  const storage::TargetRow& a, const storage::TargetRow& b, const Inverse& inv, const InverseUncertainty& sigma);
[[nodiscard]] nlohmann::ordered_json measure_json(const storage::TargetRow& a, const storage::TargetRow& b);

/// Prints the measure from `a` to `b` as a table on stdout; with `crs`, the two ends in the CRS and
/// above the geoid.
void print_measure(const storage::TargetRow& a, const storage::TargetRow& b, const CrsOutput* crs = nullptr);

} // namespace tnav::ops
