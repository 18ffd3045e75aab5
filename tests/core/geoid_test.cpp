// The geoid model against two independent truths: the grid file read and interpolated here
// (its header and big-endian floats, bilinearly), and PROJ's own transformation from WGS84
// ellipsoidal heights (EPSG:4979) to EGM96 heights (EPSG:4326+5773), which finds its operation in
// PROJ's database. Also the refusal of a missing grid.

#include <tnav/core/error.hpp>
#include <tnav/core/geoid.hpp>

#include <gtest/gtest.h>
#include <proj.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace
{

/// The GTX grid as its format defines it: lower-left latitude and longitude, spacing (degrees,
/// big-endian doubles), rows and columns (big-endian int32), then rows x columns big-endian floats,
/// south row first.
struct Gtx
{
  double lat0 = 0, lon0 = 0, dlat = 0, dlon = 0;
  int rows = 0, cols = 0;
  std::vector<float> values;

  explicit Gtx(const std::filesystem::path& file)
  {
    std::ifstream in(file, std::ios::binary);
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    std::size_t at = 0;
    const auto be64 = [&] {
      std::uint64_t v = 0;
      for (int i = 0; i < 8; ++i)
      {
        v = (v << 8) | static_cast<unsigned char>(bytes.at(at++));
      }
      return std::bit_cast<double>(v);
    };
    const auto be32 = [&] {
      std::uint32_t v = 0;
      for (int i = 0; i < 4; ++i)
      {
        v = (v << 8) | static_cast<unsigned char>(bytes.at(at++));
      }
      return v;
    };
    lat0 = be64();
    lon0 = be64();
    dlat = be64();
    dlon = be64();
    rows = static_cast<int>(be32());
    cols = static_cast<int>(be32());
    values.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
    for (float& v : values)
    {
      v = std::bit_cast<float>(be32());
    }
  }

  [[nodiscard]] double at(int row, int col) const
  {
    col = ((col % cols) + cols) % cols; // the grid goes round the globe
    return values[static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(col)];
  }

  [[nodiscard]] double bilinear(double lat, double lon) const
  {
    const double y = (lat - lat0) / dlat;
    double x = std::fmod(lon - lon0, 360.0);
    if (x < 0)
    {
      x += 360;
    }
    x /= dlon;
    const int r = std::min(static_cast<int>(std::floor(y)), rows - 2);
    const int c = static_cast<int>(std::floor(x));
    const double fy = y - r;
    const double fx = x - c;
    return (1 - fy) * ((1 - fx) * at(r, c) + fx * at(r, c + 1)) + fy * ((1 - fx) * at(r + 1, c) + fx * at(r + 1, c + 1));
  }
};

std::filesystem::path find_grid(const std::string& name)
{
  std::istringstream path(proj_info().searchpath);
  std::string dir;
  while (std::getline(path, dir, ':'))
  {
    if (std::filesystem::exists(std::filesystem::path(dir) / name))
    {
      return std::filesystem::path(dir) / name;
    }
  }
  return {};
}

/// Points over the globe, off grid nodes, with positive and negative separations.
constexpr std::array<std::array<double, 2>, 10> kPoints{{{45, 126}, {0.1, 0.1}, {8.3, 78.2}, {-33.87, 151.21},
  {52.0, -1.0}, {64.13, -21.9}, {-54.8, -68.3}, {27.99, 86.93}, {-0.5, 179.9}, {78.2, 15.6}}};

TEST(Geoid, Egm96AgainstItsGridReadIndependently)
{
  const std::filesystem::path file = find_grid("egm96_15.gtx");
  ASSERT_FALSE(file.empty()) << "egm96_15.gtx not in PROJ's search path (Debian: proj-data)";
  const Gtx grid(file);
  ASSERT_EQ(grid.rows, 721);
  ASSERT_EQ(grid.cols, 1440);
  const tnav::Geoid& egm96 = tnav::Geoid::egm96();
  for (const auto& [lat, lon] : kPoints)
  {
    EXPECT_NEAR(egm96.separation(lat, lon), grid.bilinear(lat, lon), 1e-4) << lat << ", " << lon;
  }
  // A longitude given past the antimeridian is the same place.
  EXPECT_NEAR(egm96.separation(-0.5, 179.9 - 360), grid.bilinear(-0.5, 179.9), 1e-4);
  EXPECT_EQ(egm96.name(), "EGM96 (egm96_15.gtx)");
}

TEST(Geoid, Egm96AgainstProjsEllipsoidalToEgm96HeightTransformation)
{
  PJ_CONTEXT* context = proj_context_create();
  proj_log_level(context, PJ_LOG_NONE);
  const char* const options[] = {"ALLOW_BALLPARK=NO", nullptr};
  PJ* wgs84 = proj_create(context, "EPSG:4979");
  PJ* egm96_height = proj_create(context, "EPSG:4326+5773");
  PJ* op = proj_create_crs_to_crs_from_pj(context, wgs84, egm96_height, nullptr, options);
  ASSERT_NE(op, nullptr);
  for (const auto& [lat, lon] : kPoints)
  {
    const PJ_COORD out = proj_trans(op, PJ_FWD, proj_coord(lat, lon, 200, 0)); // EPSG order: lat, lon
    EXPECT_NEAR(tnav::Geoid::egm96().separation(lat, lon), 200 - out.xyz.z, 1e-4) << lat << ", " << lon;
  }
  // The figure of PROJ's transformation of 45 N 126 E (h 200 m to H 186.4471 m).
  EXPECT_NEAR(tnav::Geoid::egm96().separation(45, 126), 13.5529, 1e-4);
  proj_destroy(op);
  proj_destroy(egm96_height);
  proj_destroy(wgs84);
  proj_context_destroy(context);
}

TEST(Geoid, SharedAcrossThreads)
{
  std::vector<double> got(8);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < got.size(); ++i)
  {
    threads.emplace_back([&got, i] {
      double sum = 0;
      for (int k = 0; k < 200; ++k)
      {
        sum += tnav::Geoid::egm96().separation(45, 126 + 0.001 * k);
      }
      got[i] = sum;
    });
  }
  for (std::thread& t : threads)
  {
    t.join();
  }
  for (const double g : got)
  {
    EXPECT_EQ(g, got[0]);
  }
}

TEST(Geoid, MissingGridAndBadInputAreClearErrors)
{
  try
  {
    const tnav::Geoid missing("no_such_geoid.gtx");
    FAIL() << "a missing grid was accepted";
  }
  catch (const tnav::Error& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("geoid grid no_such_geoid.gtx"), std::string::npos) << what;
    EXPECT_NE(what.find("proj-data"), std::string::npos) << what;
  }
  EXPECT_THROW((void)tnav::Geoid::egm96().separation(91, 0), tnav::Error);
  EXPECT_THROW((void)tnav::Geoid::egm96().separation(std::nan(""), 0), tnav::Error);
}

} // namespace
