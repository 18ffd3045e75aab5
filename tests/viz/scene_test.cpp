// Rendering tests of the scene: baselines, determinism, edge cases, the snapshot API.

#include "image_compare.hpp"
#include "render_window.hpp"
#include "scene_view.hpp"

#include <tnav/ops/scene_source.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/terrain.hpp>
#include <tnav/storage/project.hpp>
#include <tnav/viz/render.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>

namespace tnav::viz
{
namespace
{

const std::filesystem::path kData = TNAV_VIZ_DATA_DIR;

ops::LoadedScene demo(bool covariances)
{
  ops::SceneRequest request;
  request.source = (kData / "demo_session.csv").string();
  if (covariances)
  {
    request.model = SensorModel::paper();
  }
  return ops::load_scene(request);
}

std::string bytes_of(const std::filesystem::path& file)
{
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class Render : public ::testing::Test
{
protected:
  void SetUp() override { dir_ = test::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

// The demo session's snapshots, as `tnav snapshot` writes them (1280x800): these are the pictures
// the closing note refers to.
TEST_F(Render, DemoIsoMatchesBaseline)
{
  SnapshotOptions o;
  const auto png = dir_ / "demo_iso.png";
  const SnapshotStats stats = write_snapshot(demo(false).scene, o, png);
  EXPECT_NE(stats.renderer.renderer.find("llvmpipe"), std::string::npos);
  const std::string failure = test::compare_to_baseline(png, "demo_iso.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

TEST_F(Render, DemoTopWithEllipsoidsMatchesBaseline)
{
  SnapshotOptions o;
  o.scene.view = ViewPreset::top;
  o.scene.ellipsoids = true;
  const auto png = dir_ / "demo_top_ellipsoids.png";
  (void)write_snapshot(demo(true).scene, o, png);
  const std::string failure = test::compare_to_baseline(png, "demo_top_ellipsoids.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

TEST_F(Render, DemoFromTheObserverMatchesBaseline)
{
  SnapshotOptions o;
  o.size = {640, 400};
  o.scene.view = ViewPreset::observer;
  o.scene.ellipsoids = true;
  const auto png = dir_ / "demo_observer_640.png";
  (void)write_snapshot(demo(true).scene, o, png);
  const std::string failure = test::compare_to_baseline(png, "demo_observer_640.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

TEST_F(Render, EllipsoidsOfAPoorUnitShowAtTheSessionScale)
{
  // A unit with a 1.5 deg heading error: its 90 % ellipsoids are tens of metres across at 1 km.
  ops::SceneRequest request;
  request.source = (kData / "demo_session.csv").string();
  SensorModel poor = SensorModel::paper();
  poor.heading.bias = 1.5;
  request.model = poor;
  SnapshotOptions o;
  o.size = {640, 400};
  o.scene.ellipsoids = true;
  o.scene.labels = false;
  const auto png = dir_ / "ellipsoids_poor_unit_640.png";
  (void)write_snapshot(ops::load_scene(request).scene, o, png);
  const std::string failure = test::compare_to_baseline(png, "ellipsoids_poor_unit_640.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

// Pressing `e` at the session's own scale shows every target's uncertainty: the ellipsoids are
// drawn enlarged by a stated factor chosen for the view, so that toggling them changes at least 1 %
// of the pixels within 30 px of each target, for raw targets (CE90 of metres) and for a calibrated
// unit's (a tenth of that) alike.
TEST_F(Render, TogglingEllipsoidsChangesPixelsAroundEveryTarget)
{
  SensorModel calibrated = SensorModel::paper();
  calibrated.heading.sigma = calibrated.pitch.sigma = 0.01;
  calibrated.heading.bias = calibrated.pitch.bias = 0;
  calibrated.range.constant.sigma = 0.02;
  calibrated.east.sigma = calibrated.north.sigma = calibrated.up.sigma = 0.02;
  for (const auto& [what, model] : {std::pair{"raw, the paper's unit", SensorModel::paper()}, std::pair{"calibrated", calibrated}})
  {
    ops::SceneRequest request;
    request.source = (kData / "demo_session.csv").string();
    request.model = model;
    const SceneData scene = ops::load_scene(request).scene;
    const ImageSize size{800, 500};
    auto window = detail::make_offscreen_window(size);
    SceneOptions options;
    options.labels = false;
    detail::SceneView view(scene, options, size);
    window->AddRenderer(view.renderer());
    const auto render = [&](const std::filesystem::path& png) {
      window->Render();
      detail::write_png(window, png);
      vtkNew<vtkPNGReader> reader;
      reader->SetFileName(png.c_str());
      reader->Update();
      vtkNew<vtkImageData> image;
      image->DeepCopy(reader->GetOutput());
      return image;
    };
    const auto off = render(dir_ / "ellipsoids_off.png");
    options.ellipsoids = true;
    view.set_options(options);
    const auto on = render(dir_ / "ellipsoids_on.png");
    EXPECT_GT(view.ellipsoid_exaggeration(), 1) << what;
    std::cout << what << ": ellipsoids x" << view.ellipsoid_exaggeration() << '\n';
    int checked = 0;
    for (std::size_t i = 0; i < scene.targets.size(); ++i)
    {
      const auto d = view.display_of(view.shown_enu(i));
      if (!scene.targets[i].covariance_enu || !d || (*d)[0] < 0 || (*d)[1] < 0 || (*d)[0] >= size.width ||
          (*d)[1] >= size.height)
      {
        continue;
      }
      int changed = 0;
      int total = 0;
      const int cx = static_cast<int>(std::lround((*d)[0]));
      const int cy = static_cast<int>(std::lround((*d)[1]));
      for (int y = std::max(0, cy - 30); y <= std::min(size.height - 1, cy + 30); ++y)
      {
        for (int x = std::max(0, cx - 30); x <= std::min(size.width - 1, cx + 30); ++x)
        {
          ++total;
          int most = 0;
          for (int c = 0; c < 3; ++c)
          {
            most = std::max(most, std::abs(static_cast<int>(on->GetScalarComponentAsDouble(x, y, 0, c)) -
                                           static_cast<int>(off->GetScalarComponentAsDouble(x, y, 0, c))));
          }
          changed += most > 16 ? 1 : 0;
        }
      }
      ++checked;
      EXPECT_GE(changed, total / 100) << what << ": target " << scene.targets[i].name << " at " << cx << "," << cy;
    }
    EXPECT_GE(checked, 10) << what;
    window->RemoveRenderer(view.renderer());
  }
}

TEST_F(Render, IsDeterministic)
{
  SnapshotOptions o;
  o.size = {480, 300};
  o.scene.ellipsoids = true;
  const SceneData scene = demo(true).scene;
  (void)write_snapshot(scene, o, dir_ / "a.png");
  (void)write_snapshot(scene, o, dir_ / "b.png");
  EXPECT_EQ(bytes_of(dir_ / "a.png"), bytes_of(dir_ / "b.png")) << "two renders of one scene differ";
  EXPECT_EQ(test::image_error(dir_ / "a.png", dir_ / "b.png"), 0.0);
}

TEST_F(Render, ACameraTurnIsCaughtByTheTolerance)
{
  // The comparison is not blind: the same scene from the side is far beyond the threshold.
  SnapshotOptions o;
  o.size = {480, 300};
  const SceneData scene = demo(false).scene;
  (void)write_snapshot(scene, o, dir_ / "iso.png");
  o.scene.view = ViewPreset::side;
  (void)write_snapshot(scene, o, dir_ / "side.png");
  EXPECT_GT(test::image_error(dir_ / "iso.png", dir_ / "side.png"), test::kImageThreshold);
}

TEST_F(Render, AThirdOfADegreeCameraTurnIsMeasured)
{
  // What the tolerance means: the error of the demo after turning the camera by 0.3 deg.
  const SceneData scene = demo(false).scene;
  auto render = [&](double azimuth, const std::filesystem::path& png) {
    auto window = detail::make_offscreen_window({640, 400});
    detail::SceneView view(scene, {}, {640, 400});
    window->AddRenderer(view.renderer());
    view.renderer()->GetActiveCamera()->Azimuth(azimuth);
    view.renderer()->ResetCameraClippingRange();
    window->Render();
    detail::write_png(window, png);
    window->RemoveRenderer(view.renderer());
  };
  render(0, dir_ / "a.png");
  render(0.3, dir_ / "b.png");
  const double error = test::image_error(dir_ / "a.png", dir_ / "b.png");
  RecordProperty("thresholded_error_0_3_deg", std::to_string(error));
  std::cout << "thresholded error of a 0.3 deg turn: " << error << '\n';
  EXPECT_GT(error, test::kImageThreshold);
}

TEST_F(Render, EmptySession)
{
  SceneData empty;
  empty.session = "empty";
  SnapshotOptions o;
  o.size = {640, 400};
  const auto png = dir_ / "empty_640.png";
  (void)write_snapshot(empty, o, png);
  const std::string failure = test::compare_to_baseline(png, "empty_640.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

TEST_F(Render, OneTarget)
{
  ops::SceneRequest request;
  request.source = (kData / "one_target.csv").string();
  request.model = SensorModel::paper();
  const ops::LoadedScene one = ops::load_scene(request);
  ASSERT_EQ(one.scene.targets.size(), 1u);
  SnapshotOptions o;
  o.size = {640, 400};
  o.scene.ellipsoids = true;
  o.scene.view = ViewPreset::top;
  const auto png = dir_ / "one_target_640.png";
  (void)write_snapshot(one.scene, o, png);
  const std::string failure = test::compare_to_baseline(png, "one_target_640.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

// No label is drawn under the info panel, the legend or the scale bar: a target label there is
// left out (or moved), a grid label too.
TEST_F(Render, LabelsKeepClearOfThePanelsTheLegendAndTheScaleBar)
{
  ops::SceneRequest request;
  request.source = (kData / "one_target.csv").string();
  request.model = SensorModel::paper();
  const ops::LoadedScene one = ops::load_scene(request);
  for (const ViewPreset preset : {ViewPreset::top, ViewPreset::iso})
  {
    const ImageSize size{640, 400};
    auto window = detail::make_offscreen_window(size);
    SceneOptions options;
    options.ellipsoids = true;
    options.view = preset;
    detail::SceneView view(one.scene, options, size);
    window->AddRenderer(view.renderer());
    window->Render();
    const auto info = view.info_rect();
    const auto scale = view.scale_bar_rect();
    ASSERT_TRUE(info.has_value());
    ASSERT_TRUE(scale.has_value());
    // Where the panel is drawn: its upper left corner at 1.2 % and 98.2 % of the window.
    EXPECT_LT(info->x0, 0.012 * size.width + 1);
    EXPECT_GT(info->y1, 0.982 * size.height - 1);
    EXPECT_GT(info->x1 - info->x0, 300);
    std::vector<detail::ScreenRect> clear = view.legend_rects();
    clear.push_back(*scale);
    EXPECT_GE(clear.size(), 3U);
    for (const detail::DrawnLabel& l : view.drawn_labels())
    {
      EXPECT_FALSE(l.rect.overlaps(*info)) << to_string(preset) << ": " << l.text << " under the info panel at "
                                           << l.rect.x0 << "," << l.rect.y0 << " (panel " << info->x0 << ","
                                           << info->y0 << " - " << info->x1 << "," << info->y1 << ")";
    }
    std::size_t grid = 0;
    for (const detail::DrawnLabel& l : view.drawn_grid_labels())
    {
      ++grid;
      for (const detail::ScreenRect& r : clear)
      {
        EXPECT_FALSE(l.rect.overlaps(r)) << to_string(preset) << ": grid label " << l.text << " at " << l.rect.x0 << ","
                                         << l.rect.y0 << " under " << r.x0 << "," << r.y0 << " - " << r.x1 << "," << r.y1;
      }
    }
    EXPECT_GE(grid, 4U) << to_string(preset);
    window->RemoveRenderer(view.renderer());
  }
}

TEST_F(Render, ManyTargetsAreDrawnAsPoints)
{
  SceneData scene;
  scene.session = "many";
  scene.observers.push_back({{45, 126, 200}, 45});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (int i = 0; i < 5000; ++i)
  {
    scene.targets.push_back({fmt::format("P{}", i), {45 + u(rng), 126 + u(rng), 200 + 100 * u(rng)}, {},
      TargetState::raw, {}, 0});
  }
  detail::SceneView view(scene, {}, {320, 200});
  EXPECT_NE(view.info_text().find("targets as points"), std::string::npos);
  SnapshotOptions o;
  o.size = {320, 200};
  (void)write_snapshot(scene, o, dir_ / "many.png");
  EXPECT_GT(std::filesystem::file_size(dir_ / "many.png"), 1000u);
}

// A station at the origin, T1 400 m east at the station's height, T2 and T3 300 m north and south
// of the ridge's line, over a ground
// 5 m below them (x from -100 to 700 m, y from -220 to 220 m) with a ridge along x = 200 m (up +10 m,
// falling linearly to -5 m at 180 and 220 m). The level line to T1 runs more than 0.5 m below the
// ridge where -5 + 15 (1 - |x - 200| / 20) > 0.5, from x = 200 - 20 (1 - 5.5 / 15) = 187.33 m; T2's
// and T3's lines reach x = 180 m only beyond the ground (|y| > 220 m): they are clear.
SceneData ridge_scene()
{
  SceneData scene;
  scene.session = "ridge";
  const Geodetic origin{45, 126, 200};
  scene.origin = origin;
  scene.observers.push_back({origin, 90});
  const LocalFrame frame(origin);
  scene.targets.push_back({"T1", frame.geodetic({400, 0, 0}), {}, TargetState::raw, {}, 0});
  scene.targets.push_back({"T2", frame.geodetic({200, 300, 0}), {}, TargetState::raw, {}, 0});
  scene.targets.push_back({"T3", frame.geodetic({200, -300, 0}), {}, TargetState::raw, {}, 0});
  SceneGround g;
  g.columns = 41;
  g.rows = 23;
  g.terrain = true;
  HeightGrid h;
  h.west = -100;
  h.south = -220;
  h.dx = 20;
  h.dy = 20;
  h.columns = 41;
  h.rows = 23;
  for (int r = 0; r < 23; ++r)
  {
    for (int c = 0; c < 41; ++c)
    {
      const double x = -100 + 20 * c;
      const double up = c == 15 ? 10.0 : -5.0;
      g.enu.emplace_back(x, -220 + 20 * r, up);
      h.up.push_back(up);
    }
  }
  g.heights = h;
  scene.ground = g;
  return scene;
}

TEST(Scene, LineOfSightBelowTheTerrainIsFound)
{
  const detail::SceneView view(ridge_scene(), {}, {640, 400});
  ASSERT_TRUE(view.sight_blocked_at(0).has_value());
  EXPECT_NEAR(*view.sight_blocked_at(0), 200 - 20 * (1 - 5.5 / 15), 0.01);
  EXPECT_FALSE(view.sight_blocked_at(1).has_value());
  EXPECT_FALSE(view.sight_blocked_at(2).has_value());
  const std::string info = view.info_text();
  EXPECT_NE(info.find("line of sight blocked by terrain  T1 at 187 m"), std::string::npos) << info;
}

// The stretch under the ridge is drawn dashed red, with its legend entry (tolerance: kImageThreshold).
TEST_F(Render, LineOfSightBelowTheTerrainIsDrawn)
{
  SnapshotOptions o;
  o.size = {640, 400};
  o.scene.view = ViewPreset::top;
  const auto png = dir_ / "sight_below_terrain_640.png";
  (void)write_snapshot(ridge_scene(), o, png);
  const std::string failure = test::compare_to_baseline(png, "sight_below_terrain_640.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

// Hills of +-20 m on a 301 x 301 grid 5 m apart (1.5 km a side, centred on the station), no image:
// the ground is drawn in 5 x 5 tiles of 64 cells, each with 7 levels.
SceneData hills_scene()
{
  SceneData scene;
  scene.session = "hills";
  const Geodetic origin{45, 126, 200};
  scene.origin = origin;
  scene.observers.push_back({origin, 0});
  const LocalFrame frame(origin);
  scene.targets.push_back({"T1", frame.geodetic({0, 400, 30}), {}, TargetState::raw, {}, 0});
  SceneGround g;
  g.columns = 301;
  g.rows = 301;
  g.terrain = true;
  for (int r = 0; r < g.rows; ++r)
  {
    for (int c = 0; c < g.columns; ++c)
    {
      const double x = -750 + 5.0 * c;
      const double y = -750 + 5.0 * r;
      g.enu.emplace_back(x, y, 20 * std::sin(x / 40) * std::cos(y / 55) - 10);
    }
  }
  scene.ground = g;
  return scene;
}

struct GroundFrame
{
  std::vector<unsigned char> rgb;
  std::size_t drawn = 0;
  std::size_t full = 0;
};

// One frame of `scene` at 640x400, the camera 250 m up at 600 m south of the station looking
// north and down over the hills, the ground's tolerance `pixels` (negative: the default).
GroundFrame ground_frame(const SceneData& scene, double pixels, double dolly = 1, const SceneOptions& options = {})
{
  constexpr ImageSize size{640, 400};
  auto window = detail::make_offscreen_window(size);
  detail::SceneView view(scene, options, size);
  if (pixels >= 0)
  {
    view.set_ground_tolerance(pixels);
  }
  window->AddRenderer(view.renderer());
  vtkCamera* camera = view.renderer()->GetActiveCamera();
  camera->SetPosition(0, -600, 250);
  camera->SetFocalPoint(0, 100, 0);
  camera->SetViewUp(0, 0, 1);
  camera->SetViewAngle(30);
  camera->Dolly(dolly);
  view.renderer()->ResetCameraClippingRange();
  window->Render();
  vtkNew<vtkUnsignedCharArray> pixels_read;
  EXPECT_EQ(window->GetPixelData(0, 0, size.width - 1, size.height - 1, 0, pixels_read.Get(), 0), 1);
  GroundFrame out;
  out.rgb.assign(pixels_read->GetPointer(0), pixels_read->GetPointer(0) + 3 * size.width * size.height);
  out.drawn = view.ground_triangles_drawn();
  out.full = view.ground_triangles_full();
  window->RemoveRenderer(view.renderer());
  return out;
}

// The share of pixels whose colour differs by more than 24 in a channel.
double differing(const GroundFrame& a, const GroundFrame& b)
{
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < a.rgb.size(); i += 3)
  {
    bool differs = false;
    for (std::size_t k = 0; k < 3; ++k)
    {
      differs = differs || std::abs(int(a.rgb[i + k]) - int(b.rgb[i + k])) > 24;
    }
    n += differs ? 1 : 0;
  }
  return static_cast<double>(n) / static_cast<double>(a.rgb.size() / 3);
}

// The levels of detail draw far fewer triangles than the full grid and look as it does, far and
// near: at most 0.5 % of the pixels change.
TEST(Scene, GroundLevelsOfDetailDrawFewerTrianglesAndLookTheSame)
{
  const SceneData scene = hills_scene();
  const GroundFrame full = ground_frame(scene, 0);
  const GroundFrame lod = ground_frame(scene, -1);
  EXPECT_EQ(lod.full, 2u * 300 * 300);
  EXPECT_GT(full.drawn, lod.full / 3) << "the full grid, less the tiles out of view";
  EXPECT_LT(lod.drawn, full.drawn / 2);
  EXPECT_LT(differing(full, lod), 0.005);
  const GroundFrame full_near = ground_frame(scene, 0, 4);
  const GroundFrame lod_near = ground_frame(scene, -1, 4);
  EXPECT_LT(full_near.drawn, full.drawn) << "tiles out of view are not counted";
  EXPECT_LT(lod_near.drawn, full_near.drawn);
  EXPECT_LT(differing(full_near, lod_near), 0.005);
}

// Tiles of very different levels side by side (a tolerance of 8 pixels) leave no crack: no pixel
// shows the background (as drawn without the ground) between two that show the ground, above and
// below it or left and right of it within 4 pixels, where the full grid shows the ground there and
// in the 12 pixels above (the skirts fill the gaps; the ground's outline against the sky does
// change, far tiles being flatter). The ground alone: no station, target, label, grid or panel,
// and the scale bar's rows left out.
TEST(Scene, GroundTilesOfDifferentLevelsLeaveNoCrack)
{
  SceneData scene = hills_scene();
  scene.observers.clear();
  scene.targets.clear();
  SceneData bare = scene;
  bare.ground.reset();
  SceneOptions o;
  o.labels = false;
  o.lines_of_sight = false;
  o.grid = false;
  o.legend = false;
  o.info = false;
  const GroundFrame none = ground_frame(bare, -1, 1, o);
  const GroundFrame full = ground_frame(scene, 0, 1, o);
  const GroundFrame coarse = ground_frame(scene, 8, 1, o);
  EXPECT_LT(coarse.drawn, full.drawn / 10);
  constexpr int w = 640;
  constexpr int h = 400;
  const auto background = [&](const GroundFrame& f, int x, int y) {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x));
    return std::abs(int(f.rgb[i]) - int(none.rgb[i])) + std::abs(int(f.rgb[i + 1]) - int(none.rgb[i + 1])) +
             std::abs(int(f.rgb[i + 2]) - int(none.rgb[i + 2])) <= 6;
  };
  std::size_t ground = 0;
  std::size_t cracks = 0;
  for (int y = 64; y < h - 12; ++y) // above the scale bar (its length follows the view)
  {
    for (int x = 4; x < w - 4; ++x)
    {
      bool inside = true; // the full grid's ground here and in the 12 pixels above
      for (int up = 0; up <= 12 && inside; ++up)
      {
        inside = !background(full, x, y + up);
      }
      if (!inside)
      {
        continue;
      }
      ++ground;
      const bool between = (!background(coarse, x, y - 4) && !background(coarse, x, y + 4)) ||
                           (!background(coarse, x - 4, y) && !background(coarse, x + 4, y));
      cracks += background(coarse, x, y) && between ? 1 : 0;
    }
  }
  EXPECT_GT(ground, static_cast<std::size_t>(w * h / 2)) << "the ground fills most of the view";
  EXPECT_EQ(cracks, 0u);
}

// With the ellipsoids, each target's CE90 disc lies on the ground under it: on the ridge's top
// (up 10 m), on the ground beside it (-5 m), on the grid's plane off the height model; a round
// error of sigma 2 m has a CE90 of 2 sqrt(-2 ln 0.1) = 4.29193 m, drawn times the exaggeration.
SceneData ridge_scene_with_errors()
{
  SceneData scene = ridge_scene();
  const LocalFrame frame(*scene.origin);
  scene.targets.push_back({"T4", frame.geodetic({200, 100, 30}), {}, TargetState::raw, {}, 0});
  Covariance3 round = Covariance3::Zero();
  round.diagonal() << 4, 4, 1;
  Covariance3 long_east = Covariance3::Zero();
  long_east.diagonal() << 36, 1, 1;
  scene.targets[0].covariance_enu = round;     // T1 over the ground at -5 m
  scene.targets[1].covariance_enu = long_east; // T2 off the height model
  scene.targets[3].covariance_enu = round;     // T4 over the ridge's top
  return scene;
}

TEST(Scene, CE90DiscsLieOnTheGroundUnderTheTargets)
{
  SceneOptions o;
  o.ellipsoids = true;
  const detail::SceneView view(ridge_scene_with_errors(), o, {640, 400});
  const auto& discs = view.ground_discs();
  ASSERT_EQ(discs.size(), 3U);
  const double e = view.ellipsoid_exaggeration();
  const double ce90_round = 2 * std::sqrt(-2 * std::log(0.1));
  EXPECT_EQ(discs[0].target, 0U);
  EXPECT_NEAR(discs[0].centre.x(), 400, 1e-6);
  EXPECT_NEAR(discs[0].centre.z(), -5, 1e-6);
  EXPECT_NEAR(discs[0].radius, ce90_round * e, 1e-6 * e);
  EXPECT_EQ(discs[2].target, 3U);
  EXPECT_NEAR(discs[2].centre.z(), 10, 1e-6);
  EXPECT_NEAR(discs[2].radius, ce90_round * e, 1e-6 * e);
  // T2's CE90 is that of a 6 m by 1 m error: between 1.6449 x 6 (its east error alone) and the
  // round figure of 6 m (12.88 m).
  EXPECT_GT(discs[1].radius, 1.6449 * 6 * e);
  EXPECT_LT(discs[1].radius, 6 * std::sqrt(-2 * std::log(0.1)) * e);
  EXPECT_LE(discs[1].centre.z(), -5 + 1e-9); // the grid's plane, at the lowest ground
  SceneOptions off;
  EXPECT_TRUE(detail::SceneView(ridge_scene_with_errors(), off, {640, 400}).ground_discs().size() == 3U)
    << "computed with the ellipsoids hidden too (shown with them)";
}

// A ground point picked under the cursor lies on the height model where there is one (the
// ridge's top at x = 200 m is 10 m up, the ground beside it -5 m), else on the grid's plane.
TEST_F(Render, TheGroundIsPickedOnTheTerrain)
{
  const ImageSize size{640, 400};
  auto window = detail::make_offscreen_window(size);
  SceneOptions options;
  options.view = ViewPreset::iso;
  detail::SceneView view(ridge_scene(), options, size);
  window->AddRenderer(view.renderer());
  window->Render();
  for (const Vector3& p : {Vector3(200, 0, 10), Vector3(400, 100, -5), Vector3(560, -150, -5)})
  {
    const auto d = view.display_of(p);
    ASSERT_TRUE(d.has_value());
    const auto g = view.pick_ground((*d)[0], (*d)[1]);
    ASSERT_TRUE(g.has_value());
    // Within the pixel's footprint (about a metre here) and on the surface.
    EXPECT_NEAR(g->x(), p.x(), 3) << p.transpose();
    EXPECT_NEAR(g->y(), p.y(), 3) << p.transpose();
    EXPECT_NEAR(g->z(), ridge_scene().ground->heights->height_at(g->x(), g->y()), 0.05) << p.transpose();
  }
  // Off the height model (y > 220 m): the grid's plane, at the lowest ground.
  const auto d = view.display_of(Vector3(300, 320, -5));
  ASSERT_TRUE(d.has_value());
  const auto g = view.pick_ground((*d)[0], (*d)[1]);
  ASSERT_TRUE(g.has_value());
  EXPECT_NEAR(g->z(), -5, 1e-6);
  EXPECT_NEAR(g->y(), 320, 3);
  window->RemoveRenderer(view.renderer());
}

TEST_F(Render, CE90DiscsOnTheTerrainMatchBaseline)
{
  SnapshotOptions o;
  o.size = {640, 400};
  o.scene.view = ViewPreset::iso;
  o.scene.ellipsoids = true;
  const auto png = dir_ / "ce90_discs_terrain_640.png";
  (void)write_snapshot(ridge_scene_with_errors(), o, png);
  const std::string failure = test::compare_to_baseline(png, "ce90_discs_terrain_640.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

TEST(Scene, GridAndScaleAdaptToTheExtent)
{
  EXPECT_EQ(detail::nice_floor(0.7), 0.5);
  EXPECT_EQ(detail::nice_floor(230), 200);
  EXPECT_EQ(detail::nice_floor(1999), 1000);
  EXPECT_EQ(detail::format_distance(1500), "1.5 km");
  EXPECT_EQ(detail::format_distance(20), "20 m");
  const detail::SceneView view(demo(false).scene, {}, {1280, 800});
  EXPECT_EQ(view.grid_spacing(), 200); // the demo spans about 1.3 km
  SceneData small;
  small.observers.push_back({{45, 126, 200}, 0});
  small.targets.push_back({"A", {45.0001, 126, 200}, {}, TargetState::raw, {}, 0});
  EXPECT_LT(detail::SceneView(small, {}, {1280, 800}).grid_spacing(), 10);
}

TEST(Scene, InfoOverlaySaysWhatIsShown)
{
  const detail::SceneView view(demo(false).scene, {}, {1280, 800});
  const std::string info = view.info_text();
  EXPECT_NE(info.find("demo_session"), std::string::npos) << info;
  EXPECT_NE(info.find("13 targets"), std::string::npos) << info;
  EXPECT_NE(info.find("2 reference points"), std::string::npos) << info;
  EXPECT_NE(info.find("45.0000000°N 126.0000000°E h 200.00 m"), std::string::npos) << info;
}

TEST(Scene, CsvSourceMakesStationsTracksAndReferences)
{
  const ops::LoadedScene d = demo(true);
  EXPECT_EQ(d.scene.observers.size(), 2u);
  EXPECT_EQ(d.scene.references.size(), 2u);
  EXPECT_EQ(d.scene.targets.size(), 13u); // T01..T12 and VEH
  ASSERT_EQ(d.scene.tracks.size(), 1u);
  EXPECT_EQ(d.scene.tracks[0].name, "VEH");
  EXPECT_EQ(d.scene.tracks[0].points.size(), 8u);
  EXPECT_TRUE(d.scene.targets[0].covariance_enu.has_value());
  EXPECT_EQ(d.scene.targets.back().station, 1u);
}

TEST(Scene, UnknownSourcesAreRefusedClearly)
{
  ops::SceneRequest request;
  request.source = "survey.gpkg"; // a project file that is not there: the storage library says so
  EXPECT_THROW((void)ops::load_scene(request), storage::StorageError);
  request.source = "survey.txt";
  EXPECT_THROW((void)ops::load_scene(request), UsageError);
}

TEST(Snapshot, OptionsAreChecked)
{
  EXPECT_EQ(parse_image_size("1280x800", "--size").width, 1280);
  EXPECT_EQ(parse_image_size("640x400", "--size").height, 400);
  EXPECT_THROW((void)parse_image_size("1280", "--size"), ParseError);
  EXPECT_THROW((void)parse_image_size("8x8", "--size"), ParseError);
  EXPECT_THROW((void)parse_image_size("100x-3", "--size"), ParseError);
  EXPECT_EQ(parse_view_preset("observer", "--view"), ViewPreset::observer);
  EXPECT_THROW((void)parse_view_preset("front", "--view"), ParseError);
}

TEST(Snapshot, MissingFolderIsAnErrorAndWritesNothing)
{
  SnapshotOptions o;
  o.size = {64, 64};
  EXPECT_THROW((void)write_snapshot(SceneData{}, o, "/nonexistent-tnav-dir/x.png"), RenderError);
}

} // namespace
} // namespace tnav::viz
