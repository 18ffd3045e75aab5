#include "render_window.hpp"
#include "scene_view.hpp"

#include <tnav/viz/render.hpp>

#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <chrono>

namespace tnav::viz
{

SnapshotStats write_snapshot(const SceneData& scene, const SnapshotOptions& options, const std::filesystem::path& png)
{
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  SnapshotStats stats;
  std::string method;
  const auto t0 = Clock::now();
  vtkSmartPointer<vtkRenderWindow> window = detail::make_offscreen_window(options.size, &method);
  detail::SceneView view(scene, options.scene, options.size);
  window->AddRenderer(view.renderer());
  const auto t1 = Clock::now();
  window->Render();
  const auto t2 = Clock::now();
  detail::write_png(window, png);
  const auto t3 = Clock::now();
  stats.build_seconds = seconds(t0, t1);
  stats.render_seconds = seconds(t1, t2);
  stats.write_seconds = seconds(t2, t3);
  stats.renderer = detail::renderer_info(window, method);
  window->RemoveRenderer(view.renderer());
  return stats;
}

} // namespace tnav::viz
