#pragma once
/// @file
/// What the project subcommands share: opening the project file, and the JSON of a target.

#include <tnav/storage/project.hpp>

#include <nlohmann/json.hpp>

#include <string>

namespace tnav::app
{

/// Opens `file` as a tnav project; read-only when `write` is false.
[[nodiscard]] storage::Project open_project(const std::string& file, bool write);

/// `{"name", "session", "time", "lat", "lon", "h", "enu", "ce90", "le90", "sep", "calibrated",
/// "calibration_id"}` (null for unknown figures).
[[nodiscard]] nlohmann::ordered_json target_json(const storage::TargetRow& t);

} // namespace tnav::app
