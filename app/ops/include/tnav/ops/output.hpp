#pragma once
/// @file
/// How the CLI prints: JSON objects with round-trip numbers, and aligned two-column tables.

#include <tnav/core/types.hpp>

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace tnav::ops
{

/// `[x, y, z]`.
[[nodiscard]] nlohmann::ordered_json json_array(const Vector3& v);

/// Prints `j` on one line on stdout. nlohmann::ordered_json writes doubles with the shortest digits that
/// round-trip.
void print_json(const nlohmann::ordered_json& j);

/// A readable table: a title, then one `label  value` row per fact, labels aligned.
class Table
{
public:
  explicit Table(std::string title) : title_(std::move(title)) {}
  Table& row(std::string label, std::string value);
  /// Prints to stdout.
  void print() const;

private:
  std::string title_;
  std::vector<std::pair<std::string, std::string>> rows_;
};

/// Degrees with 10 decimals (1e-10 deg, about 10 micrometres on the ground).
[[nodiscard]] std::string degrees(double value);
/// Metres with 6 decimals.
[[nodiscard]] std::string metres(double value);
/// Three metre components, `e n u` or `x y z`.
[[nodiscard]] std::string metres3(const Vector3& v);

} // namespace tnav::ops
