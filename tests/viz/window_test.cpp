// The on-screen viewer and the X11 off-screen fallback, run under xvfb-run (tests/viz/CMakeLists.txt).

#include "image_compare.hpp"

#include <tnav/ops/scene_source.hpp>
#include <tnav/viz/render.hpp>
#include <tnav/viz/viewer.hpp>

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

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

// Real X events: xdotool (XTEST) moves the pointer over the window, presses buttons and keys; the
// viewer's own event loop (Viewer::run) handles them. Each step runs from the loop's timer and
// waits (at most 10 s) until its effect shows before the next one starts.
struct Step
{
  std::function<void()> act;
  std::function<bool()> done;
};

void xdotool(const std::string& args)
{
  const std::string command = "xdotool " + args + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

bool have_xdotool()
{
  return std::system("command -v xdotool >/dev/null 2>&1") == 0;
}

void drive(Viewer& viewer, std::vector<Step> steps)
{
  std::size_t k = 0;
  bool waiting = false;
  auto since = std::chrono::steady_clock::now();
  viewer.run(
    [&] {
      if (waiting)
      {
        if (!steps[k].done())
        {
          if (std::chrono::steady_clock::now() - since < std::chrono::seconds(10))
          {
            return true;
          }
          ADD_FAILURE() << "step " << k + 1 << " of " << steps.size() << ": its effect did not show in 10 s";
        }
        waiting = false;
        ++k;
      }
      if (k >= steps.size())
      {
        return false;
      }
      steps[k].act();
      waiting = true;
      since = std::chrono::steady_clock::now();
      return true;
    },
    100);
}

// xdotool's window-relative pixel for a display position (VTK's origin is the lower left).
std::string at(const Viewer& viewer, int height, std::array<double, 2> d)
{
  return "mousemove --window " + std::to_string(viewer.x_window()) + " " + std::to_string(std::lround(d[0])) +
         " " + std::to_string(height - 1 - std::lround(d[1]));
}

class WindowEvents : public ::testing::Test
{
protected:
  void SetUp() override
  {
    if (!x_display_available())
    {
      GTEST_SKIP() << "no X display (this test runs under xvfb-run)";
    }
    if (!have_xdotool())
    {
      GTEST_SKIP() << "no xdotool (scripts/install-deps.sh installs it)";
    }
  }
  static constexpr ImageSize kSize{800, 500};
  static ViewerOptions options(ViewPreset view)
  {
    ViewerOptions o;
    o.size = kSize;
    o.scene.view = view;
    return o;
  }
};

TEST_F(WindowEvents, TheWheelZoomsTowardsThePointUnderTheCursor)
{
  const ops::LoadedScene d = demo();
  Viewer viewer(d.scene, options(ViewPreset::iso));
  viewer.render();
  // A target well off the view's centre: the cursor on it, three notches in, then two out.
  std::size_t pick = 0;
  double far = -1;
  for (std::size_t i = 0; i < d.scene.targets.size(); ++i)
  {
    const auto p = viewer.display_position(i);
    const double off = p ? std::hypot((*p)[0] - 400, (*p)[1] - 250) : -1;
    if (p && off > far && off < 300)
    {
      pick = i;
      far = off;
    }
  }
  ASSERT_GT(far, 100);
  const std::array<double, 2> cursor{std::round((*viewer.display_position(pick))[0]), std::round((*viewer.display_position(pick))[1])};
  const std::size_t other = pick == 0 ? 1 : 0;
  const auto spread = [&] {
    const auto a = viewer.display_position(pick);
    const auto b = viewer.display_position(other);
    return std::hypot((*a)[0] - (*b)[0], (*a)[1] - (*b)[1]);
  };
  const double spread0 = spread();
  double spread_in = 0;
  std::array<double, 2> after_in{};
  std::array<double, 2> after_out{};
  drive(viewer,
    {{[&] { xdotool(at(viewer, kSize.height, cursor) + " click --repeat 3 --delay 30 4"); },
       [&] { return spread() > 1.4 * spread0; }},
      {[&] {
         spread_in = spread();
         after_in = *viewer.display_position(pick);
         xdotool(at(viewer, kSize.height, cursor) + " click --repeat 2 --delay 30 5");
       },
        [&] { return spread() < 0.8 * spread_in; }},
      {[&] { after_out = *viewer.display_position(pick); }, [] { return true; }}});
  // Three notches of 1.25 each scale the camera's distance to the ground under the cursor by
  // 1/1.95; two targets at other depths spread apart by less.
  EXPECT_GT(spread_in / spread0, 1.4);
  EXPECT_LE(std::hypot(after_in[0] - cursor[0], after_in[1] - cursor[1]), 2.0);
  EXPECT_LE(std::hypot(after_out[0] - cursor[0], after_out[1] - cursor[1]), 2.0);
}

TEST_F(WindowEvents, FlyToCentresThePickedTarget)
{
  const ops::LoadedScene d = demo();
  Viewer viewer(d.scene, options(ViewPreset::top));
  viewer.render();
  const std::size_t target = 4;
  const auto p = viewer.display_position(target);
  ASSERT_TRUE(p.has_value());
  ASSERT_GT(std::hypot((*p)[0] - 400, (*p)[1] - 250), 50); // not already in the middle
  drive(viewer, {{[&] { xdotool(at(viewer, kSize.height, *p) + " click 1"); }, [&] { return !viewer.selection().empty(); }},
                  {[&] { xdotool("key f"); }, [&] { return viewer.status_text().rfind("centred on", 0) == 0; }}});
  ASSERT_EQ(viewer.selection(), std::vector<std::size_t>{target});
  const auto c = viewer.display_position(target);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR((*c)[0], 400, 2.0);
  EXPECT_NEAR((*c)[1], 250, 2.0);
  // It flew there: several frames, each nearer the target than the one before, the last on it.
  const auto flight = viewer.last_flight();
  ASSERT_GE(flight.size(), 5U);
  const std::array<double, 3> end = flight.back();
  double before = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < flight.size(); ++k)
  {
    const double left = std::hypot(flight[k][0] - end[0], flight[k][1] - end[1], flight[k][2] - end[2]);
    EXPECT_LT(left, before) << "frame " << k;
    EXPECT_GT(left, 0) << "frame " << k;
    before = left;
  }
  const auto drawn = viewer.display_of(end);
  ASSERT_TRUE(drawn.has_value());
  EXPECT_NEAR((*drawn)[0], (*c)[0], 1e-6);
  EXPECT_NEAR((*drawn)[1], (*c)[1], 1e-6);
}

