#include <tnav/core/sighting.hpp>

namespace tnav
{

std::string_view to_string(SightingKind kind)
{
  return kind == SightingKind::target ? "target" : "reference";
}

std::string_view to_string(Motion motion)
{
  return motion == Motion::moving ? "moving" : "static";
}

std::optional<Motion> parse_motion(std::string_view text)
{
  if (text == "static")
  {
    return Motion::static_target;
  }
  if (text == "moving")
  {
    return Motion::moving;
  }
  return std::nullopt;
}

} // namespace tnav
