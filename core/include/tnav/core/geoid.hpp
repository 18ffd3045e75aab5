#pragma once
/// @file
/// A geoid model: the separation N between the WGS84 ellipsoid and the geoid (mean sea level), so
/// that an ellipsoidal height is h = H + N for an altitude H above mean sea level. The model is a
/// grid read through PROJ; no PROJ type appears here (docs/developer-guide.md, "The geoid").

#include <memory>
#include <string>

namespace tnav
{

class Geoid
{
public:
  /// EGM96 on its 15-minute grid, `egm96_15.gtx` (Debian's proj-data). Loaded on the first call,
  /// once, thread-safely; a tnav::Error naming the grid and where it was looked for if it is
  /// missing (and the next call tries again).
  [[nodiscard]] static const Geoid& egm96();

  /// A geoid grid PROJ can find by this name (or a path); a tnav::Error if it cannot be opened.
  explicit Geoid(const std::string& grid);
  ~Geoid();
  Geoid(const Geoid&) = delete;
  Geoid& operator=(const Geoid&) = delete;

  /// N in metres at a WGS84 latitude and longitude (degrees), bilinear in the grid. Thread-safe.
  /// A tnav::Error for a latitude outside [-90, 90] or a non-finite input.
  [[nodiscard]] double separation(double lat, double lon) const;
  /// The model's name for messages, e.g. "EGM96 (egm96_15.gtx)".
  [[nodiscard]] std::string name() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace tnav
