// The interactive viewer, driven through vtkGenericRenderWindowInteractor without an event loop:
// synthetic clicks at targets' display positions and key presses.

#include "image_compare.hpp"

#include <tnav/ops/scene_source.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/geoid.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/viz/viewer.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <algorithm>
#include <cmath>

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

class ViewerTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = test::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    loaded_ = demo();
    ViewerOptions o;
    o.offscreen = true;
    o.size = {800, 500};
    o.scene.view = ViewPreset::top;
    o.screenshot_dir = dir_;
    o.screenshot_stem = "demo";
    viewer_.emplace(loaded_.scene, o);
    viewer_->render();
  }
  void TearDown() override
  {
    viewer_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::size_t index_of(const std::string& name) const
  {
    for (std::size_t i = 0; i < loaded_.scene.targets.size(); ++i)
    {
      if (loaded_.scene.targets[i].name == name)
      {
        return i;
      }
    }
    return loaded_.scene.targets.size();
  }
  void click_target(std::size_t i)
  {
    const auto p = viewer_->display_position(i);
    ASSERT_TRUE(p.has_value());
    viewer_->click(static_cast<int>(std::lround((*p)[0])), static_cast<int>(std::lround((*p)[1])));
  }

  std::filesystem::path dir_;
  ops::LoadedScene loaded_;
  std::optional<Viewer> viewer_;
};

TEST_F(ViewerTest, AClickAtATargetSelectsItAndShowsItsBalloon)
{
  const std::size_t t05 = index_of("T05");
  click_target(t05);
  ASSERT_EQ(viewer_->selection(), std::vector<std::size_t>{t05});
  const std::string balloon = viewer_->balloon_text();
  const Geodetic g = loaded_.scene.targets[t05].position;
  EXPECT_NE(balloon.find("T05"), std::string::npos) << balloon;
  EXPECT_NE(balloon.find(fmt::format("lat {:.8f}°", g.lat)), std::string::npos) << balloon;
  EXPECT_NE(balloon.find("MGRS 52T"), std::string::npos) << balloon;
  EXPECT_NE(balloon.find("UTM 52N"), std::string::npos) << balloon;
  EXPECT_NE(balloon.find("(the session's zone)"), std::string::npos) << balloon;
  EXPECT_NE(balloon.find(fmt::format("H {:.3f} m above the geoid EGM96", g.h - Geoid::egm96().separation(g.lat, g.lon))),
    std::string::npos)
    << balloon;
  EXPECT_NE(balloon.find("ENU "), std::string::npos) << balloon;
  EXPECT_NE(balloon.find("CE90 "), std::string::npos) << balloon;
  EXPECT_NE(balloon.find("LE90 "), std::string::npos) << balloon;
  EXPECT_EQ(viewer_->status_text(), "selected T05");
}

TEST_F(ViewerTest, TwoClicksMeasureWithTheNumbersOfInverse)
{
  const std::size_t a = index_of("T02");
  const std::size_t b = index_of("T06");
  click_target(a);
  click_target(b);
  ASSERT_EQ(viewer_->selection(), (std::vector<std::size_t>{a, b}));
  const auto m = viewer_->measurement();
  ASSERT_TRUE(m.has_value());
  const Inverse expected = inverse(loaded_.scene.targets[a].position, loaded_.scene.targets[b].position);
  EXPECT_EQ(m->inverse.slant_range, expected.slant_range);
  EXPECT_EQ(m->inverse.horizontal_range, expected.horizontal_range);
  EXPECT_EQ(m->inverse.height_difference, expected.height_difference);
  EXPECT_EQ(m->inverse.azimuth, expected.azimuth);
  EXPECT_EQ(m->inverse.elevation, expected.elevation);
  const std::string text = viewer_->measurement_text();
  // The same digits as `tnav inverse`'s table (metres to 6 decimals, degrees to 10).
  EXPECT_NE(text.find(fmt::format("{:.6f} m", expected.slant_range)), std::string::npos) << text;
  EXPECT_NE(text.find(fmt::format("{:.6f} m", expected.horizontal_range)), std::string::npos) << text;
  EXPECT_NE(text.find(fmt::format("{:.6f} m", expected.height_difference)), std::string::npos) << text;
  EXPECT_NE(text.find(fmt::format("{:.10f} deg", expected.azimuth)), std::string::npos) << text;
  EXPECT_NE(text.find(fmt::format("{:.10f} deg", expected.elevation)), std::string::npos) << text;
  ASSERT_TRUE(m->sigma.has_value());
  EXPECT_GT(m->sigma->slant_range, 0);
  EXPECT_NE(text.find("± "), std::string::npos) << text;
  EXPECT_NE(text.find("T02 -> T06"), std::string::npos) << text;
}

