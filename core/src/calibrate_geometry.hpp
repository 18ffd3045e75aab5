#pragma once
// What one reference sighting says, in its own observer's ENU frame, and the 1-sigma of what it
// observes: shared by the estimators (calibrate.cpp) and the bias tracker (bias_track.cpp), and
// defined in calibrate_geometry.cpp. Private to tnav_core.

#include <tnav/core/calibrate.hpp>

#include <Eigen/Core>

#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace tnav::calibrate_detail
{

constexpr double kDeg = std::numbers::pi / 180;
// The resolution floor of the observations (see build_system in calibrate.cpp).
constexpr double kResolutionDeg = 0.001;
constexpr double kResolutionM = 0.001;

// One sighting in its own observer's ENU frame.
struct Geometry
{
  Vector3 reference_enu; // known reference from the measured observer
  const ReferenceSighting* sighting = nullptr;
};

std::vector<Geometry> geometry_of(std::span<const ReferenceSighting> sightings);

// 1-sigma of the heading, pitch (radians) and range (metres) observations of one sighting: the
// random sensor errors, the reference point's error and the observer position errors that are not
// estimated, seen from the reference's distance.
Eigen::Vector3d observation_sigmas(const Geometry& g, const SensorModel& m, const Unknowns& u);

// `NAME (line N)`, or the name when the line is unknown, for messages.
std::string sighting_label(const ReferenceSighting& s);

} // namespace tnav::calibrate_detail
