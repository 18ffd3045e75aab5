#pragma once
/// @file
/// Transitional: the NMEA reader moved to tnav/core/io/nmea.hpp, ShotSigma and sensor_model_for to
/// tnav/core/shot_sigma.hpp. This forwarding header keeps code of branches being merged building;
/// remove it (and core/compat/) once nothing includes it.

#include <tnav/core/io/nmea.hpp>
#include <tnav/core/shot_sigma.hpp>
