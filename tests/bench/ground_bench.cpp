// Frame time of the scene over a large ground: a height model of 1000 x 1000 points over the
// survey's area and an image that fills a 4096 x 4096 texture (GeoTIFFs written once into a
// temporary folder), read by ops::add_ground as `snapshot` and `view` read them (the height model
// resampled to at most GroundRequest::max_grid points a side, the image to at most max_texture
// pixels, from its overviews when it has them), drawn off-screen (EGL, Mesa llvmpipe) at 1280x800
// with a dozen targets and their lines of sight, the camera turning 2 degrees a frame. "CPU" is
// the main thread's time: run with LP_NUM_THREADS=0 so that llvmpipe rasterises on it and a
// frame's CPU time is all of its cost.
//
//   LP_NUM_THREADS=0 build/release/tests/bench/tnav_bench_ground
//
// Cases: ground/load (add_ground: warp of both rasters to the survey's area, as a command pays
// once), ground/first/1000 (the scene built over the 1000 x 1000 grid and its first frame, once
// too), ground/frame/<grid> (one frame with the height model resampled to at most that many
// points a side: 1000 is the default, the height model's own 1000 x 1000 points and the
// 4096 x 4096 texture; 0: the same scene without a ground), ground/close/1000 (the same ground,
// the camera 8 times nearer, over it), and ground/ortho/load and ground/ortho/frame: the height
// model under a 20000 x 20000 orthophoto (a tiled, DEFLATE-compressed GeoTIFF with overviews,
// written once too: under a minute), its reading and one frame.

#include "render_window.hpp"
#include "scene_view.hpp"

