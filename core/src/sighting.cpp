#include <tnav/core/sighting.hpp>

namespace tnav
{

std::string_view to_string(SightingKind kind)
{
  return kind == SightingKind::target ? "target" : "reference";
}

} // namespace tnav
