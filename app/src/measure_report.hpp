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

namespace tnav::app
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

/// The sensor model a stored target's figures are computed under: its session's model after the
/// active calibration when the target is calibrated, the session's model as imported otherwise.
[[nodiscard]] SensorModel target_model(const storage::Project& project, const storage::TargetRow& t);

/// 1-sigma of the measures under `model`: the systematic errors two shots of one set-up share
/// cancel where the geometry allows, and the observer's position error entirely when both were
/// shot from one fix.
[[nodiscard]] InverseUncertainty measure_uncertainty(
  const storage::TargetRow& a, const storage::TargetRow& b, const SensorModel& model);

/// `{"from", "to", "slant_range", "horizontal_range", "height_difference", "azimuth", "elevation",
/// "sigma": {...}}`.
[[nodiscard]] nlohmann::ordered_json measure_json(
  const storage::TargetRow& a, const storage::TargetRow& b, const Inverse& inv, const SensorModel& model);

/// Prints the measure from `a` to `b` as a table on stdout.
void print_measure(const storage::TargetRow& a, const storage::TargetRow& b, const SensorModel& model);

} // namespace tnav::app
