#include <tnav/ops/ground.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/geoid.hpp>
#include <tnav/ops/write_file.hpp>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <gdal_utils.h>
#include <ogr_srs_api.h>

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <cctype>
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
  cmd.add_flag("--no-terrain", o.no_terrain,
    "Leave out the height model the project remembers (a project remembers the last --terrain and --imagery)");
  cmd.add_flag("--no-imagery", o.no_imagery, "Leave out the image the project remembers");
}

GroundRequest ground_request(const GroundOptions& o)
{
  if (o.no_terrain && !o.terrain.empty())
  {
    throw UsageError("--no-terrain and --terrain: give one of them");
  }
  if (o.no_imagery && !o.imagery.empty())
  {
    throw UsageError("--no-imagery and --imagery: give one of them");
  }
  GroundRequest r;
  r.terrain = o.terrain;
  r.imagery = o.imagery;
  if (o.heights.empty() || o.heights == "geoid")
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

namespace
{

namespace fs = std::filesystem;

fs::path folder_of(const fs::path& file)
{
  return fs::absolute(file).lexically_normal().parent_path();
}

fs::path project_folder(const storage::Project& project)
{
  return folder_of(project.file());
}

// A path as a project in `folder` keeps it: relative to that folder, absolute on another root.
std::string kept_path(const fs::path& raster, const fs::path& folder)
{
  const fs::path path = fs::absolute(raster).lexically_normal();
  const fs::path relative = path.lexically_relative(folder);
  return (relative.empty() ? path : relative).generic_string();
}

std::string kept_path(const std::string& raster, const storage::Project& project)
{
  return kept_path(fs::path(raster), project_folder(project));
}

// A remembered raster's path, or empty (with a warning) when it is not there.
std::string remembered_path(const std::string& kept, const storage::Project& project, const char* what)
{
  if (kept.empty())
  {
    return "";
  }
  const fs::path path = fs::path(kept).is_absolute() ? fs::path(kept) : (project_folder(project) / kept).lexically_normal();
  std::error_code ec;
  if (!fs::exists(path, ec))
  {
    std::cerr << fmt::format("tnav: warning: {}: the {} {} remembers is not there (the scene goes without it; "
                             "--{} FILE remembers another, --no-{} leaves it out)\n",
      path.string(), what, project.file().filename().string(), what == std::string("height model") ? "terrain" : "imagery",
      what == std::string("height model") ? "terrain" : "imagery");
    return "";
  }
  return path.string();
}

} // namespace

GroundRequest project_ground_request(const storage::Project& project, const GroundOptions& options)
{
  GroundRequest r = ground_request(options);
  const storage::ProjectGround kept = project.ground();
  if (r.terrain.empty() && !options.no_terrain)
  {
    r.terrain = remembered_path(kept.terrain, project, "height model");
    if (!r.terrain.empty() && options.heights.empty())
    {
      GroundOptions heights;
      heights.heights = kept.terrain_heights;
      r.heights = ground_request(heights).heights;
    }
  }
  if (r.imagery.empty() && !options.no_imagery)
  {
    r.imagery = remembered_path(kept.imagery, project, "image");
  }
  return r;
}

storage::ProjectGround moved_ground(const storage::Project& from, const std::filesystem::path& to)
{
  storage::ProjectGround kept = from.ground();
  const auto move = [&](std::string& path) {
    if (!path.empty())
    {
      const fs::path p(path);
      path = kept_path(p.is_absolute() ? p : project_folder(from) / p, folder_of(to));
    }
  };
  move(kept.terrain);
  move(kept.imagery);
  return kept;
}

void remember_ground(storage::Project& project, const GroundOptions& options)
{
  if (options.terrain.empty() && options.imagery.empty())
  {
    return;
  }
  storage::ProjectGround kept = project.ground();
  if (!options.terrain.empty())
  {
    kept.terrain = kept_path(options.terrain, project);
    kept.terrain_heights = options.heights.empty() ? "geoid" : options.heights;
  }
  if (!options.imagery.empty())
  {
    kept.imagery = kept_path(options.imagery, project);
  }
  project.set_ground(kept);
}

void add_scene_ground(viz::SceneData& scene, const GroundOptions& options, const std::string& source)
{
  fs::path path(source);
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".gpkg")
  {
    add_ground(scene, ground_request(options));
    return;
  }
  {
    const storage::Project project = storage::Project::open(path, storage::OpenMode::read_only);
    add_ground(scene, project_ground_request(project, options));
  }
  if (options.terrain.empty() && options.imagery.empty())
  {
    return;
  }
  try
  {
    storage::Project project = storage::Project::open(path, storage::OpenMode::read_write);
    remember_ground(project, options);
  }
  catch (const Error& e)
  {
    std::cerr << fmt::format("tnav: warning: {}: the rasters are not remembered: {}\n", source, e.what());
  }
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
  if (ground.terrain)
  {
    // The same heights on the grid's regular layout (its local easting and northing are the ENU
    // plane's to a few mm within a few km), for the lines of sight (core terrain_obstructions).
    HeightGrid heights;
    heights.west = grid.x.front();
    heights.south = grid.y.front();
    heights.dx = (grid.x.back() - grid.x.front()) / (grid.nx - 1);
    heights.dy = (grid.y.back() - grid.y.front()) / (grid.ny - 1);
    heights.columns = grid.nx;
    heights.rows = grid.ny;
    heights.up.resize(n);
    std::transform(ground.enu.begin(), ground.enu.end(), heights.up.begin(), [](const Vector3& p) { return p.z(); });
    ground.heights = std::move(heights);
  }
  scene.ground = std::move(ground);
}

