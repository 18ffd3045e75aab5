#include "project_io.hpp"

#include "output.hpp"

#include <tnav/core/csv.hpp>

namespace tnav::app
{

storage::Project open_project(const std::string& file, bool write)
{
  return storage::Project::open(file, write ? storage::OpenMode::read_write : storage::OpenMode::read_only);
}

nlohmann::ordered_json target_json(const storage::TargetRow& t)
{
  const auto optional = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nullptr; };
  return {
    {"name", t.name},
    {"session", t.session},
    {"time", format_time_iso8601(t.time)},
    {"lat", t.position.lat},
    {"lon", t.position.lon},
    {"h", t.position.h},
    {"enu", json_array(t.enu)},
    {"ce90", optional(t.ce90)},
    {"le90", optional(t.le90)},
    {"sep", optional(t.sep)},
    {"calibrated", t.calibrated},
    {"calibration_id", t.calibration_id ? nlohmann::ordered_json(*t.calibration_id) : nullptr},
  };
}

} // namespace tnav::app
