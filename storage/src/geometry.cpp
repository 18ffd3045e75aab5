#include <tnav/storage/geometry.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

namespace tnav::storage
{
namespace
{

template <typename T>
T read_as(std::span<const std::uint8_t> bytes, std::size_t offset, bool little)
{
  std::array<std::uint8_t, sizeof(T)> raw{};
  std::memcpy(raw.data(), bytes.data() + offset, sizeof(T));
  if (little != (std::endian::native == std::endian::little))
  {
    std::reverse(raw.begin(), raw.end());
  }
  T value;
  std::memcpy(&value, raw.data(), sizeof(T));
  return value;
}

template <typename T>
void write_le(std::uint8_t* out, T value)
{
  std::array<std::uint8_t, sizeof(T)> raw{};
  std::memcpy(raw.data(), &value, sizeof(T));
  if constexpr (std::endian::native != std::endian::little)
  {
    std::reverse(raw.begin(), raw.end());
  }
  std::memcpy(out, raw.data(), sizeof(T));
}

} // namespace

std::array<std::uint8_t, 37> point_z_blob(const Geodetic& position, std::int32_t srs_id)
{
  std::array<std::uint8_t, 37> b{};
  b[0] = 'G';
  b[1] = 'P';
  b[2] = 0;    // version 1 of the blob format
  b[3] = 0x01; // little-endian, no envelope, not empty, standard
  write_le(b.data() + 4, srs_id);
  b[8] = 0x01; // WKB little-endian
  write_le(b.data() + 9, std::uint32_t{1001}); // ISO WKB PointZ
  write_le(b.data() + 13, position.lon);
  write_le(b.data() + 21, position.lat);
  write_le(b.data() + 29, position.h);
  return b;
}

std::vector<std::uint8_t> line_string_z_blob(std::span<const Geodetic> points, std::int32_t srs_id)
{
  std::vector<std::uint8_t> b(8 + 48 + 9 + 24 * points.size());
  b[0] = 'G';
  b[1] = 'P';
  b[2] = 0;
  b[3] = 0x01 | (2 << 1); // little-endian, XYZ envelope
  write_le(b.data() + 4, srs_id);
  double min_x = INFINITY, max_x = -INFINITY, min_y = INFINITY, max_y = -INFINITY, min_z = INFINITY, max_z = -INFINITY;
  for (const Geodetic& p : points)
  {
    min_x = std::min(min_x, p.lon);
    max_x = std::max(max_x, p.lon);
    min_y = std::min(min_y, p.lat);
    max_y = std::max(max_y, p.lat);
    min_z = std::min(min_z, p.h);
    max_z = std::max(max_z, p.h);
  }
  const double envelope[] = {min_x, max_x, min_y, max_y, min_z, max_z};
  for (std::size_t k = 0; k < 6; ++k)
  {
    write_le(b.data() + 8 + 8 * k, envelope[k]);
  }
  std::uint8_t* w = b.data() + 56;
  w[0] = 0x01;
  write_le(w + 1, std::uint32_t{1002}); // ISO WKB LineStringZ
  write_le(w + 5, static_cast<std::uint32_t>(points.size()));
  for (std::size_t k = 0; k < points.size(); ++k)
  {
    write_le(w + 9 + 24 * k, points[k].lon);
    write_le(w + 17 + 24 * k, points[k].lat);
    write_le(w + 25 + 24 * k, points[k].h);
  }
  return b;
}

std::optional<GeometryEnvelope> read_envelope(std::span<const std::uint8_t> blob)
{
  if (blob.size() < 8 || blob[0] != 'G' || blob[1] != 'P' || blob[2] != 0)
  {
    return std::nullopt;
  }
  const std::uint8_t flags = blob[3];
  const bool little = (flags & 0x01) != 0;
  const int envelope = (flags >> 1) & 0x07;
  static constexpr std::array<std::size_t, 5> envelope_bytes{0, 32, 48, 48, 64};
  if (envelope > 4)
  {
    return std::nullopt;
  }
  GeometryEnvelope g;
  g.empty = (flags & 0x10) != 0;
  g.srs_id = read_as<std::int32_t>(blob, 4, little);
  const std::size_t wkb = 8 + envelope_bytes[static_cast<std::size_t>(envelope)];
  if (blob.size() < wkb + 5)
  {
    return std::nullopt;
  }
  const bool wkb_little = blob[wkb] == 0x01;
  const std::uint32_t type = read_as<std::uint32_t>(blob, wkb + 1, wkb_little);
  // ISO dimension offsets (1000 Z, 2000 M, 3000 ZM) and the EWKB flags some writers use.
  const std::uint32_t ewkb_z = 0x80000000U;
  const std::uint32_t ewkb_m = 0x40000000U;
  const std::uint32_t plain = type & ~(ewkb_z | ewkb_m);
  g.wkb_type = plain % 1000;
  const std::uint32_t dim = plain / 1000;
  const bool has_z = dim == 1 || dim == 3 || (type & ewkb_z) != 0;
  const bool has_m = dim == 2 || dim == 3 || (type & ewkb_m) != 0;
  if (envelope != 0)
  {
    g.min_x = read_as<double>(blob, 8, little);
    g.max_x = read_as<double>(blob, 16, little);
    g.min_y = read_as<double>(blob, 24, little);
    g.max_y = read_as<double>(blob, 32, little);
    if (envelope == 2 || envelope == 4)
    {
      g.min_z = read_as<double>(blob, 40, little);
      g.max_z = read_as<double>(blob, 48, little);
    }
    return g;
  }
  if (g.empty)
  {
    return g;
  }
  if (g.wkb_type != 1)
  {
    return std::nullopt; // a non-point without an envelope: its bounds need a full WKB parse
  }
  const std::size_t coords = 2 + (has_z ? 1 : 0) + (has_m ? 1 : 0);
  if (blob.size() < wkb + 5 + 8 * coords)
  {
    return std::nullopt;
  }
  const double x = read_as<double>(blob, wkb + 5, wkb_little);
  const double y = read_as<double>(blob, wkb + 13, wkb_little);
  if (std::isnan(x) && std::isnan(y))
  {
    g.empty = true; // WKB has no empty point: writers use NaN coordinates
    return g;
  }
  g.min_x = g.max_x = x;
  g.min_y = g.max_y = y;
  if (has_z)
  {
    const double z = read_as<double>(blob, wkb + 21, wkb_little);
    g.min_z = z;
    g.max_z = z;
  }
  return g;
}

std::optional<Geodetic> read_point_z(std::span<const std::uint8_t> blob)
{
  const std::optional<GeometryEnvelope> g = read_envelope(blob);
  if (!g || g->empty || g->wkb_type != 1 || g->min_x != g->max_x || g->min_y != g->max_y || !g->min_z)
  {
    return std::nullopt;
  }
  return Geodetic{g->min_y, g->min_x, *g->min_z};
}

} // namespace tnav::storage
