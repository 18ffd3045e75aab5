// A scene of several sessions (ops load_scenes / merge_scenes) and the viewer on it: one frame at the
// first session's origin, every position kept, each target's station its own session's, repeated
// names labelled with their session, and picking, the balloon and measuring across two sessions.

#include "image_compare.hpp"

#include <tnav/ops/scene_source.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/viz/viewer.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

namespace tnav::viz
{
namespace
{

class SessionsTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = test::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    demo_ = (std::filesystem::path(TNAV_VIZ_DATA_DIR) / "demo_session.csv").string();
    second_ = (dir_ / "second.csv").string();
    std::ofstream(second_) << "time,kind,name,lat,lon,h,heading,pitch,roll,range\n"
                              "2026-12-14T11:00:00.000Z,target,T01,45.003,126.004,210,300,1.0,0,500\n"
                              "2026-12-14T11:00:10.000Z,target,S1,45.003,126.004,210,200,-1.0,0,400\n";
    common_.model = SensorModel::paper();
    alone_ = {load_one(demo_), load_one(second_)};
    loaded_ = ops::load_scenes({demo_, second_}, {}, common_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  ops::LoadedScene load_one(const std::string& source) const
  {
    ops::SceneRequest r = common_;
    r.source = source;
    return ops::load_scene(r);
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

  std::filesystem::path dir_;
  std::string demo_;
  std::string second_;
  ops::SceneRequest common_;
  std::vector<ops::LoadedScene> alone_;
  ops::LoadedScene loaded_;
};

TEST_F(SessionsTest, OneFrameEveryPositionKeptEachStationItsSessions)
{
  const SceneData& s = loaded_.scene;
  ASSERT_EQ(s.sessions.size(), 2u);
  EXPECT_EQ(s.sessions[0].name, "demo_session");
  EXPECT_EQ(s.sessions[1].name, "second");
  EXPECT_EQ(s.sessions[1].file, "second.csv");
  const Geodetic o = s.frame_origin();
  const Geodetic first = alone_[0].scene.frame_origin();
  EXPECT_EQ(o.lat, first.lat);
  EXPECT_EQ(o.lon, first.lon);
  EXPECT_EQ(o.h, first.h);
  ASSERT_EQ(s.targets.size(), alone_[0].scene.targets.size() + alone_[1].scene.targets.size());
  ASSERT_EQ(s.observers.size(), alone_[0].scene.observers.size() + alone_[1].scene.observers.size());
  std::size_t i = 0;
  for (std::size_t k = 0; k < 2; ++k)
  {
    const SceneData& own = alone_[k].scene;
    for (const SceneTarget& t : own.targets)
    {
      const SceneTarget& m = s.targets[i++];
      EXPECT_EQ(m.session, k);
      EXPECT_EQ(m.position.lat, t.position.lat);
      EXPECT_EQ(m.position.lon, t.position.lon);
      EXPECT_EQ(m.position.h, t.position.h);
      ASSERT_LT(m.station, s.observers.size());
      EXPECT_EQ(s.observers[m.station].session, k);
      EXPECT_EQ(s.observers[m.station].position.lat, own.observers[t.station].position.lat);
      EXPECT_EQ(s.observers[m.station].position.lon, own.observers[t.station].position.lon);
    }
  }
  // The second session's observer in the first's frame: its ENU through geodetic coordinates
  // (core LocalFrame): 0.004 deg of longitude at 45 N (prime vertical radius 6388838.3 m) is
  // 315.3 m east, 0.003 deg of latitude (meridian radius 6367385 m) 333.4 m north.
  const Vector3 enu = LocalFrame(o).enu(s.observers.back().position);
  constexpr double deg = std::numbers::pi / 180;
  EXPECT_NEAR(enu.x(), 0.004 * deg * 6388838.3 * std::cos(45.0015 * deg), 1.0);
  EXPECT_NEAR(enu.y(), 0.003 * deg * 6367385.0, 1.0);
  // T01 is in both: labelled with its session in each; S1 only in the second.
  EXPECT_LT(index_of("T01 (demo_session)"), s.targets.size());
  EXPECT_LT(index_of("T01 (second)"), s.targets.size());
  EXPECT_EQ(index_of("T01"), s.targets.size());
  EXPECT_LT(index_of("S1"), s.targets.size());
}

TEST_F(SessionsTest, MeasuringAcrossSessionsTakesTheirErrorsAsIndependent)
{
  ViewerOptions o;
  o.offscreen = true;
  o.size = {800, 500};
  o.scene.view = ViewPreset::top;
  o.difference_covariance = [this](std::size_t a, std::size_t b) { return loaded_.difference(a, b); };
  Viewer viewer(loaded_.scene, o);
  viewer.render();
  const std::size_t a = index_of("T02");
  const std::size_t b = index_of("S1");
  ASSERT_LT(a, loaded_.scene.targets.size());
  ASSERT_LT(b, loaded_.scene.targets.size());
  for (const std::size_t i : {a, b})
  {
    const auto p = viewer.display_position(i);
    ASSERT_TRUE(p.has_value());
    viewer.click(static_cast<int>(std::lround((*p)[0])), static_cast<int>(std::lround((*p)[1])));
  }
  ASSERT_EQ(viewer.selection(), (std::vector<std::size_t>{a, b}));
  EXPECT_NE(viewer.balloon_text().find("session second (second.csv)"), std::string::npos) << viewer.balloon_text();
  const auto m = viewer.measurement();
  ASSERT_TRUE(m.has_value());
  const Geodetic& pa = loaded_.scene.targets[a].position;
  const Geodetic& pb = loaded_.scene.targets[b].position;
  const Inverse truth = inverse(pa, pb);
  EXPECT_NEAR(m->inverse.slant_range, truth.slant_range, 1e-9);
  EXPECT_NEAR(m->inverse.azimuth, truth.azimuth, 1e-9);
  // Two sessions share no error: the difference's covariance is the sum of the two (ECEF, turned
  // into a's ENU), though both CSVs' shots are numbered set-up 0.
  const LocalFrame at(pa);
  const Matrix3 sum = at.rotation().transpose() *
                      (loaded_.target_errors[a].covariance_ecef + loaded_.target_errors[b].covariance_ecef) *
                      at.rotation();
  const InverseUncertainty sigma = inverse_uncertainty(at.enu(pb), sum);
  ASSERT_TRUE(m->sigma.has_value());
  EXPECT_NEAR(m->sigma->slant_range, sigma.slant_range, 1e-9);
  EXPECT_NEAR(m->sigma->horizontal_range, sigma.horizontal_range, 1e-9);
  // Within one session the shared set-up still cancels: less than the sum for two demo targets.
  const std::size_t c = index_of("T03");
  ASSERT_LT(c, loaded_.scene.targets.size());
  const Covariance3 within = *loaded_.difference(a, c);
  const Matrix3 independent = at.rotation().transpose() *
                              (loaded_.target_errors[a].covariance_ecef + loaded_.target_errors[c].covariance_ecef) *
                              at.rotation();
  EXPECT_LT(within.trace(), independent.trace() - 1e-6);
}

} // namespace
} // namespace tnav::viz