namespace
{

// The synthetic ground of write_synthetic_ground, as a function of the ENU plane: around the first
// station, at each distance and azimuth, the height interpolated (linearly in azimuth) between the
// lines of sight on either side, each 1.5 m below its line at the station and 1 m at its end (and
// level beyond it); plus hills that fade out near the lines and the points.
class SyntheticGround
{
public:
  explicit SyntheticGround(const viz::SceneData& scene) : frame_(scene.frame_origin())
  {
    station_ = scene.observers.empty() ? Vector3::Zero() : frame_.enu(scene.observers.front().position);
    const auto add = [&](const Geodetic& g, bool sighted) {
      const Vector3 p = frame_.enu(g);
      points_.push_back(p);
      if (!sighted)
      {
        return;
      }
      const Vector3 d = p - station_;
      const double length = std::hypot(d.x(), d.y());
      if (length > 1)
      {
        lines_.push_back({std::atan2(d.x(), d.y()), length, p.z()});
        sights_.push_back({station_, p});
      }
    };
    for (const viz::ScenePoint& r : scene.references)
    {
      add(r.position, !scene.observers.empty());
    }
    for (const viz::SceneTarget& t : scene.targets)
    {
      add(t.position, t.station == 0 && !scene.observers.empty());
    }
    std::sort(lines_.begin(), lines_.end(), [](const Line& l, const Line& r) { return l.azimuth < r.azimuth; });
    // Hills where nothing was shot: on a ring around the survey's centre.
    const GroundExtent e = ground_extent(scene);
    const double cx = 0.5 * (e.west + e.east);
    const double cy = 0.5 * (e.south + e.north);
    const double r = 0.3 * std::min(e.east - e.west, e.north - e.south);
    for (int k = 0; k < 5; ++k)
    {
      const double a = 0.6 + 2 * 3.14159265358979 * k / 5;
      hills_.push_back({cx + r * std::cos(a), cy + r * std::sin(a), 12.0 + 6.0 * (k % 3), 0.25 * r});
    }
  }

  [[nodiscard]] const LocalFrame& frame() const { return frame_; }

