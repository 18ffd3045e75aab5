#pragma once
/// @file
/// Transitional: the CSV reader moved to tnav/core/io/csv.hpp, its domain types to
/// tnav/core/sighting.hpp and the time functions to tnav/core/time.hpp. This forwarding header
/// keeps the files that branches being merged still change (app/src/survey_shell.cpp,
/// viz/src/viewer.cpp) building; remove it (and core/compat/) once nothing includes it.

#include <tnav/core/io/csv.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/time.hpp>