TEST_F(WindowEvents, ADragCannotFlipOrRollTheScene)
{
  const ops::LoadedScene d = demo();
  Viewer viewer(d.scene, options(ViewPreset::iso));
  viewer.render();
  std::vector<CameraPose> poses;
  const auto drag = [&](int x0, int y0, int x1, int y1, const std::string& modifier) {
    std::string moves;
    for (int k = 1; k <= 12; ++k)
    {
      moves += " mousemove --window " + std::to_string(viewer.x_window()) + " " + std::to_string(x0 + (x1 - x0) * k / 12) +
               " " + std::to_string(y0 + (y1 - y0) * k / 12) + " sleep 0.02";
    }
    const std::string down = modifier.empty() ? "" : " keydown " + modifier;
    const std::string up = modifier.empty() ? "" : " keyup " + modifier;
    xdotool("mousemove --window " + std::to_string(viewer.x_window()) + " " + std::to_string(x0) + " " +
            std::to_string(y0) + down + " mousedown 1" + moves + " mouseup 1" + up);
  };
  const auto changed = [&] {
    const CameraPose c = viewer.camera_pose();
    return poses.empty() || std::abs(c.elevation_deg - poses.back().elevation_deg) > 0.5 ||
           std::abs(c.right[0] - poses.back().right[0]) > 1e-3;
  };
  const auto record = [&] { poses.push_back(viewer.camera_pose()); };
  // A step whose effect cannot be seen (a drag that changes nothing) waits half a second.
  auto settled = [] {
    return [t = std::optional<std::chrono::steady_clock::time_point>()]() mutable {
      t = t.value_or(std::chrono::steady_clock::now());
      return std::chrono::steady_clock::now() - *t > std::chrono::milliseconds(500);
    };
  };
  // X's y grows downwards: dragging down raises the camera (200 px: 36 degrees), up lowers it
  // towards the horizon (440 px: 79 degrees).
  drive(viewer, {{[&] { record(); drag(400, 100, 410, 300, ""); }, changed},
                  {[&] { record(); drag(400, 100, 410, 300, ""); }, changed},
                  {[&] { record(); drag(400, 470, 390, 30, ""); }, changed},
                  {[&] { record(); drag(400, 470, 390, 30, ""); }, changed},
                  {[&] { record(); drag(200, 250, 600, 250, "ctrl"); }, settled()},
                  {[&] { record(); drag(200, 300, 700, 100, ""); }, changed},
                  {record, [] { return true; }}});
  ASSERT_EQ(poses.size(), 7U);
  EXPECT_NEAR(poses[2].elevation_deg, 90, 1e-6); // down past straight down: straight down
  EXPECT_NEAR(poses[4].elevation_deg, 3, 1e-6);  // up past the horizon: a few degrees above it
  for (const CameraPose& c : poses)
  {
    EXPECT_GE(c.elevation_deg, 3 - 1e-6);
    EXPECT_LE(c.elevation_deg, 90 + 1e-6);
    EXPECT_NEAR(c.right[2], 0, 1e-9) << "no roll: the screen's horizontal stays level";
    EXPECT_GE(c.up[2], -1e-9) << "the view-up points up";
  }
  EXPECT_NEAR(poses[5].elevation_deg, poses[4].elevation_deg, 1e-6) << "ctrl+drag (VTK's spin) does nothing";
}

