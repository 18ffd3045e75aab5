#pragma once
/// @file
/// What separates two stored targets, as `tnav measure` prints it; shared with `tnav survey`'s
/// `measure` so both print the same numbers.

#include <tnav/core/inverse.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace tnav::ops
{

/// The latest fix of each target name, in order of first appearance (rows in observation order).
struct LatestTargets
{
  explicit LatestTargets(const std::vector<storage::TargetRow>& rows);

  /// The latest fix named `name`. Throws tnav::Error naming `file`, `where` (e.g. "session 's1'")
  /// and the names there are when there is none.
  [[nodiscard]] const storage::TargetRow& find(
    const std::string& name, const std::string& file, const std::string& where) const;

  std::map<std::string, const storage::TargetRow*> latest;
  std::vector<const storage::TargetRow*> order;
};

/// 1-sigma of the measures from `a` to `b`: core `measure_uncertainty` of their derived shots
/// (each under its own model; shots of one session share its systematic errors).
[[nodiscard]] InverseUncertainty measure_uncertainty(const storage::TargetRow& a, const storage::TargetRow& b);

/// `{"from", "to", "slant_range", "horizontal_range", "height_difference", "azimuth", "elevation",
/// "sigma": {...}}`.
[[nodiscard]] nlohmann::ordered_json measure_json(
  const storage::TargetRow& a, const storage::TargetRow& b, const Inverse& inv, const InverseUncertainty& sigma);
[[nodiscard]] nlohmann::ordered_json measure_json(const storage::TargetRow& a, const storage::TargetRow& b);

/// Prints the measure from `a` to `b` as a table on stdout.
void print_measure(const storage::TargetRow& a, const storage::TargetRow& b);

} // namespace tnav::ops