  /// Up (ENU metres) of the ground at (x, y); `wood` how much of a hill is there (0 to 1).
  [[nodiscard]] double up(double x, double y, double* wood = nullptr) const
  {
    const double dx = x - station_.x();
    const double dy = y - station_.y();
    const double r = std::hypot(dx, dy);
    double base = station_.z() - 1.5;
    if (!lines_.empty())
    {
      const double azimuth = std::atan2(dx, dy);
      // The lines on either side (circularly) and where between them the point lies.
      auto next = std::upper_bound(lines_.begin(), lines_.end(), azimuth,
        [](double a, const Line& l) { return a < l.azimuth; });
      const Line& after = next == lines_.end() ? lines_.front() : *next;
      const Line& before = next == lines_.begin() ? lines_.back() : *(next - 1);
      double gap = after.azimuth - before.azimuth;
      double from = azimuth - before.azimuth;
      constexpr double turn = 2 * 3.14159265358979;
      gap += gap <= 0 ? turn : 0;
      from += from < 0 ? turn : 0;
      const double w = lines_.size() == 1 ? 0.0 : std::clamp(from / gap, 0.0, 1.0);
      base = (1 - w) * line_ground(before, r) + w * line_ground(after, r);
    }
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vector3& p : points_)
    {
      nearest = std::min(nearest, (p.x() - x) * (p.x() - x) + (p.y() - y) * (p.y() - y));
    }
    for (const auto& [a, b] : sights_)
    {
      nearest = std::min(nearest, segment_distance2(a, b, x, y));
    }
    // Hills fade out within about 60 m of a point or a line of sight.
    const double taper = 1 - std::exp(-nearest / (2 * 60.0 * 60.0));
    double hill = 0;
    double most = 0;
    for (const Hill& h : hills_)
    {
      const double g = std::exp(-((x - h.x) * (x - h.x) + (y - h.y) * (y - h.y)) / (2 * h.sigma * h.sigma));
      hill += h.height * g;
      most = std::max(most, g);
    }
    if (wood != nullptr)
    {
      *wood = std::clamp(2.5 * most * taper - 0.6, 0.0, 1.0);
    }
    return base + taper * hill;
  }

private:
  struct Line
  {
    double azimuth; ///< radians, from north through east
    double length;  ///< horizontal, metres
    double end;     ///< up of the point shot
  };
  // The ground under a line of sight at `r` metres (horizontally) from the station.
  [[nodiscard]] double line_ground(const Line& l, double r) const
  {
    const double t = std::min(1.0, r / l.length);
    return station_.z() + (l.end - station_.z()) * t - 1.5 + 0.5 * t;
  }
  static double segment_distance2(const Vector3& a, const Vector3& b, double x, double y)
  {
    const double dx = b.x() - a.x();
    const double dy = b.y() - a.y();
    const double l2 = dx * dx + dy * dy;
    const double t = l2 > 0 ? std::clamp(((x - a.x()) * dx + (y - a.y()) * dy) / l2, 0.0, 1.0) : 0.0;
    const double px = a.x() + t * dx - x;
    const double py = a.y() + t * dy - y;
    return px * px + py * py;
  }
  struct Hill
  {
    double x, y, height, sigma;
  };
  LocalFrame frame_;
  Vector3 station_;
  std::vector<Vector3> points_;
  std::vector<Line> lines_;
  std::vector<std::pair<Vector3, Vector3>> sights_;
  std::vector<Hill> hills_;
};

// A small deterministic hash of a cell, 0 to 1.
double cell_noise(long long i, long long j, unsigned salt)
{
  auto h = static_cast<unsigned long long>(i) * 0x9E3779B97F4A7C15ULL ^ static_cast<unsigned long long>(j) * 0xC2B2AE3D27D4EB4FULL ^ salt;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32;
  return static_cast<double>(h % 100000) / 100000.0;
}