TEST_F(WindowEvents, TheBalloonKeepsClearOfTheMeasurementAndTheLabels)
{
  const ops::LoadedScene d = demo();
  Viewer viewer(d.scene, options(ViewPreset::top));
  viewer.render();
  // The second target is the one nearest the lower left, where the measurement panel is.
  std::size_t first = 0;
  std::size_t second = 0;
  double low = 1e9;
  double high = -1;
  for (std::size_t i = 0; i < d.scene.targets.size(); ++i)
  {
    const auto p = viewer.display_position(i);
    if (!p || (*p)[0] < 10 || (*p)[1] < 10 || (*p)[0] > 790 || (*p)[1] > 490)
    {
      continue;
    }
    if ((*p)[0] + (*p)[1] < low)
    {
      low = (*p)[0] + (*p)[1];
      second = i;
    }
    if ((*p)[0] + (*p)[1] > high)
    {
      high = (*p)[0] + (*p)[1];
      first = i;
    }
  }
  ASSERT_NE(first, second);
  drive(viewer,
    {{[&] { xdotool(at(viewer, kSize.height, *viewer.display_position(first)) + " click 1"); },
       [&] { return viewer.selection().size() == 1; }},
      {[&] { xdotool(at(viewer, kSize.height, *viewer.display_position(second)) + " click 1"); },
        [&] { return viewer.selection().size() == 2; }}});
  ASSERT_EQ(viewer.selection(), (std::vector<std::size_t>{first, second}));
  viewer.render();
  const auto balloon = viewer.balloon_box();
  const auto panel = viewer.measurement_box();
  ASSERT_TRUE(balloon.has_value());
  ASSERT_TRUE(panel.has_value());
  EXPECT_FALSE(balloon->overlaps(*panel)) << "balloon " << balloon->x0 << "," << balloon->y0 << " - " << balloon->x1
                                          << "," << balloon->y1 << ", measurement " << panel->x0 << "," << panel->y0
                                          << " - " << panel->x1 << "," << panel->y1;
  EXPECT_GE(balloon->x0, 0);
  EXPECT_GE(balloon->y0, 0);
  EXPECT_LE(balloon->x1, kSize.width);
  EXPECT_LE(balloon->y1, kSize.height);
  const auto labels = viewer.drawn_labels();
  EXPECT_GE(labels.size(), 5U);
  for (const auto& [text, box] : labels)
  {
    EXPECT_FALSE(box.overlaps(*balloon)) << text << " under the balloon";
    EXPECT_FALSE(box.overlaps(*panel)) << text << " under the measurement";
    EXPECT_NE(text, d.scene.targets[second].name) << "the balloon names its target";
  }
}

// The output of a shell command (GeographicLib's tools: CartConvert, GeodSolve).
std::string output_of(const std::string& command)
{
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr)
  {
    return out;
  }
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr)
  {
    out += buffer;
  }
  pclose(pipe);
  return out;
}

std::vector<double> numbers_of(const std::string& text)
{
  std::vector<double> v;
  std::istringstream in(text);
  double x = 0;
  while (in >> x)
  {
    v.push_back(x);
  }
  return v;
}

