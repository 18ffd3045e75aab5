#pragma once
/// @file
/// The sensor-model options shared by the subcommands that report uncertainty.

#include <tnav/core/uncertainty.hpp>

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <string>

namespace tnav::ops
{

/// The options as typed; empty means "keep the base model's value".
struct SensorOptions
{
  std::string base = "paper";
  std::string bias_position, sigma_position;
  std::string bias_heading, sigma_heading;
  std::string bias_pitch, sigma_pitch;
  std::string bias_range, sigma_range;
};

/// Adds `--sensor paper|zero` and the `--bias-*` / `--sigma-*` options to `cmd`.
void add_sensor_options(CLI::App& cmd, SensorOptions& options);

/// Whether any option differs from its default (`--sensor paper`, no `--bias-*` / `--sigma-*`).
[[nodiscard]] bool given(const SensorOptions& options);

/// The model the options describe, or a UsageError naming the option.
[[nodiscard]] SensorModel sensor_model_from(const SensorOptions& options);

/// `{"position_enu_m": {"bias": [...], "sigma": [...]}, "heading_deg": {...}, ...}`.
[[nodiscard]] nlohmann::ordered_json to_json(const SensorModel& model);

/// The accuracy figures as JSON: covariance, sigmas, ellipsoid, CEP50, CE90, LE90, SEP50, SEP90.
[[nodiscard]] nlohmann::ordered_json to_json(const Covariance3& enu, const Accuracy& accuracy);

} // namespace tnav::ops
