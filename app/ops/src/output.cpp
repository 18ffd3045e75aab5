#include <tnav/ops/output.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <iostream>

namespace tnav::ops
{

nlohmann::ordered_json json_array(const Vector3& v)
{
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

void print_json(const nlohmann::ordered_json& j)
{
  // A name that is not UTF-8 (from a file older than the checks at the door) is shown with U+FFFD
  // instead of failing the whole output.
  std::cout << j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << '\n';
}

Table& Table::row(std::string label, std::string value)
{
  rows_.emplace_back(std::move(label), std::move(value));
  return *this;
}

void Table::print() const
{
  std::size_t width = 0;
  for (const auto& [label, value] : rows_)
  {
    width = std::max(width, label.size());
  }
  std::string text = title_ + '\n';
  for (const auto& [label, value] : rows_)
  {
    text += fmt::format("  {:<{}}  {}\n", label, width, value);
  }
  std::cout << text;
}

std::string degrees(double value)
{
  return fmt::format("{:.10f} deg", value);
}

std::string metres(double value)
{
  return fmt::format("{:.6f} m", value);
}

std::string metres3(const Vector3& v)
{
  return fmt::format("{:.6f} {:.6f} {:.6f} m", v.x(), v.y(), v.z());
}

} // namespace tnav::ops
