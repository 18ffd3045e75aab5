#pragma once
/// @file
/// The paper's figures, in one place: the errors of its observer's unit (the error budget of its
/// simulations, and SensorModel::paper()), the error of its reference points' known positions, the
/// period of its time-varying attitude error, and its scenario's observer. Signs are measured minus
/// true. The simulations (tnav/simulation/) and the models built from the paper's figures use these.

#include <tnav/core/types.hpp>

namespace tnav::paper
{

/// The observer position error, east and north alike (metres); the paper states no vertical one.
inline constexpr double position_error_m = 0.2;
/// The heading error of the boresight (degrees).
inline constexpr double heading_error_deg = 0.2;
/// The pitch error of the boresight (degrees).
inline constexpr double pitch_error_deg = 0.1;
/// The laser range finder's linearity: a fraction of the range (0.15 %).
inline constexpr double range_scale_error = 0.0015;
/// The 1-sigma error of a reference point's known position, per axis (metres).
inline constexpr double reference_sigma_m = 0.05;
/// The period of the time-varying attitude errors of figure 4's conditions 4 to 6,
/// `0.2 sin(2 pi t / T)` deg heading and `0.1 sin(2 pi t / T)` deg pitch (seconds).
inline constexpr double attitude_error_period_s = 50;
/// The observer of the scenario: 45 N 126 E, 200 m above the WGS84 ellipsoid (the height is a
/// choice the paper leaves open).
inline constexpr Geodetic observer{45, 126, 200};

} // namespace tnav::paper
