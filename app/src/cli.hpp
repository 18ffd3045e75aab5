#pragma once
/// @file
/// The `tnav` command line: one CLI11 app, one subcommand per file (`cmd_*.cpp`).

#include <CLI/CLI.hpp>

#include <string>
#include <string_view>

namespace tnav
{
struct Geodetic;
}

namespace tnav::app
{

/// Parses the command line, runs the subcommand, and maps errors to exit codes: 0 on success,
/// 1 for a tnav::Error, 2 for a usage error (bad or missing option). Never throws.
int run(int argc, char** argv);

void add_locate(CLI::App& app);
void add_inverse(CLI::App& app);
void add_bench(CLI::App& app);
void add_simulate(CLI::App& app);
void add_calibrate(CLI::App& app);
void add_new(CLI::App& app);
void add_import(CLI::App& app);
void add_sessions(CLI::App& app);
void add_targets(CLI::App& app);
void add_measure(CLI::App& app);
void add_export(CLI::App& app);
void add_rename(CLI::App& app);
void add_delete(CLI::App& app);
void add_restore(CLI::App& app);
void add_snapshot(CLI::App& app);
void add_view(CLI::App& app);
void add_nmea(CLI::App& app);
void add_demo(CLI::App& app);
void add_survey(CLI::App& app);
void add_repair(CLI::App& app);
void add_report(CLI::App& app);
void add_merge(CLI::App& app);
void add_cot_send(CLI::App& app);
void add_push(CLI::App& app);
void add_pull(CLI::App& app);
void add_crs(CLI::App& app);

/// The value of a numeric option, or a UsageError naming `option`, the value and what was
/// expected (`expected` is the phrase after "expected", e.g. "degrees in [-90, 90]").
double number_option(const std::string& value, std::string_view option);
/// `LAT,LON,H` given to `option` (decimal degrees or DMS with hemispheres, a height with an
/// optional unit: core parse_geodetic), or a UsageError.
Geodetic position_option(const std::string& value, std::string_view option);
/// An angle in degrees given to `option` (degrees, DMS or mils: core parse_angle), or a UsageError.
double angle_option(const std::string& value, std::string_view option);
/// A length in metres given to `option` (metres, or with a unit m, ft, usft: core parse_length),
/// or a UsageError.
double length_option(const std::string& value, std::string_view option);

} // namespace tnav::app
