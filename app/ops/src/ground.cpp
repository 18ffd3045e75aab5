#include <tnav/ops/ground.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/geoid.hpp>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <gdal_utils.h>
#include <ogr_srs_api.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace tnav::ops
{

void add_ground_options(CLI::App& cmd, GroundOptions& o)
{
  cmd.add_option("--terrain", o.terrain,
       "A height model to draw as the ground (any raster GDAL reads, in any CRS it knows: GeoTIFF, VRT, ...)")
    ->type_name("DEM");
  cmd.add_option("--imagery", o.imagery,
       "An image to drape over the ground (over a flat ground at the observer's height without --terrain)")
    ->type_name("RASTER");
  cmd.add_option("--terrain-heights", o.heights,
       "What the height model's heights are above: geoid (EGM96, mean sea level; the default) or ellipsoid (WGS84)")
    ->type_name("geoid|ellipsoid");
}

GroundRequest ground_request(const GroundOptions& o)
{
  GroundRequest r;
  r.terrain = o.terrain;
  r.imagery = o.imagery;
  if (o.heights == "geoid")
  {
    r.heights = TerrainHeights::geoid;
  }
  else if (o.heights == "ellipsoid")
  {
    r.heights = TerrainHeights::ellipsoid;
  }
  else
  {
    throw UsageError(fmt::format("--terrain-heights: '{}' is not a kind of height (expected geoid or ellipsoid)", o.heights));
  }
  return r;
}

GroundExtent ground_extent(const viz::SceneData& scene)
{
  const LocalFrame frame(scene.frame_origin());
  constexpr double inf = std::numeric_limits<double>::infinity();
  GroundExtent e{inf, inf, -inf, -inf};
  const auto grow = [&](const Geodetic& g) {
    const Vector3 p = frame.enu(g);
    e.west = std::min(e.west, p.x());
    e.east = std::max(e.east, p.x());
    e.south = std::min(e.south, p.y());
    e.north = std::max(e.north, p.y());
  };
  for (const viz::ObserverStation& s : scene.observers)
  {
    grow(s.position);
  }
  for (const viz::ScenePoint& r : scene.references)
  {
    grow(r.position);
  }
  for (const viz::SceneTarget& t : scene.targets)
  {
    grow(t.position);
  }
  for (const viz::SceneTrack& t : scene.tracks)
  {
    for (const viz::TrackPoint& p : t.points)
    {
      grow(p.position);
    }
  }
  if (!(e.west <= e.east))
  {
    e = {0, 0, 0, 0};
  }
  const double margin = std::max(100.0, 0.2 * std::max(e.east - e.west, e.north - e.south));
  return {e.west - margin, e.south - margin, e.east + margin, e.north + margin};
}

namespace
{

struct CloseDataset
{
  void operator()(void* h) const
  {
    if (h != nullptr)
    {
      GDALClose(static_cast<GDALDatasetH>(h));
    }
  }
};
using Dataset = std::unique_ptr<void, CloseDataset>;

// GDAL's messages are collected into the exception, not printed.
struct QuietGdal
{
  QuietGdal()
  {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
};

std::string gdal_message()
{
  const char* m = CPLGetLastErrorMsg();
  return m != nullptr && *m != '\0' ? std::string(m) : std::string("GDAL gave no reason");
}

struct Options
{
  std::vector<std::string> args;
  [[nodiscard]] char** list() const
  {
    char** l = nullptr;
    for (const std::string& a : args)
    {
      l = CSLAddString(l, a.c_str());
    }
    return l;
  }
};

Dataset open_raster(const std::string& file, const char* what)
{
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  if (!std::filesystem::exists(file))
  {
    throw Error(fmt::format("{}: no such file (expected the {}: a raster GDAL reads, e.g. a GeoTIFF)", file, what));
  }
  Dataset ds(GDALOpenEx(file.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!ds)
  {
    throw Error(fmt::format("{}: GDAL cannot read it as a raster: {} (expected the {}: a GeoTIFF, JPEG2000, "
                            "MBTiles, GeoPackage raster, VRT or another raster format GDAL reads)",
      file, gdal_message(), what));
  }
  double gt[6];
  if (GDALGetGeoTransform(ds.get(), gt) != CE_None || GDALGetSpatialRef(ds.get()) == nullptr)
  {
    throw Error(fmt::format("{}: the {} has no georeferencing (expected its corner coordinates and its CRS, as a "
                            "GeoTIFF holds them or a world file with a .aux.xml or .prj beside the image)",
      file, what));
  }
  return ds;
}

// The scene's frame as a projected CRS GDAL resamples to: transverse Mercator centred on the
// frame's origin, scale 1, metres (within a few km it is the ENU plane to a few mm horizontally;
// each point's height and the earth's curvature are put back through LocalFrame).
std::string local_crs_wkt(const Geodetic& origin)
{
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  const std::string proj = fmt::format(
    "+proj=tmerc +lat_0={:.12f} +lon_0={:.12f} +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs", origin.lat,
    origin.lon);
  OSRImportFromProj4(srs, proj.c_str());
  char* wkt = nullptr;
  OSRExportToWkt(srs, &wkt);
  std::string out = wkt != nullptr ? wkt : "";
  CPLFree(wkt);
  OSRDestroySpatialReference(srs);
  return out;
}

// The source's own resolution in the local CRS (metres a pixel), as gdalwarp would choose it.
double native_resolution(GDALDatasetH ds, const std::string& wkt)
{
  Options o{{"DST_SRS=" + wkt}};
  char** list = o.list();
  void* transformer = GDALCreateGenImgProjTransformer2(ds, nullptr, list);
  CSLDestroy(list);
  if (transformer == nullptr)
  {
    return std::nan("");
  }
  double gt[6];
  int pixels = 0;
  int lines = 0;
  double extent[4];
  const CPLErr e = GDALSuggestedWarpOutput2(ds, GDALGenImgProjTransform, transformer, gt, &pixels, &lines, extent, 0);
  GDALDestroyGenImgProjTransformer(transformer);
  return e == CE_None ? std::abs(gt[1]) : std::nan("");
}

Dataset warp(GDALDatasetH src, const std::string& file, const std::string& wkt, const GroundExtent& e, int nx, int ny,
  bool heights)
{
  Options o{{"-of", "MEM", "-t_srs", wkt, "-te", fmt::format("{:.6f}", e.west), fmt::format("{:.6f}", e.south),
    fmt::format("{:.6f}", e.east), fmt::format("{:.6f}", e.north), "-ts", std::to_string(nx), std::to_string(ny), "-r",
    "bilinear", "-novshift", "-ovr", "AUTO"}};
  if (heights)
  {
    o.args.insert(o.args.end(), {"-ot", "Float64", "-dstnodata", "nan"});
  }
  else
  {
    o.args.insert(o.args.end(), {"-ot", "Byte"});
  }
  char** list = o.list();
  GDALWarpAppOptions* options = GDALWarpAppOptionsNew(list, nullptr);
  CSLDestroy(list);
  if (options == nullptr)
  {
    throw Error(fmt::format("{}: GDAL refused the resampling options: {}", file, gdal_message()));
  }
  GDALDatasetH sources[1] = {src};
  int usage_error = 0;
  Dataset out(GDALWarp("", nullptr, 1, sources, options, &usage_error));
  GDALWarpAppOptionsFree(options);
  if (!out)
  {
    throw Error(fmt::format("{}: resampling it to the survey's area failed: {}", file, gdal_message()));
  }
  return out;
}

int grid_size(double across, double resolution, int most)
{
  if (!std::isfinite(resolution) || resolution <= 0)
  {
    return most;
  }
  return std::clamp(static_cast<int>(std::ceil(across / resolution)), 2, most);
}

struct Grid
{
  int nx = 0;
  int ny = 0;
  std::vector<double> x; ///< per column: the local easting of the points
  std::vector<double> y; ///< per row, south first: the local northing
  std::vector<double> height; ///< row-major, south first; NaN: no data
};

Grid read_terrain(const std::string& file, const std::string& wkt, const GroundExtent& e, int most)
{
  Dataset src = open_raster(file, "height model");
  if (GDALGetRasterCount(src.get()) != 1)
  {
    throw Error(fmt::format("{}: the height model has {} bands (expected one band of heights)", file,
      GDALGetRasterCount(src.get())));
  }
  const double res = native_resolution(src.get(), wkt);
  Grid g;
  g.nx = grid_size(e.east - e.west, res, most);
  g.ny = grid_size(e.north - e.south, res, most);
  Dataset out = warp(src.get(), file, wkt, e, g.nx, g.ny, true);
  std::vector<double> north_first(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  if (GDALRasterIO(GDALGetRasterBand(out.get(), 1), GF_Read, 0, 0, g.nx, g.ny, north_first.data(), g.nx, g.ny,
        GDT_Float64, 0, 0) != CE_None)
  {
    throw Error(fmt::format("{}: reading its heights failed: {}", file, gdal_message()));
  }
  const double dx = (e.east - e.west) / g.nx;
  const double dy = (e.north - e.south) / g.ny;
  for (int c = 0; c < g.nx; ++c)
  {
    g.x.push_back(e.west + (c + 0.5) * dx);
  }
  g.height.resize(north_first.size());
  std::size_t finite = 0;
  for (int r = 0; r < g.ny; ++r)
  {
    g.y.push_back(e.south + (r + 0.5) * dy);
    const auto from = static_cast<std::size_t>(g.ny - 1 - r) * static_cast<std::size_t>(g.nx);
    std::copy_n(north_first.begin() + static_cast<std::ptrdiff_t>(from), g.nx,
      g.height.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(r) * static_cast<std::size_t>(g.nx)));
  }
  for (const double h : g.height)
  {
    finite += std::isfinite(h) ? 1 : 0;
  }
  if (finite == 0)
  {
    throw Error(fmt::format("{}: the height model does not cover the survey (no height within its area, {:.0f} m "
                            "west to {:.0f} m east and {:.0f} m south to {:.0f} m north of the origin)",
      file, -e.west, e.east, -e.south, e.north));
  }
  return g;
}

void read_imagery(const std::string& file, const std::string& wkt, const GroundExtent& e, int most, viz::SceneGround& out)
{
  Dataset src = open_raster(file, "image");
  GDALRasterBandH first = GDALGetRasterBand(src.get(), 1);
  if (first != nullptr && GDALGetRasterColorTable(first) != nullptr)
  {
    // A paletted image: expanded to RGB on the fly (a VRT, nothing read yet).
    Options o{{"-of", "VRT", "-expand", "rgb"}};
    char** list = o.list();
    GDALTranslateOptions* options = GDALTranslateOptionsNew(list, nullptr);
    CSLDestroy(list);
    int usage_error = 0;
    Dataset rgb(GDALTranslate("", src.get(), options, &usage_error));
    GDALTranslateOptionsFree(options);
    if (!rgb)
    {
      throw Error(fmt::format("{}: expanding its palette to RGB failed: {}", file, gdal_message()));
    }
    src = std::move(rgb);
  }
  const double res = native_resolution(src.get(), wkt);
  const int w = grid_size(e.east - e.west, res, most);
  const int h = grid_size(e.north - e.south, res, most);
  Dataset warped = warp(src.get(), file, wkt, e, w, h, false);
  const int bands = GDALGetRasterCount(warped.get());
  int band_map[3] = {1, bands >= 3 ? 2 : 1, bands >= 3 ? 3 : 1};
  out.image_width = w;
  out.image_height = h;
  out.rgb.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 0);
  // Row 0 of the texture is the southern one: the buffer is filled from its last row up.
  unsigned char* last_row = out.rgb.data() + static_cast<std::size_t>(3) * static_cast<std::size_t>(w) *
                                                 static_cast<std::size_t>(h - 1);
  if (GDALDatasetRasterIOEx(warped.get(), GF_Read, 0, 0, w, h, last_row, w, h, GDT_Byte, 3, band_map, 3,
        -3 * static_cast<GSpacing>(w), 1, nullptr) != CE_None)
  {
    throw Error(fmt::format("{}: reading its pixels failed: {}", file, gdal_message()));
  }
}

} // namespace

void add_ground(viz::SceneData& scene, const GroundRequest& request)
{
  if (request.terrain.empty() && request.imagery.empty())
  {
    return;
  }
  const QuietGdal quiet;
  const Geodetic origin = scene.frame_origin();
  const LocalFrame frame(origin);
  const GroundExtent e = ground_extent(scene);
  const std::string wkt = local_crs_wkt(origin);
  viz::SceneGround ground;
  Grid grid;
  if (!request.terrain.empty())
  {
    grid = read_terrain(request.terrain, wkt, e, request.max_grid);
  }
  else
  {
    // An image alone lies on a flat ground at the origin's (the first observer's) height.
    grid.nx = 65;
    grid.ny = 65;
    for (int k = 0; k < 65; ++k)
    {
      grid.x.push_back(e.west + (e.east - e.west) * k / 64.0);
      grid.y.push_back(e.south + (e.north - e.south) * k / 64.0);
    }
    grid.height.assign(65 * 65, std::nan(""));
  }
  // Each point's latitude and longitude from the local CRS, as GDAL resampled in it.
  OGRSpatialReferenceH local = OSRNewSpatialReference(wkt.c_str());
  OGRSpatialReferenceH wgs84 = OSRNewSpatialReference(nullptr);
  OSRSetWellKnownGeogCS(wgs84, "WGS84");
  OSRSetAxisMappingStrategy(wgs84, OAMS_TRADITIONAL_GIS_ORDER);
  OSRSetAxisMappingStrategy(local, OAMS_TRADITIONAL_GIS_ORDER);
  OGRCoordinateTransformationH to_wgs84 = OCTNewCoordinateTransformation(local, wgs84);
  const std::size_t n = static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny);
  std::vector<double> lon(n);
  std::vector<double> lat(n);
  for (int r = 0; r < grid.ny; ++r)
  {
    for (int c = 0; c < grid.nx; ++c)
    {
      const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(grid.nx) + static_cast<std::size_t>(c);
      lon[i] = grid.x[static_cast<std::size_t>(c)];
      lat[i] = grid.y[static_cast<std::size_t>(r)];
    }
  }
  const bool transformed = to_wgs84 != nullptr &&
                           OCTTransform(to_wgs84, static_cast<int>(n), lon.data(), lat.data(), nullptr) == TRUE;
  if (to_wgs84 != nullptr)
  {
    OCTDestroyCoordinateTransformation(to_wgs84);
  }
  OSRDestroySpatialReference(local);
  OSRDestroySpatialReference(wgs84);
  if (!transformed)
  {
    throw Error(fmt::format("the ground's grid could not be put in WGS84 around {:.6f}, {:.6f}: {}", origin.lat,
      origin.lon, gdal_message()));
  }
  const Geoid* geoid = !request.terrain.empty() && request.heights == TerrainHeights::geoid ? &Geoid::egm96() : nullptr;
  ground.columns = grid.nx;
  ground.rows = grid.ny;
  ground.enu.resize(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    double h = origin.h;
    if (!request.terrain.empty())
    {
      h = grid.height[i];
      if (std::isfinite(h) && geoid != nullptr)
      {
        h += geoid->separation(lat[i], lon[i]);
      }
    }
    ground.enu[i] = std::isfinite(h) ? frame.enu({lat[i], lon[i], h}) : Vector3::Constant(std::nan(""));
  }
  std::string description;
  if (!request.terrain.empty())
  {
    description = fmt::format("terrain {} ({})", std::filesystem::path(request.terrain).filename().string(),
      geoid != nullptr ? "EGM96 heights" : "ellipsoidal heights");
  }
  if (!request.imagery.empty())
  {
    read_imagery(request.imagery, wkt, e, request.max_texture, ground);
    ground.texture.resize(n);
    for (int r = 0; r < grid.ny; ++r)
    {
      for (int c = 0; c < grid.nx; ++c)
      {
        const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(grid.nx) + static_cast<std::size_t>(c);
        ground.texture[i] = {static_cast<float>((grid.x[static_cast<std::size_t>(c)] - e.west) / (e.east - e.west)),
          static_cast<float>((grid.y[static_cast<std::size_t>(r)] - e.south) / (e.north - e.south))};
      }
    }
    description += fmt::format("{}imagery {}", description.empty() ? "" : ", ",
      std::filesystem::path(request.imagery).filename().string());
  }
  ground.description = description;
  ground.terrain = !request.terrain.empty();
  scene.ground = std::move(ground);
}

} // namespace tnav::ops
