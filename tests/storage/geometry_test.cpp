// GeoPackage geometry blobs: the bytes GDAL writes, and the envelope the SQL functions read.

#include <tnav/storage/geometry.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace
{

std::string hex(std::span<const std::uint8_t> bytes)
{
  static constexpr char digits[] = "0123456789ABCDEF";
  std::string s;
  for (const std::uint8_t b : bytes)
  {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

std::vector<std::uint8_t> unhex(std::string_view s)
{
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < s.size(); i += 2)
  {
    out.push_back(static_cast<std::uint8_t>(std::stoi(std::string(s.substr(i, 2)), nullptr, 16)));
  }
  return out;
}

// `ogr2ogr -a_srs EPSG:4979` of POINT Z (13.405 52.52 34.5), read back with sqlite3 hex(geom).
constexpr std::string_view kGdalPoint = "475000017313000001E90300008FC2F5285CCF2A40C3F5285C8F424A400000000000404140";

TEST(GeometryBlob, PointZIsByteIdenticalToGdal)
{
  EXPECT_EQ(hex(tnav::storage::point_z_blob({52.52, 13.405, 34.5})), kGdalPoint);
}

TEST(GeometryBlob, ReadsGdalPoint)
{
  const auto blob = unhex(kGdalPoint);
  const auto g = tnav::storage::read_envelope(blob);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->srs_id, 4979);
  EXPECT_EQ(g->wkb_type, 1U);
  EXPECT_FALSE(g->empty);
  EXPECT_EQ(g->min_x, 13.405);
  EXPECT_EQ(g->max_x, 13.405);
  EXPECT_EQ(g->min_y, 52.52);
  EXPECT_EQ(*g->min_z, 34.5);
  const auto p = tnav::storage::read_point_z(blob);
  ASSERT_TRUE(p);
  EXPECT_EQ(*p, (tnav::Geodetic{52.52, 13.405, 34.5}));
}

TEST(GeometryBlob, ReadsAnXyzEnvelopeAndBigEndian)
{
  // Flags 0x04: big-endian header, envelope 2 (xyz, 48 bytes); then a big-endian WKB PointZ.
  std::vector<std::uint8_t> b{'G', 'P', 0, 0x04, 0, 0, 0x13, 0x73};
  const auto put = [&](double v) {
    std::uint8_t raw[8];
    std::memcpy(raw, &v, 8);
    for (int i = 7; i >= 0; --i)
    {
      b.push_back(raw[i]);
    }
  };
  for (const double v : {1.0, 2.0, 3.0, 4.0, 5.0, 6.0})
  {
    put(v);
  }
  b.insert(b.end(), {0x00, 0x00, 0x00, 0x03, 0xE9});
  put(1.0);
  put(3.0);
  put(5.0);
  const auto g = tnav::storage::read_envelope(b);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->srs_id, 4979);
  EXPECT_EQ(g->min_x, 1.0);
  EXPECT_EQ(g->max_x, 2.0);
  EXPECT_EQ(g->min_y, 3.0);
  EXPECT_EQ(g->max_y, 4.0);
  EXPECT_EQ(*g->min_z, 5.0);
  EXPECT_EQ(*g->max_z, 6.0);
}

TEST(GeometryBlob, EmptyAndInvalid)
{
  std::vector<std::uint8_t> empty{'G', 'P', 0, 0x11, 0xB3, 0x10, 0, 0, 0x01, 0xE9, 0x03, 0, 0};
  const auto g = tnav::storage::read_envelope(empty);
  ASSERT_TRUE(g);
  EXPECT_TRUE(g->empty);
  EXPECT_FALSE(tnav::storage::read_point_z(empty));

  std::vector<std::uint8_t> not_gp(37, 0);
  EXPECT_FALSE(tnav::storage::read_envelope(not_gp));
  auto truncated = unhex(kGdalPoint);
  truncated.resize(30);
  EXPECT_FALSE(tnav::storage::read_envelope(truncated));
}

} // namespace