void write_geotiff(const std::filesystem::path& file, int width, int height, int bands, GDALDataType type,
  const double geotransform[6], const void* data, const std::string& what)
{
  write_file(file, [&](PendingFile& f) {
    const QuietGdal quiet;
    static std::once_flag registered;
    std::call_once(registered, [] { GDALAllRegister(); });
    GDALDriverH driver = GDALGetDriverByName("GTiff");
    const char* options[] = {"INTERLEAVE=PIXEL", nullptr};
    Dataset ds(driver == nullptr ? nullptr
                                 : GDALCreate(driver, f.path().c_str(), width, height, bands, type, const_cast<char**>(options)));
    if (!ds)
    {
      throw Error(fmt::format("{}: GDAL cannot write the {}: {}", file.string(), what, gdal_message()));
    }
    OGRSpatialReferenceH wgs84 = OSRNewSpatialReference(nullptr);
    OSRImportFromEPSG(wgs84, 4326);
    const bool georeferenced = GDALSetGeoTransform(ds.get(), const_cast<double*>(geotransform)) == CE_None &&
                               GDALSetSpatialRef(ds.get(), wgs84) == CE_None;
    OSRDestroySpatialReference(wgs84);
    const int size = GDALGetDataTypeSizeBytes(type);
    if (!georeferenced ||
        (bands == 1 && GDALSetRasterNoDataValue(GDALGetRasterBand(ds.get(), 1), -9999) != CE_None) ||
        GDALDatasetRasterIO(ds.get(), GF_Write, 0, 0, width, height, const_cast<void*>(data), width, height, type, bands,
          nullptr, static_cast<GSpacing>(size) * bands, static_cast<GSpacing>(size) * bands * width, size) != CE_None)
    {
      throw Error(fmt::format("{}: writing the {} failed: {}", file.string(), what, gdal_message()));
    }
    ds.reset();
    if (CPLGetLastErrorType() >= CE_Failure)
    {
      throw Error(fmt::format("{}: writing the {} failed: {}", file.string(), what, gdal_message()));
    }
  });
}

} // namespace

