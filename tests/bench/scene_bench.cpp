// Time to build and render the scene off-screen (EGL, Mesa llvmpipe) for 1e3, 1e4 and 1e5
// targets, and the frame time of a camera move on each. One new window per build+render, so
// the first render's shader compilation counts; the camera move is the next frames' cost.
// Targets: uniform in a 2 km square, 0-100 m up, all shot from one station, with labels and lines
// of sight on; at 1280x800. Up to 2000 targets are sphere glyphs, above that vertices.
//
// At the largest count the camera move runs twice: the full scene, and the targets alone.
// "Time" is wall-clock, "CPU" the main thread's: llvmpipe rasterises on its own threads
// (LP_NUM_THREADS, default one per core) unless LP_NUM_THREADS=0, when the CPU time is all of it.
//
//   build/release/tests/bench/tnav_bench_scene [--max=N] [Google Benchmark flags]
//   LP_NUM_THREADS=0 build/release/tests/bench/tnav_bench_scene --benchmark_filter=camera_move

#include "render_window.hpp"
#include "scene_view.hpp"

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <vtkCamera.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <cstdlib>
#include <cstring>
#include <map>
#include <random>

namespace
{

using tnav::viz::SceneData;

const SceneData& scene_of(std::size_t n)
{
  static std::map<std::size_t, SceneData> cache;
  auto [it, inserted] = cache.try_emplace(n);
  if (inserted)
  {
    SceneData& s = it->second;
    s.session = fmt::format("bench {}", n);
    s.observers.push_back({{45, 126, 200}, 45});
    const tnav::LocalFrame frame({45, 126, 200});
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1000, 1000);
    std::uniform_real_distribution<double> up(0, 100);
    s.targets.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      tnav::viz::SceneTarget t;
      t.name = fmt::format("T{}", i);
      t.position = frame.geodetic({u(rng), u(rng), up(rng)});
      s.targets.push_back(std::move(t));
    }
  }
  return it->second;
}

constexpr tnav::viz::ImageSize kSize{1280, 800};

void build_and_render(benchmark::State& state)
{
  const SceneData& scene = scene_of(static_cast<std::size_t>(state.range(0)));
  std::string renderer;
  for (auto _ : state)
  {
    std::string method;
    auto window = tnav::viz::detail::make_offscreen_window(kSize, &method);
    tnav::viz::detail::SceneView view(scene, {}, kSize);
    window->AddRenderer(view.renderer());
    window->Render();
    renderer = method + ", " + tnav::viz::detail::renderer_info(window, method).renderer;
    window->RemoveRenderer(view.renderer());
  }
  state.SetLabel(renderer);
}

// range(1): 0 the full scene; 1 the targets alone (no grid, labels, lines of sight, legend or
// info overlay), to show what of a frame is the targets' own.
void camera_move(benchmark::State& state)
{
  const SceneData& scene = scene_of(static_cast<std::size_t>(state.range(0)));
  auto window = tnav::viz::detail::make_offscreen_window(kSize);
  tnav::viz::SceneOptions options;
  if (state.range(1) == 1)
  {
    options.grid = options.labels = options.lines_of_sight = options.legend = options.info = false;
  }
  tnav::viz::detail::SceneView view(scene, options, kSize);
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
  state.SetLabel(state.range(1) == 1 ? "targets alone" : "full scene");
}

} // namespace

int main(int argc, char** argv)
{
  long max = 100000;
  for (int i = 1; i < argc; ++i)
  {
    if (std::strncmp(argv[i], "--max=", 6) == 0)
    {
      max = std::strtol(argv[i] + 6, nullptr, 10);
      argv[i] = argv[--argc];
      --i;
    }
  }
  setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
  try
  {
    const tnav::viz::RendererInfo info = tnav::viz::offscreen_renderer_info();
    benchmark::AddCustomContext("renderer", info.method + ", " + info.renderer + ", OpenGL " + info.version);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "tnav_bench_scene: %s\n", e.what());
    return 1;
  }
  for (long n = 1000; n <= max; n *= 10)
  {
    benchmark::RegisterBenchmark("scene/build_and_first_render", build_and_render)
      ->Arg(n)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(n >= 100000 ? 2 : 3);
    benchmark::RegisterBenchmark("scene/camera_move_frame", camera_move)
      ->Args({n, 0})
      ->Unit(benchmark::kMillisecond)
      ->Iterations(10);
    if (n == max)
    {
      benchmark::RegisterBenchmark("scene/camera_move_frame", camera_move)
        ->Args({n, 1})
        ->Unit(benchmark::kMillisecond)
        ->Iterations(10);
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