TEST_F(ViewerTest, AClickOnTheGroundClearsTheSelection)
{
  click_target(index_of("T03"));
  ASSERT_EQ(viewer_->selection().size(), 1u);
  viewer_->click(5, 5);
  EXPECT_TRUE(viewer_->selection().empty());
  EXPECT_TRUE(viewer_->balloon_text().empty());
}

TEST_F(ViewerTest, ADragOrbitsAndDoesNotSelect)
{
  const std::size_t t01 = index_of("T01");
  const auto before = viewer_->display_position(t01);
  ASSERT_TRUE(before.has_value());
  const auto p = viewer_->display_position(index_of("T04"));
  ASSERT_TRUE(p.has_value());
  // Starting on a target and moving 120 px: the camera turns, nothing is picked.
  const int x = static_cast<int>(std::lround((*p)[0]));
  const int y = static_cast<int>(std::lround((*p)[1]));
  viewer_->drag(x, y, x + 120, y + 40);
  const auto after = viewer_->display_position(t01);
  ASSERT_TRUE(after.has_value());
  EXPECT_GT(std::hypot((*after)[0] - (*before)[0], (*after)[1] - (*before)[1]), 5.0);
  EXPECT_TRUE(viewer_->selection().empty());
}

TEST_F(ViewerTest, EveryDocumentedKeyChangesWhatItSays)
{
  struct Case
  {
    const char* key;
    std::function<bool(const Viewer&)> changed;
    const char* status;
  };
  const SceneOptions before = viewer_->scene_options();
  const std::vector<Case> cases = {
    {"1", [](const Viewer& v) { return v.scene_options().view == ViewPreset::top; }, "view top"},
    {"2", [](const Viewer& v) { return v.scene_options().view == ViewPreset::iso; }, "view iso"},
    {"3", [](const Viewer& v) { return v.scene_options().view == ViewPreset::side; }, "view side"},
    {"4", [](const Viewer& v) { return v.scene_options().view == ViewPreset::observer; }, "view observer"},
    {"r", [](const Viewer& v) { return v.scene_options().view == ViewPreset::observer; }, "view observer"},
    {"f", [](const Viewer& v) { return v.selection().empty(); }, "f: select a target first (or point at one)"},
    {"m", [](const Viewer& v) { return !v.measurement(); }, "m: select a target first"},
    {"l", [&](const Viewer& v) { return v.scene_options().labels != before.labels; }, "labels off"},
    {"e", [&](const Viewer& v) { return v.scene_options().ellipsoids != before.ellipsoids; }, "ellipsoids on"},
    {"o", [&](const Viewer& v) { return v.scene_options().lines_of_sight != before.lines_of_sight; },
      "lines of sight off"},
    {"g", [&](const Viewer& v) { return v.scene_options().grid != before.grid; }, "grid off"},
    {"c", [&](const Viewer& v) { return v.scene_options().raw != before.raw; }, "showing raw positions"},
    {"k", [&](const Viewer& v) { return v.scene_options().legend != before.legend; }, "legend off"},
    {"i", [&](const Viewer& v) { return v.scene_options().info != before.info; }, "info off"},
    {"h", [](const Viewer& v) { return !v.help_text().empty(); }, "help on"},
  };
  for (const Case& c : cases)
  {
    viewer_->press_key(c.key);
    EXPECT_TRUE(c.changed(*viewer_)) << "key " << c.key;
    EXPECT_EQ(viewer_->status_text(), c.status) << "key " << c.key;
  }
  // Every key the help lists was exercised here or below ([ ], x, Esc; q ends the loop).
  const std::string help = viewer_->help_text();
  for (const char* k : {"1 2 3 4", "r ", "f ", "m ", "l ", "e ", "o ", "g ", "c ", "k ", "i ", "[ ]", "x ", "Esc", "h ", "q "})
  {
    EXPECT_NE(help.find(k), std::string::npos) << k;
  }
  viewer_->press_key("h");
  EXPECT_TRUE(viewer_->help_text().empty());
  // A key that is not ours changes nothing (VTK's own 'w' wireframe, 's' surface are off).
  const std::string status = viewer_->status_text();
  viewer_->press_key("w");
  EXPECT_EQ(viewer_->status_text(), status);
}