#include <tnav/core/geodesy.hpp>
#include <tnav/ops/ground.hpp>

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <cpl_string.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace
{

namespace fs = std::filesystem;
using tnav::viz::SceneData;

constexpr tnav::viz::ImageSize kSize{1280, 800};
// The rasters cover 0.02 deg a side (about 1.6 x 2.2 km); the survey's area (ops ground_extent)
// is about 0.76 of it, so 1320 posts hold 1000 over it, and 5500 pixels more than 4096.
constexpr double kHalfDeg = 0.01;
constexpr int kDem = 1320;
constexpr int kImage = 5500;
constexpr int kOrtho = 20000;

struct Rasters
{
  fs::path dir;
  fs::path dem;
  fs::path image;
  fs::path ortho; // written on first use (ortho())
  ~Rasters()
  {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

void georeference(GDALDatasetH ds, int size, double half_deg)
{
  const double gt[6] = {126 - half_deg, 2 * half_deg / size, 0, 45 + half_deg, 0, -2 * half_deg / size};
  GDALSetGeoTransform(ds, const_cast<double*>(gt));
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  OSRImportFromEPSG(srs, 4326);
  GDALSetSpatialRef(ds, srs);
  OSRDestroySpatialReference(srs);
}

void write_raster(const fs::path& file, int size, int bands, GDALDataType type, const void* data, double half_deg)
{
  GDALDatasetH ds = GDALCreate(GDALGetDriverByName("GTiff"), file.c_str(), size, size, bands, type, nullptr);
  if (ds == nullptr)
  {
    throw std::runtime_error("cannot write " + file.string());
  }
  georeference(ds, size, half_deg);
  const int bytes = GDALGetDataTypeSizeBytes(type);
  if (GDALDatasetRasterIO(ds, GF_Write, 0, 0, size, size, const_cast<void*>(data), size, size, type, bands, nullptr,
        static_cast<GSpacing>(bytes) * bands, static_cast<GSpacing>(bytes) * bands * size, bytes) != CE_None)
  {
    throw std::runtime_error("cannot write the pixels of " + file.string());
  }
  GDALClose(ds);
}

// A 20000 x 20000 RGB orthophoto: fields 250 pixels a side in a few flat colours with a road grid,
// which DEFLATE squeezes to little, written in strips of its 512-pixel tiles, then its overviews
// (2 to 32, nearest).
void write_ortho(const fs::path& file)
{
  char** options = nullptr;
  options = CSLSetNameValue(options, "TILED", "YES");
  options = CSLSetNameValue(options, "BLOCKXSIZE", "512");
  options = CSLSetNameValue(options, "BLOCKYSIZE", "512");
  options = CSLSetNameValue(options, "COMPRESS", "DEFLATE");
  options = CSLSetNameValue(options, "ZLEVEL", "1");
  options = CSLSetNameValue(options, "BIGTIFF", "IF_SAFER");
  GDALDatasetH ds = GDALCreate(GDALGetDriverByName("GTiff"), file.c_str(), kOrtho, kOrtho, 3, GDT_Byte, options);
  CSLDestroy(options);
  if (ds == nullptr)
  {
    throw std::runtime_error("cannot write " + file.string());
  }
  georeference(ds, kOrtho, kHalfDeg);
  constexpr int strip = 512;
  std::vector<unsigned char> rgb(static_cast<std::size_t>(kOrtho) * strip * 3);
  for (int r0 = 0; r0 < kOrtho; r0 += strip)
  {
    const int rows = std::min(strip, kOrtho - r0);
    for (int r = 0; r < rows; ++r)
    {
      for (int c = 0; c < kOrtho; ++c)
      {
        const int field = ((r0 + r) / 250) * 7 + (c / 250) * 3;
        const bool road = (r0 + r) % 2000 < 12 || c % 2000 < 12;
        unsigned char* p = &rgb[(static_cast<std::size_t>(r) * kOrtho + static_cast<std::size_t>(c)) * 3];
        p[0] = road ? 200 : static_cast<unsigned char>(60 + 30 * (field % 4));
        p[1] = road ? 200 : static_cast<unsigned char>(90 + 25 * (field % 5));
        p[2] = road ? 190 : static_cast<unsigned char>(40 + 20 * (field % 3));
      }
    }
    if (GDALDatasetRasterIO(ds, GF_Write, 0, r0, kOrtho, rows, rgb.data(), kOrtho, rows, GDT_Byte, 3, nullptr, 3,
          static_cast<GSpacing>(3) * kOrtho, 1) != CE_None)
    {
      throw std::runtime_error("cannot write the pixels of " + file.string());
    }
  }
  int levels[5] = {2, 4, 8, 16, 32};
  if (GDALBuildOverviews(ds, "NEAREST", 5, levels, 0, nullptr, nullptr, nullptr) != CE_None)
  {
    throw std::runtime_error("cannot build the overviews of " + file.string());
  }
  GDALClose(ds);
}

const Rasters& rasters();

const fs::path& ortho()
{
  static const fs::path made = [] {
    write_ortho(rasters().ortho);
    return rasters().ortho;
  }();
  return made;
}

const Rasters& rasters()
{
  static const Rasters made = [] {
    GDALAllRegister();
    Rasters out;
    out.dir = fs::temp_directory_path() / fmt::format("tnav_bench_ground_{}", ::getpid());
    fs::create_directories(out.dir);
    out.dem = out.dir / "dem.tif";
    out.image = out.dir / "image.tif";
    out.ortho = out.dir / "ortho.tif";
    // The height model: hills of +-30 m around 180 m.
    std::vector<float> h(static_cast<std::size_t>(kDem) * kDem);
    for (int r = 0; r < kDem; ++r)
    {
      for (int c = 0; c < kDem; ++c)
      {
        h[static_cast<std::size_t>(r) * kDem + static_cast<std::size_t>(c)] =
          static_cast<float>(180 + 30 * std::sin(c / 79.0) * std::cos(r / 106.0));
      }
    }
    write_raster(out.dem, kDem, 1, GDT_Float32, h.data(), kHalfDeg);
    std::vector<unsigned char> rgb(static_cast<std::size_t>(kImage) * kImage * 3);
    for (int r = 0; r < kImage; ++r)
    {
      for (int c = 0; c < kImage; ++c)
      {
        unsigned char* p = &rgb[(static_cast<std::size_t>(r) * kImage + static_cast<std::size_t>(c)) * 3];
        p[0] = static_cast<unsigned char>((c * 7 + r) & 0xff);
        p[1] = static_cast<unsigned char>(((c / 64 + r / 64) % 2) * 120 + 60);
        p[2] = static_cast<unsigned char>((r * 3) & 0xff);
      }
    }
    write_raster(out.image, kImage, 3, GDT_Byte, rgb.data(), kHalfDeg);
    return out;
  }();
  return made;
}

SceneData survey()
{
  SceneData s;
  s.session = "bench ground";
  s.observers.push_back({{45, 126, 182}, 45});
  const tnav::LocalFrame frame({45, 126, 182});
  for (int i = 0; i < 12; ++i)
  {
    tnav::viz::SceneTarget t;
    t.name = fmt::format("T{:02}", i + 1);
    const double a = 0.5 * i;
    t.position = frame.geodetic({(200 + 50 * i) * std::cos(a), (200 + 50 * i) * std::sin(a), 5});
    s.targets.push_back(std::move(t));
  }
  return s;
}

tnav::ops::GroundRequest request(int grid, bool orthophoto = false)
{
  tnav::ops::GroundRequest r;
  r.terrain = rasters().dem.string();
  r.imagery = orthophoto ? ortho().string() : rasters().image.string();
  if (grid > 0)
  {
    r.max_grid = grid;
  }
  return r;
}

std::string label(const SceneData& s)
{
  return s.ground ? fmt::format("grid {}x{}, texture {}x{}", s.ground->columns, s.ground->rows, s.ground->image_width,
                      s.ground->image_height)
                  : std::string("no ground");
}

// The default request (GroundRequest's max_grid), with the image or the orthophoto.
void load(benchmark::State& state, bool orthophoto)
{
  (void)request(0, orthophoto); // the orthophoto is written before the clock runs
  for (auto _ : state)
  {
    SceneData s = survey();
    tnav::ops::add_ground(s, request(0, orthophoto));
    benchmark::DoNotOptimize(s.ground->rgb.data());
    state.SetLabel(label(s));
  }
}

// One frame over the ground of `grid` points a side at most (0: no ground), the camera `nearer`
// times nearer its focal point than the scene's default view.
void frames(benchmark::State& state, int grid, double nearer, bool orthophoto)
{
  SceneData s = survey();
  if (grid > 0)
  {
    tnav::ops::add_ground(s, request(grid, orthophoto));
  }
  auto window = tnav::viz::detail::make_offscreen_window(kSize);
  tnav::viz::detail::SceneView view(s, {}, kSize);
  window->AddRenderer(view.renderer());
  vtkCamera* camera = view.renderer()->GetActiveCamera();
  camera->Dolly(nearer);
  view.renderer()->ResetCameraClippingRange();
  window->Render();
  for (auto _ : state)
  {
    camera->Azimuth(2);
    view.renderer()->ResetCameraClippingRange();
    window->Render();
  }
  window->RemoveRenderer(view.renderer());
  state.SetLabel(label(s));
}

// The scene built over the ground of `grid` points a side and its first frame in a new window
// (the tiles and their levels, the texture's upload and mipmaps, the shaders), as a command pays
// once after add_ground.
void first(benchmark::State& state)
{
  SceneData s = survey();
  tnav::ops::add_ground(s, request(static_cast<int>(state.range(0))));
  for (auto _ : state)
  {
    auto window = tnav::viz::detail::make_offscreen_window(kSize);
    tnav::viz::detail::SceneView view(s, {}, kSize);
    window->AddRenderer(view.renderer());
    window->Render();
    window->RemoveRenderer(view.renderer());
  }
  state.SetLabel(label(s));
}

void frame(benchmark::State& state)
{
  frames(state, static_cast<int>(state.range(0)), 1, false);
}

} // namespace

int main(int argc, char** argv)
{
  setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
  try
  {
    const tnav::viz::RendererInfo info = tnav::viz::offscreen_renderer_info();
    benchmark::AddCustomContext("renderer", info.method + ", " + info.renderer + ", OpenGL " + info.version);
    const char* threads = std::getenv("LP_NUM_THREADS");
    benchmark::AddCustomContext("LP_NUM_THREADS", threads != nullptr ? threads : "(unset: one per core)");
    (void)rasters();
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "tnav_bench_ground: %s\n", e.what());
    return 1;
  }
  benchmark::RegisterBenchmark("ground/load", load, false)->Unit(benchmark::kMillisecond)->Iterations(2);
  benchmark::RegisterBenchmark("ground/first", first)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(2);
  benchmark::RegisterBenchmark("ground/frame", frame)->Arg(1000)->Arg(0)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->Iterations(10);
  benchmark::RegisterBenchmark("ground/close/1000", frames, 1000, 8.0, false)->Unit(benchmark::kMillisecond)->Iterations(10);
  benchmark::RegisterBenchmark("ground/ortho/load", load, true)->Unit(benchmark::kMillisecond)->Iterations(2);
  benchmark::RegisterBenchmark("ground/ortho/frame", frames, 1000, 1.0, true)->Unit(benchmark::kMillisecond)->Iterations(10);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
