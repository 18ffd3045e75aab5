// The ground under a scene (ops/ground.hpp) against the rasters' own numbers: a height model of a
// known height above the geoid, given in two CRSs, gives every grid point at that height above
// EGM96 (tnav's geoid, itself tested against its grid), and an image's pixels land where they lie.

#include <tnav/ops/ground.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/geoid.hpp>

#include <cpl_conv.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace tnav::ops
{
namespace
{

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name)
{
  const fs::path dir = fs::temp_directory_path() / ("tnav_ground_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// A GeoTIFF of `bands` bands over [x0, x1] x [y0, y1] of `srs` (axis order: x east, y north),
// each pixel's value from `value(band, column, row)` (row 0 the northern one).
template <typename F>
void write_tiff(const fs::path& file, const char* srs, double x0, double y0, double x1, double y1, int w, int h,
  int bands, GDALDataType type, F value)
{
  GDALAllRegister();
  GDALDriverH driver = GDALGetDriverByName("GTiff");
  GDALDatasetH ds = GDALCreate(driver, file.c_str(), w, h, bands, type, nullptr);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {x0, (x1 - x0) / w, 0, y1, 0, -(y1 - y0) / h};
  GDALSetGeoTransform(ds, gt);
  OGRSpatialReferenceH s = OSRNewSpatialReference(nullptr);
  OSRSetFromUserInput(s, srs);
  GDALSetSpatialRef(ds, s);
  OSRDestroySpatialReference(s);
  for (int b = 1; b <= bands; ++b)
  {
    std::vector<double> row(static_cast<std::size_t>(w));
    for (int r = 0; r < h; ++r)
    {
      for (int c = 0; c < w; ++c)
      {
        row[static_cast<std::size_t>(c)] = value(b, c, r);
      }
      ASSERT_EQ(GDALRasterIO(GDALGetRasterBand(ds, b), GF_Write, 0, r, w, 1, row.data(), w, 1, GDT_Float64, 0, 0), CE_None);
    }
  }
  GDALClose(ds);
}

viz::SceneData survey()
{
  viz::SceneData s;
  s.observers.push_back({{45.0, 126.0, 200.0}, 30});
  s.targets.push_back({"T1", {45.004, 126.005, 230.0}, std::nullopt, viz::TargetState::raw, std::nullopt, 0});
  s.targets.push_back({"T2", {44.997, 125.996, 190.0}, std::nullopt, viz::TargetState::raw, std::nullopt, 0});
  return s;
}

void expect_at_geoid_height(const viz::SceneGround& g, const Geodetic& origin, double height, double tolerance)
{
  const LocalFrame frame(origin);
  ASSERT_EQ(g.enu.size(), static_cast<std::size_t>(g.columns) * static_cast<std::size_t>(g.rows));
  std::size_t checked = 0;
  const std::size_t step = std::max<std::size_t>(1, g.enu.size() / 40);
  for (std::size_t i = 0; i < g.enu.size(); i += step)
  {
    ASSERT_TRUE(g.enu[i].allFinite()) << i;
    const Geodetic p = frame.geodetic(g.enu[i]);
    EXPECT_NEAR(p.h - Geoid::egm96().separation(p.lat, p.lon), height, tolerance) << i;
    ++checked;
  }
  EXPECT_GT(checked, 10U);
}

TEST(Ground, AHeightModelInTwoCrsGivesItsHeightsAboveTheGeoid)
{
  const fs::path dir = temp_dir("dem");
  // 250 m above EGM96 everywhere, once in geographic coordinates and once in UTM 52N.
  write_tiff(dir / "geo.tif", "EPSG:4326", 125.95, 44.96, 126.05, 45.04, 200, 160, 1, GDT_Float32,
    [](int, int, int) { return 250.0; });
  write_tiff(dir / "utm.tif", "EPSG:32652", 255000, 4980000, 272000, 4995000, 170, 150, 1, GDT_Float32,
    [](int, int, int) { return 250.0; });
  for (const char* file : {"geo.tif", "utm.tif"})
  {
    viz::SceneData s = survey();
    GroundRequest r;
    r.terrain = (dir / file).string();
    add_ground(s, r);
    ASSERT_TRUE(s.ground.has_value()) << file;
    EXPECT_GE(s.ground->columns, 2);
    EXPECT_LE(s.ground->columns, r.max_grid);
    EXPECT_TRUE(s.ground->rgb.empty());
    EXPECT_NE(s.ground->description.find("EGM96"), std::string::npos);
    // Bilinear resampling of a constant is that constant; the rest is the geoid and the frame.
    expect_at_geoid_height(*s.ground, s.frame_origin(), 250.0, 1e-3);
    // The grid spans the survey with its margin, west to east and south to north.
    const GroundExtent e = ground_extent(s);
    const viz::SceneGround& g = *s.ground;
    EXPECT_LT(g.enu.front().x(), e.west + (e.east - e.west) / g.columns);
    EXPECT_GT(g.enu.back().x(), e.east - (e.east - e.west) / g.columns);
    EXPECT_LT(g.enu.front().y(), g.enu.back().y());
  }
  // Heights said to be ellipsoidal are taken as they are.
  viz::SceneData s = survey();
  GroundRequest r;
  r.terrain = (dir / "geo.tif").string();
  r.heights = TerrainHeights::ellipsoid;
  add_ground(s, r);
  const LocalFrame frame(s.frame_origin());
  EXPECT_NEAR(frame.geodetic(s.ground->enu[s.ground->enu.size() / 2]).h, 250.0, 1e-3);
  fs::remove_all(dir);
}

TEST(Ground, AnImageLandsWhereItsPixelsLie)
{
  const fs::path dir = temp_dir("img");
  // West half red, east half blue, split at 126 E (the observer's meridian); flat ground.
  write_tiff(dir / "img.tif", "EPSG:4326", 125.9, 44.9, 126.1, 45.1, 400, 400, 3, GDT_Byte,
    [](int band, int column, int) { return column < 200 ? (band == 1 ? 255.0 : 0.0) : (band == 3 ? 255.0 : 0.0); });
  viz::SceneData s = survey();
  GroundRequest r;
  r.imagery = (dir / "img.tif").string();
  add_ground(s, r);
  ASSERT_TRUE(s.ground.has_value());
  const viz::SceneGround& g = *s.ground;
  ASSERT_EQ(g.rgb.size(), static_cast<std::size_t>(g.image_width) * static_cast<std::size_t>(g.image_height) * 3);
  ASSERT_EQ(g.texture.size(), g.enu.size());
  const GroundExtent e = ground_extent(s);
  // The column of the texture at east = 0 is where red turns to blue (to a pixel or two).
  const double u0 = (0 - e.west) / (e.east - e.west);
  const int split = static_cast<int>(std::lround(u0 * g.image_width));
  const auto pixel = [&](int column, int row) { return &g.rgb[(static_cast<std::size_t>(row) * static_cast<std::size_t>(g.image_width) + static_cast<std::size_t>(column)) * 3]; };
  const int row = g.image_height / 2;
  EXPECT_EQ(pixel(split - 3, row)[0], 255);
  EXPECT_EQ(pixel(split - 3, row)[2], 0);
  EXPECT_EQ(pixel(split + 3, row)[0], 0);
  EXPECT_EQ(pixel(split + 3, row)[2], 255);
  // Flat: every point at the first observer's ellipsoidal height.
  const LocalFrame frame(s.frame_origin());
  EXPECT_NEAR(frame.geodetic(g.enu[g.enu.size() / 3]).h, 200.0, 1e-3);
  fs::remove_all(dir);
}

TEST(Ground, BadRastersAreRefusedByName)
{
  const fs::path dir = temp_dir("bad");
  viz::SceneData s = survey();
  const auto message = [&](const GroundRequest& r) {
    try
    {
      viz::SceneData copy = s;
      add_ground(copy, r);
    }
    catch (const Error& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  GroundRequest missing;
  missing.terrain = (dir / "nope.tif").string();
  EXPECT_NE(message(missing).find("nope.tif: no such file"), std::string::npos) << message(missing);
  std::ofstream(dir / "text.tif") << "not a raster\n";
  GroundRequest text;
  text.terrain = (dir / "text.tif").string();
  EXPECT_NE(message(text).find("GDAL cannot read it as a raster"), std::string::npos) << message(text);
  write_tiff(dir / "far.tif", "EPSG:4326", 10, 10, 11, 11, 20, 20, 1, GDT_Float32, [](int, int, int) { return 5.0; });
  GroundRequest far;
  far.terrain = (dir / "far.tif").string();
  EXPECT_NE(message(far).find("does not cover the survey"), std::string::npos) << message(far);
  write_tiff(dir / "rgb.tif", "EPSG:4326", 125.9, 44.9, 126.1, 45.1, 20, 20, 3, GDT_Byte, [](int, int, int) { return 5.0; });
  GroundRequest bands;
  bands.terrain = (dir / "rgb.tif").string();
  EXPECT_NE(message(bands).find("has 3 bands"), std::string::npos) << message(bands);
  {
    GDALDatasetH ds = GDALCreate(GDALGetDriverByName("GTiff"), (dir / "bare.tif").c_str(), 8, 8, 1, GDT_Byte, nullptr);
    GDALClose(ds);
  }
  GroundRequest bare;
  bare.imagery = (dir / "bare.tif").string();
  EXPECT_NE(message(bare).find("no georeferencing"), std::string::npos) << message(bare);
  GroundOptions words;
  words.heights = "msl";
  EXPECT_THROW((void)ground_request(words), UsageError);
  fs::remove_all(dir);
}

} // namespace
} // namespace tnav::ops