TEST_F(ViewerTest, TheBracketKeysPlayTheTrack)
{
  // The demo's vehicle has 8 fixes, from 10:01:34 every 10 s.
  viewer_->press_key("bracketright");
  EXPECT_EQ(viewer_->status_text(), "track time 2026-12-14T10:01:34.000Z (1 of 8)");
  viewer_->press_key("bracketright");
  EXPECT_EQ(viewer_->status_text(), "track time 2026-12-14T10:01:44.000Z (2 of 8)");
  viewer_->press_key("bracketleft");
  EXPECT_EQ(viewer_->status_text(), "track time 2026-12-14T10:01:34.000Z (1 of 8)");
  viewer_->press_key("bracketleft");
  EXPECT_EQ(viewer_->status_text(), "tracks: whole");
  viewer_->press_key("bracketleft"); // from the whole tracks backwards: the last fix
  EXPECT_EQ(viewer_->status_text(), "track time 2026-12-14T10:02:44.000Z (8 of 8)");
}

TEST_F(ViewerTest, APlayedTrackLooksRight)
{
  for (int i = 0; i < 4; ++i)
  {
    viewer_->press_key("bracketright");
  }
  viewer_->press_key("x");
  const std::string failure = test::compare_to_baseline(viewer_->last_screenshot(), "viewer_track_800.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

TEST_F(ViewerTest, EscapeClearsTheSelection)
{
  click_target(index_of("T01"));
  click_target(index_of("T02"));
  ASSERT_TRUE(viewer_->measurement().has_value());
  viewer_->press_key("Escape");
  EXPECT_TRUE(viewer_->selection().empty());
  EXPECT_FALSE(viewer_->measurement().has_value());
  EXPECT_TRUE(viewer_->measurement_text().empty());
  EXPECT_EQ(viewer_->status_text(), "selection cleared");
}

TEST_F(ViewerTest, TheScreenshotKeyWritesAPngBesideTheSource)
{
  viewer_->press_key("x");
  EXPECT_EQ(viewer_->last_screenshot(), dir_ / "demo-1.png");
  ASSERT_TRUE(std::filesystem::exists(dir_ / "demo-1.png"));
  EXPECT_GT(std::filesystem::file_size(dir_ / "demo-1.png"), 10000u);
  viewer_->press_key("x");
  EXPECT_EQ(viewer_->last_screenshot(), dir_ / "demo-2.png");
  EXPECT_EQ(viewer_->status_text(), fmt::format("screenshot: {}", (dir_ / "demo-2.png").string()));
}

TEST_F(ViewerTest, SelectionAndMeasurementLookRight)
{
  click_target(index_of("T02"));
  click_target(index_of("T06"));
  viewer_->render();
  viewer_->press_key("x");
  const std::string failure = test::compare_to_baseline(viewer_->last_screenshot(), "viewer_measure_800.png");
  EXPECT_TRUE(failure.empty()) << failure;
}

} // namespace

// tnav survey's live window: a new scene replaces the old one; the camera stays while every
// target is in the window and goes back to the view preset when one is not.
TEST_F(ViewerTest, SetSceneShowsTheNewSceneAndKeepsTheCameraWhileAllIsInView)
{
  const auto before = viewer_->display_position(0);
  ASSERT_TRUE(before.has_value());
  SceneData more = loaded_.scene;
  more.targets.push_back(more.targets.front());
  more.targets.back().name = "copy";
  viewer_->set_scene(more);
  EXPECT_EQ(viewer_->scene().targets.size(), loaded_.scene.targets.size() + 1);
  EXPECT_TRUE(viewer_->selection().empty());
  const auto after = viewer_->display_position(0);
  ASSERT_TRUE(after.has_value());
  EXPECT_NEAR((*after)[0], (*before)[0], 1e-6);
  EXPECT_NEAR((*after)[1], (*before)[1], 1e-6);

  // A target 20 km away is out of the old view: the camera reframes to show it.
  SceneData far = more;
  far.targets.back().position = LocalFrame(far.frame_origin()).geodetic(Vector3(20000, 0, 0));
  viewer_->set_scene(far);
  const std::size_t last = far.targets.size() - 1;
  const auto shown = viewer_->display_position(last);
  ASSERT_TRUE(shown.has_value());
  EXPECT_GE((*shown)[0], 0);
  EXPECT_LE((*shown)[0], 800);
  EXPECT_GE((*shown)[1], 0);
  EXPECT_LE((*shown)[1], 500);

  viewer_->save_screenshot(dir_ / "live.png");
  EXPECT_TRUE(std::filesystem::exists(dir_ / "live.png"));
  EXPECT_EQ(viewer_->last_screenshot(), dir_ / "live.png");
}

TEST_F(ViewerTest, FlyToCentresTheSelectedTargetAndTheWheelZoomsAtTheCursor)
{
  const std::size_t t05 = index_of("T05");
  click_target(t05);
  viewer_->press_key("f");
  EXPECT_EQ(viewer_->status_text(), "centred on T05");
  const auto c = viewer_->display_position(t05);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR((*c)[0], 400, 1.0);
  EXPECT_NEAR((*c)[1], 250, 1.0);
  // The cursor on another target, four notches in: that target stays under the cursor.
  const std::size_t t01 = index_of("T01");
  const auto p = viewer_->display_position(t01);
  ASSERT_TRUE(p.has_value());
  const int x = static_cast<int>(std::lround((*p)[0]));
  const int y = static_cast<int>(std::lround((*p)[1]));
  viewer_->wheel(x, y, 4);
  viewer_->render();
  const auto q = viewer_->display_position(t01);
  ASSERT_TRUE(q.has_value());
  EXPECT_LE(std::hypot((*q)[0] - x, (*q)[1] - y), 2.0);
  const auto c2 = viewer_->display_position(t05);
  ASSERT_TRUE(c2.has_value());
  EXPECT_GT(std::hypot((*c2)[0] - (*q)[0], (*c2)[1] - (*q)[1]), 1.5 * std::hypot((*c)[0] - (*p)[0], (*c)[1] - (*p)[1]))
    << "four notches of 1.25 spread the targets apart";
}

// Seen from the observer, the grid's labels stay on the ground: every one drawn is below the
// horizon (where a horizontal line of sight 10 000 km ahead is drawn) and none comes from a
// point behind the camera.
TEST_F(ViewerTest, GridLabelsFromTheObserverStayOnTheGround)
{
  viewer_->press_key("4");
  viewer_->render();
  const CameraPose pose = viewer_->camera_pose();
  EXPECT_NEAR(pose.right[2], 0, 1e-9);
  const std::array<double, 3> ahead{-pose.right[1] * 1e7, pose.right[0] * 1e7, 0};
  const auto horizon = viewer_->display_of(ahead);
  ASSERT_TRUE(horizon.has_value());
  const auto labels = viewer_->drawn_grid_labels();
  EXPECT_GE(labels.size(), 3U);
  for (const auto& [text, box] : labels)
  {
    EXPECT_LE(box.y1, (*horizon)[1]) << text << " in the sky";
    EXPECT_GE(box.x1, 0) << text;
    EXPECT_LE(box.x0, 800) << text;
  }
  // Declutter: no two grid labels overlap.
  for (std::size_t i = 0; i < labels.size(); ++i)
  {
    for (std::size_t j = i + 1; j < labels.size(); ++j)
    {
      EXPECT_FALSE(labels[i].second.overlaps(labels[j].second)) << labels[i].first << " / " << labels[j].first;
    }
  }
}

// A survey window after undos: the scene shrinks to its reference points while the camera stays.
// Their cubes are sized in pixels, so they stay visible together with their labels.
TEST_F(ViewerTest, ReferenceCubesAndTheirLabelsShowTogetherAtAnyScale)
{
  SceneData refs = loaded_.scene;
  refs.origin = loaded_.scene.frame_origin();
  refs.targets.clear();
  refs.observers.clear();
  refs.tracks.clear();
  ASSERT_GE(refs.references.size(), 2U);
  viewer_->set_scene(refs);
  const auto png = dir_ / "refs.png";
  viewer_->save_screenshot(png);
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(png.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  std::vector<std::string> names;
  for (const auto& [text, box] : viewer_->drawn_labels())
  {
    names.push_back(text);
  }
  const LocalFrame frame(refs.frame_origin());
  for (const ScenePoint& r : refs.references)
  {
    const Vector3 e = frame.enu(r.position);
    const auto d = viewer_->display_of({e.x(), e.y(), e.z()});
    ASSERT_TRUE(d.has_value()) << r.name;
    // The cube's yellow (palette: 0.94 0.89 0.26, shaded) at its centre.
    const int x = static_cast<int>(std::lround((*d)[0]));
    const int y = static_cast<int>(std::lround((*d)[1]));
    const double red = image->GetScalarComponentAsDouble(x, y, 0, 0);
    const double green = image->GetScalarComponentAsDouble(x, y, 0, 1);
    const double blue = image->GetScalarComponentAsDouble(x, y, 0, 2);
    EXPECT_GT(red, 100) << r.name;
    EXPECT_GT(green, 90) << r.name;
    EXPECT_LT(blue, 0.6 * red) << r.name;
    EXPECT_NE(std::find(names.begin(), names.end(), r.name), names.end()) << r.name << " has no label";
  }
}

} // namespace tnav::viz