void write_synthetic_ground(
  const viz::SceneData& scene, const std::filesystem::path& dem, const std::filesystem::path& image)
{
  const SyntheticGround ground(scene);
  const LocalFrame& frame = ground.frame();
  const Geodetic origin = frame.origin();
  // The latitude and longitude box around the ground's extent, with a tenth more on every side.
  const GroundExtent e = ground_extent(scene);
  const double mx = 0.1 * (e.east - e.west);
  const double my = 0.1 * (e.north - e.south);
  double lat0 = 90;
  double lat1 = -90;
  double lon0 = 180;
  double lon1 = -180;
  for (const double x : {e.west - mx, e.east + mx})
  {
    for (const double y : {e.south - my, e.north + my})
    {
      const Geodetic g = frame.geodetic({x, y, 0});
      lat0 = std::min(lat0, g.lat);
      lat1 = std::max(lat1, g.lat);
      lon0 = std::min(lon0, g.lon);
      lon1 = std::max(lon1, g.lon);
    }
  }
  const Geoid& geoid = Geoid::egm96();
  const auto pixel_enu = [&](int w, int h, int c, int r) {
    const double lat = lat1 - (r + 0.5) * (lat1 - lat0) / h;
    const double lon = lon0 + (c + 0.5) * (lon1 - lon0) / w;
    return std::pair<Geodetic, Vector3>({lat, lon, origin.h}, frame.enu({lat, lon, origin.h}));
  };
  {
    constexpr int w = 240;
    constexpr int h = 240;
    std::vector<float> heights(static_cast<std::size_t>(w) * h);
    for (int r = 0; r < h; ++r)
    {
      for (int c = 0; c < w; ++c)
      {
        const auto [g, p] = pixel_enu(w, h, c, r);
        // The ground's ellipsoidal height there (up plus the drop of the plane below the
        // ellipsoid's surface), less the geoid's separation: a height above the geoid.
        const double up = ground.up(p.x(), p.y());
        const double hh = frame.geodetic({p.x(), p.y(), up}).h;
        heights[static_cast<std::size_t>(r) * w + static_cast<std::size_t>(c)] =
          static_cast<float>(hh - geoid.separation(g.lat, g.lon));
      }
    }
    const double gt[6] = {lon0, (lon1 - lon0) / w, 0, lat1, 0, -(lat1 - lat0) / h};
    write_geotiff(dem, w, h, 1, GDT_Float32, gt, heights.data(), "height model");
  }
  {
    constexpr int w = 1024;
    constexpr int h = 1024;
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
    const double step = std::max((e.east - e.west) / w, 0.05);
    // A road through the first station, north-east.
    const Vector3 road = scene.observers.empty() ? Vector3::Zero() : frame.enu(scene.observers.front().position);
    for (int r = 0; r < h; ++r)
    {
      for (int c = 0; c < w; ++c)
      {
        const Vector3 p = pixel_enu(w, h, c, r).second;
        double wood = 0;
        const double z = ground.up(p.x(), p.y(), &wood);
        // Relief shading: light from the north-west.
        const double zx = ground.up(p.x() + step, p.y()) - z;
        const double zy = ground.up(p.x(), p.y() + step) - z;
        const double shade = std::clamp(1.0 + 3.0 * (zy - zx) / step * 0.35, 0.6, 1.3);
        // Fields: cells of about 70 x 50 m, turned 20 degrees.
        const double u = 0.94 * p.x() + 0.34 * p.y();
        const double v = -0.34 * p.x() + 0.94 * p.y();
        const auto fi = static_cast<long long>(std::floor(u / 70));
        const auto fj = static_cast<long long>(std::floor(v / 50));
        const double kind = cell_noise(fi, fj, 7);
        const double grain = 0.85 + 0.3 * cell_noise(static_cast<long long>(std::floor(p.x() / 2)),
                                         static_cast<long long>(std::floor(p.y() / 2)), 11);
        double cr = 0.40;
        double cg = 0.52;
        double cb = 0.28;
        if (kind < 0.3)
        {
          cr = 0.62, cg = 0.58, cb = 0.36; // stubble
        }
        else if (kind < 0.5)
        {
          cr = 0.47, cg = 0.38, cb = 0.27; // ploughed
        }
        else if (kind < 0.8)
        {
          cr = 0.34, cg = 0.50, cb = 0.25; // grass
        }
        // Woods on the hills, darker and coarser.
        cr += (0.16 - cr) * wood;
        cg += (0.30 - cg) * wood;
        cb += (0.14 - cb) * wood;
        // Field edges: a thin darker line.
        const double eu = std::abs(u / 70 - std::round(u / 70)) * 70;
        const double ev = std::abs(v / 50 - std::round(v / 50)) * 50;
        if (std::min(eu, ev) < 1.2 && wood < 0.5)
        {
          cr *= 0.75, cg *= 0.8, cb *= 0.75;
        }
        const double across = std::abs(-0.7071 * (p.x() - road.x()) + 0.7071 * (p.y() - road.y()));
        if (across < 3.5)
        {
          cr = 0.72, cg = 0.70, cb = 0.66;
        }
        const double k = 255 * shade * (across < 3.5 ? 1.0 : grain);
        const std::size_t i = (static_cast<std::size_t>(r) * w + static_cast<std::size_t>(c)) * 3;
        rgb[i] = static_cast<std::uint8_t>(std::clamp(cr * k, 0.0, 255.0));
        rgb[i + 1] = static_cast<std::uint8_t>(std::clamp(cg * k, 0.0, 255.0));
        rgb[i + 2] = static_cast<std::uint8_t>(std::clamp(cb * k, 0.0, 255.0));
      }
    }
    const double gt[6] = {lon0, (lon1 - lon0) / w, 0, lat1, 0, -(lat1 - lat0) / h};
    write_geotiff(image, w, h, 3, GDT_Byte, gt, rgb.data(), "image");
  }
}

} // namespace tnav::ops