std::string geodetic_words(const Geodetic& g)
{
  return fmt::format("{:.12f} {:.12f} {:.9f}", g.lat, g.lon, g.h);
}

// `to` in the local cartesian frame at `from` (GeographicLib's CartConvert -l): east, north, up.
std::array<double, 3> local_of(const Geodetic& from, const Geodetic& to)
{
  const std::vector<double> v =
    numbers_of(output_of("echo " + geodetic_words(to) + " | CartConvert -p 9 -l " + geodetic_words(from)));
  EXPECT_EQ(v.size(), 3U);
  return v.size() == 3 ? std::array<double, 3>{v[0], v[1], v[2]} : std::array<double, 3>{};
}

// The figures of a measurement against GeographicLib: the slant range, azimuth and elevation from
// `to` in `from`'s local frame (CartConvert), the horizontal range the geodesic (GeodSolve), the
// height difference that of the two heights; and the panel shows the same slant range.
void expect_independent_figures(const Measurement& m, const std::string& panel)
{
  const std::array<double, 3> l = local_of(m.from_position, m.to_position);
  const double slant = std::hypot(l[0], l[1], l[2]);
  const double pi = 3.14159265358979323846;
  double azimuth = std::atan2(l[0], l[1]) * 180 / pi;
  azimuth += azimuth < 0 ? 360 : 0;
  const double elevation = std::atan2(l[2], std::hypot(l[0], l[1])) * 180 / pi;
  const std::vector<double> g = numbers_of(output_of(fmt::format("echo {:.12f} {:.12f} {:.12f} {:.12f} | GeodSolve -i -p 9",
    m.from_position.lat, m.from_position.lon, m.to_position.lat, m.to_position.lon)));
  ASSERT_EQ(g.size(), 3U);
  EXPECT_NEAR(m.inverse.slant_range, slant, 1e-6);
  EXPECT_NEAR(m.inverse.horizontal_range, g[2], 1e-6);
  EXPECT_NEAR(m.inverse.height_difference, m.to_position.h - m.from_position.h, 1e-9);
  EXPECT_NEAR(m.inverse.azimuth, azimuth, 1e-7);
  EXPECT_NEAR(m.inverse.elevation, elevation, 1e-7);
  // The panel's figures (6 decimals) are those.
  const auto shown = [&](const std::string& label) {
    const std::size_t at = panel.find(label);
    return at == std::string::npos ? std::nan("") : std::stod(panel.substr(at + label.size()));
  };
  EXPECT_NEAR(shown("slant range"), slant, 1.5e-6) << panel;
  EXPECT_NEAR(shown("horizontal range"), g[2], 1.5e-6) << panel;
  EXPECT_NEAR(shown("height difference"), m.to_position.h - m.from_position.h, 1.5e-6) << panel;
  EXPECT_NEAR(shown("azimuth"), azimuth, 1e-7) << panel;
}

