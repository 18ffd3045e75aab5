// Frame time of the scene over a large ground: a 1000 x 1000 height model and a 4096 x 4096 image
// (GeoTIFFs written once into a temporary folder), read by ops::add_ground as `snapshot` and
// `view` read them (the height model resampled to at most GroundRequest::max_grid points a side,
// the image to at most max_texture pixels, from its overviews when it has them), drawn off-screen
// (EGL, Mesa llvmpipe) at 1280x800 with a dozen targets and their lines of sight, the camera
// turning 2 degrees a frame. "CPU" is the main thread's time: run with LP_NUM_THREADS=0 so that
// llvmpipe rasterises on it and a frame's CPU time is all of its cost.
//
//   LP_NUM_THREADS=0 build/release/tests/bench/tnav_bench_ground
//
// Cases: ground/load (add_ground: warp of both rasters to the survey's area, as a command pays
// once), ground/frame/<grid> (one frame with the height model resampled to at most that many
// points a side: 512 is the default; 0: the same scene without a ground).

#include "render_window.hpp"
#include "scene_view.hpp"

#include <tnav/core/geodesy.hpp>
#include <tnav/ops/ground.hpp>

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <unistd.h>

namespace
{

namespace fs = std::filesystem;
using tnav::viz::SceneData;

constexpr tnav::viz::ImageSize kSize{1280, 800};
constexpr int kDem = 1000;
constexpr int kImage = 4096;

struct Rasters
{
  fs::path dir;
  fs::path dem;
  fs::path image;
  ~Rasters()
  {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

void write_raster(const fs::path& file, int size, int bands, GDALDataType type, const void* data, double half_deg)
{
  GDALDatasetH ds = GDALCreate(GDALGetDriverByName("GTiff"), file.c_str(), size, size, bands, type, nullptr);
  if (ds == nullptr)
  {
    throw std::runtime_error("cannot write " + file.string());
  }
  const double gt[6] = {126 - half_deg, 2 * half_deg / size, 0, 45 + half_deg, 0, -2 * half_deg / size};
  GDALSetGeoTransform(ds, const_cast<double*>(gt));
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  OSRImportFromEPSG(srs, 4326);
  GDALSetSpatialRef(ds, srs);
  OSRDestroySpatialReference(srs);
  const int bytes = GDALGetDataTypeSizeBytes(type);
  if (GDALDatasetRasterIO(ds, GF_Write, 0, 0, size, size, const_cast<void*>(data), size, size, type, bands, nullptr,
        static_cast<GSpacing>(bytes) * bands, static_cast<GSpacing>(bytes) * bands * size, bytes) != CE_None)
  {
    throw std::runtime_error("cannot write the pixels of " + file.string());
  }
  GDALClose(ds);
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
    // The height model: 0.02 deg (about 1.6 x 2.2 km) a side, hills of +-30 m around 180 m.
    std::vector<float> h(static_cast<std::size_t>(kDem) * kDem);
    for (int r = 0; r < kDem; ++r)
    {
      for (int c = 0; c < kDem; ++c)
      {
        h[static_cast<std::size_t>(r) * kDem + static_cast<std::size_t>(c)] =
          static_cast<float>(180 + 30 * std::sin(c / 60.0) * std::cos(r / 80.0));
      }
    }
    write_raster(out.dem, kDem, 1, GDT_Float32, h.data(), 0.01);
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
    write_raster(out.image, kImage, 3, GDT_Byte, rgb.data(), 0.01);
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

tnav::ops::GroundRequest request(int grid)
{
  tnav::ops::GroundRequest r;
  r.terrain = rasters().dem.string();
  r.imagery = rasters().image.string();
  r.max_grid = grid;
  return r;
}

void load(benchmark::State& state)
{
  for (auto _ : state)
  {
    SceneData s = survey();
    tnav::ops::add_ground(s, request(512));
    benchmark::DoNotOptimize(s.ground->rgb.data());
    state.SetLabel(fmt::format("grid {}x{}, texture {}x{}", s.ground->columns, s.ground->rows, s.ground->image_width,
      s.ground->image_height));
  }
}

void frame(benchmark::State& state)
{
  SceneData s = survey();
  if (state.range(0) > 0)
  {
    tnav::ops::add_ground(s, request(static_cast<int>(state.range(0))));
  }
  auto window = tnav::viz::detail::make_offscreen_window(kSize);
  tnav::viz::detail::SceneView view(s, {}, kSize);
  window->AddRenderer(view.renderer());
  window->Render();
  vtkCamera* camera = view.renderer()->GetActiveCamera();
  for (auto _ : state)
  {
    camera->Azimuth(2);
    view.renderer()->ResetCameraClippingRange();
    window->Render();
  }
  window->RemoveRenderer(view.renderer());
  state.SetLabel(s.ground ? fmt::format("grid {}x{}, texture {}x{}", s.ground->columns, s.ground->rows,
                             s.ground->image_width, s.ground->image_height)
                         : std::string("no ground"));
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
  benchmark::RegisterBenchmark("ground/load", load)->Unit(benchmark::kMillisecond)->Iterations(2);
  benchmark::RegisterBenchmark("ground/frame", frame)->Arg(0)->Arg(128)->Arg(256)->Arg(512)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(10);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
