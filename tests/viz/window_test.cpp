// The on-screen viewer and the X11 off-screen fallback, run under xvfb-run (tests/viz/CMakeLists.txt).

#include "image_compare.hpp"

#include <tnav/ops/scene_source.hpp>
#include <tnav/viz/render.hpp>
#include <tnav/viz/viewer.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

namespace tnav::viz
{
namespace
{

ops::LoadedScene demo()
{
  ops::SceneRequest request;
  request.source = (std::filesystem::path(TNAV_VIZ_DATA_DIR) / "demo_session.csv").string();
  request.model = SensorModel::paper();
  return ops::load_scene(request);
}

TEST(Window, OnScreenViewerRendersPicksAndTakesKeys)
{
  if (!x_display_available())
  {
    GTEST_SKIP() << "no X display (this test runs under xvfb-run)";
  }
  const auto dir = test::temp_dir("window");
  const ops::LoadedScene d = demo();
  ViewerOptions o;
  o.size = {800, 500};
  o.scene.view = ViewPreset::top;
  o.screenshot_dir = dir;
  Viewer viewer(d.scene, o);
  viewer.render();
  const auto p = viewer.display_position(4);
  ASSERT_TRUE(p.has_value());
  viewer.click(static_cast<int>(std::lround((*p)[0])), static_cast<int>(std::lround((*p)[1])));
  EXPECT_EQ(viewer.selection(), std::vector<std::size_t>{4});
  viewer.press_key("h");
  EXPECT_FALSE(viewer.help_text().empty());
  viewer.press_key("x");
  EXPECT_TRUE(std::filesystem::exists(dir / "tnav-1.png"));
  std::filesystem::remove_all(dir);
}

TEST(Window, X11OffscreenGivesTheSamePictureAsEgl)
{
  if (!x_display_available())
  {
    GTEST_SKIP() << "no X display (this test runs under xvfb-run)";
  }
  const auto dir = test::temp_dir("x11");
  SnapshotOptions o;
  o.size = {640, 400};
  const SceneData scene = demo().scene;
  setenv("TNAV_OFFSCREEN", "x11", 1);
  const SnapshotStats x11 = write_snapshot(scene, o, dir / "x11.png");
  setenv("TNAV_OFFSCREEN", "egl", 1);
  const SnapshotStats egl = write_snapshot(scene, o, dir / "egl.png");
  unsetenv("TNAV_OFFSCREEN");
  EXPECT_EQ(x11.renderer.method, "X11 off-screen");
  EXPECT_EQ(egl.renderer.method, "EGL surfaceless");
  EXPECT_LE(test::image_error(dir / "x11.png", dir / "egl.png"), test::kImageThreshold);
  std::filesystem::remove_all(dir);
}

} // namespace
} // namespace tnav::viz