TEST_F(WindowEvents, MeasuresFromTheObserverAndToAPointPickedOnTheGround)
{
  if (std::system("command -v CartConvert >/dev/null 2>&1 && command -v GeodSolve >/dev/null 2>&1") != 0)
  {
    GTEST_SKIP() << "no GeographicLib tools (scripts/install-deps.sh installs geographiclib-tools)";
  }
  const ops::LoadedScene d = demo();
  Viewer viewer(d.scene, options(ViewPreset::iso));
  viewer.render();
  const std::size_t target = 4;
  const auto p = viewer.display_position(target);
  ASSERT_TRUE(p.has_value());
  // A ground pixel away from every target and panel.
  std::array<double, 2> ground_px{};
  for (const std::array<double, 2> c : {std::array<double, 2>{300, 330}, {520, 300}, {450, 160}, {250, 200}})
  {
    bool clear = viewer.ground_at(static_cast<int>(c[0]), static_cast<int>(c[1])).has_value();
    for (std::size_t i = 0; clear && i < d.scene.targets.size(); ++i)
    {
      const auto q = viewer.display_position(i);
      clear = !q || std::hypot((*q)[0] - c[0], (*q)[1] - c[1]) > 20;
    }
    if (clear)
    {
      ground_px = c;
      break;
    }
  }
  ASSERT_GT(ground_px[0], 0) << "no clear ground pixel";
  const std::string ctrl_click = at(viewer, kSize.height, ground_px) + " keydown ctrl click 1 keyup ctrl";
  std::optional<Measurement> observer_target;
  std::optional<Measurement> target_ground;
  std::optional<Measurement> observer_ground;
  std::string panel_observer_target;
  std::string panel_target_ground;
  std::string panel_observer_ground;
  const auto kinds = [&](MeasureEnd from, MeasureEnd to) {
    return [&viewer, from, to] {
      const auto m = viewer.measurement();
      return m && m->from_kind == from && m->to_kind == to;
    };
  };
  drive(viewer,
    {{[&] { xdotool(at(viewer, kSize.height, *p) + " click 1"); }, [&] { return viewer.selection().size() == 1; }},
      {[&] { xdotool("key m"); }, kinds(MeasureEnd::observer, MeasureEnd::target)},
      {[&] {
         observer_target = viewer.measurement();
         panel_observer_target = viewer.measurement_text();
         xdotool("key m"); // off again: the target alone
       },
        [&] { return !viewer.measurement(); }},
      {[&] { xdotool(ctrl_click); }, kinds(MeasureEnd::target, MeasureEnd::ground)},
      {[&] {
         target_ground = viewer.measurement();
         panel_target_ground = viewer.measurement_text();
         xdotool("key Escape");
       },
        [&] { return viewer.selection().empty() && !viewer.measurement(); }},
      {[&] { xdotool(ctrl_click); }, kinds(MeasureEnd::observer, MeasureEnd::ground)},
      {[&] {
         observer_ground = viewer.measurement();
         panel_observer_ground = viewer.measurement_text();
       },
        [] { return true; }}});
  ASSERT_TRUE(observer_target && target_ground && observer_ground);
  const SceneTarget& t = d.scene.targets[target];
  const Geodetic& station = d.scene.observers.at(t.station).position;
  // The ends: the target's station, the target as shown, the same ground point twice.
  EXPECT_EQ(observer_target->from, t.station);
  EXPECT_EQ(observer_target->to, target);
  EXPECT_DOUBLE_EQ(observer_target->from_position.lat, station.lat);
  EXPECT_DOUBLE_EQ(observer_target->from_position.h, station.h);
  EXPECT_DOUBLE_EQ(observer_target->to_position.lat, t.position.lat);
  EXPECT_DOUBLE_EQ(target_ground->from_position.lat, t.position.lat);
  EXPECT_DOUBLE_EQ(observer_ground->from_position.lon, d.scene.observers.front().position.lon);
  EXPECT_DOUBLE_EQ(observer_ground->to_position.lat, target_ground->to_position.lat);
  const std::string observer_name =
    d.scene.observers.size() > 1 ? fmt::format("observer {}", t.station + 1) : std::string("observer");
  EXPECT_EQ(panel_observer_target.rfind(observer_name + " -> " + t.name + "\n", 0), 0U) << panel_observer_target;
  EXPECT_EQ(panel_target_ground.rfind(t.name + " -> ground point", 0), 0U) << panel_target_ground;
  // The ground point is where the click was: in the scene's frame (GeographicLib's local
  // cartesian frame at the scene's origin), it is drawn under the clicked pixel, on the ground.
  const Geodetic origin = viewer.frame().geodetic(Vector3(0, 0, 0));
  const std::array<double, 3> e = local_of(origin, target_ground->to_position);
  const auto drawn = viewer.display_of(e);
  ASSERT_TRUE(drawn.has_value());
  EXPECT_NEAR((*drawn)[0], ground_px[0], 1.0);
  EXPECT_NEAR((*drawn)[1], ground_px[1], 1.0);
  const auto picked = viewer.ground_at(static_cast<int>(ground_px[0]), static_cast<int>(ground_px[1]));
  ASSERT_TRUE(picked.has_value());
  EXPECT_NEAR(e[0], (*picked)[0], 1e-3);
  EXPECT_NEAR(e[1], (*picked)[1], 1e-3);
  EXPECT_NEAR(e[2], (*picked)[2], 1e-3);
  expect_independent_figures(*observer_target, panel_observer_target);
  expect_independent_figures(*target_ground, panel_target_ground);
  expect_independent_figures(*observer_ground, panel_observer_ground);
  // A measure to the observer has the target's own uncertainty; ground points are taken as known.
  EXPECT_EQ(observer_target->sigma.has_value(), t.covariance_enu.has_value());
  EXPECT_FALSE(observer_ground->sigma.has_value());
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
