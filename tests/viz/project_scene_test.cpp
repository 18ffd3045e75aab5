// The scene of a project file (app/ops/src/scene_source.cpp): what it takes from the storage library's
// rows, against what was imported. No rendering here (cli_snapshot_project.cmake renders).

#include "image_compare.hpp"

#include <tnav/ops/scene_source.hpp>
#include <tnav/core/calibration.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/simulation/simulation.hpp>
#include <tnav/storage/project.hpp>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>

#include <array>
#include <set>

namespace tnav::ops
{
namespace
{

class ProjectScene : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = viz::test::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    file_ = dir_ / "survey.gpkg";
    survey_ = simulate_survey({});
    storage::Project p = storage::Project::create(file_);
    storage::ImportOptions options;
    options.session = "morning";
    options.source = "simulated";
    (void)p.import(survey_.sightings, survey_.references, options);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  [[nodiscard]] LoadedScene load(const std::string& session = {}, bool raw = false, bool model = true) const
  {
    SceneRequest request;
    request.source = file_.string();
    request.session = session;
    request.raw = raw;
    if (model)
    {
      request.model = SensorModel::paper();
    }
    return load_scene(request);
  }

  std::filesystem::path dir_;
  std::filesystem::path file_;
  SimulatedSurvey survey_;
};

TEST_F(ProjectScene, HoldsTheSessionAsImported)
{
  const LoadedScene loaded = load();
  const viz::SceneData& s = loaded.scene;
  std::set<std::string> names;
  std::size_t shots_of_moving = 0;
  for (const Sighting& x : survey_.sightings)
  {
    if (x.kind == SightingKind::target)
    {
      names.insert(x.name);
    }
  }
  EXPECT_EQ(s.session, "morning");
  EXPECT_EQ(s.calibration, "uncalibrated");
  ASSERT_EQ(s.targets.size(), names.size());
  EXPECT_EQ(loaded.target_errors.size(), s.targets.size());
  EXPECT_EQ(s.references.size(), survey_.references.size());
  ASSERT_FALSE(s.observers.empty());
  const storage::Project p = storage::Project::open(file_, storage::OpenMode::read_only);
  const storage::SessionInfo info = p.session("morning");
  ASSERT_TRUE(s.origin.has_value());
  EXPECT_EQ(s.origin->lat, info.origin.lat);
  EXPECT_EQ(s.origin->lon, info.origin.lon);
  // The moving target is the one track; it has a point per shot, in time order.
  ASSERT_EQ(s.tracks.size(), 1u);
  for (const Sighting& x : survey_.sightings)
  {
    shots_of_moving += x.kind == SightingKind::target && x.name == s.tracks[0].name ? 1 : 0;
  }
  EXPECT_GT(shots_of_moving, 10u);
  EXPECT_EQ(s.tracks[0].points.size(), shots_of_moving);
  for (std::size_t i = 1; i < s.tracks[0].points.size(); ++i)
  {
    EXPECT_LT(s.tracks[0].points[i - 1].time, s.tracks[0].points[i].time);
  }
  // A target shot once: its covariance recomputed from the observation the way the import
  // computed its CE90. Every target at its estimate, as `tnav targets` lists it.
  const std::vector<storage::TargetRow> rows = p.targets("morning");
  const std::vector<storage::NamedTarget> named = storage::name_targets(rows);
  ASSERT_EQ(named.size(), s.targets.size());
  for (std::size_t k = 0; k < named.size(); ++k)
  {
    EXPECT_EQ(s.targets[k].name, named[k].name);
    EXPECT_EQ(s.targets[k].position.lat, named[k].estimate.fix.geodetic.lat) << named[k].name;
    EXPECT_EQ(s.targets[k].position.lon, named[k].estimate.fix.geodetic.lon) << named[k].name;
  }
  for (const viz::SceneTarget& t : s.targets)
  {
    EXPECT_EQ(t.state, viz::TargetState::raw);
    EXPECT_FALSE(t.raw_position.has_value());
    EXPECT_LT(t.station, s.observers.size()) << t.name << " has no line of sight";
    ASSERT_TRUE(t.covariance_enu.has_value());
    const storage::TargetRow* last = nullptr;
    for (const storage::TargetRow& r : rows)
    {
      last = r.name == t.name ? &r : last;
    }
    ASSERT_NE(last, nullptr);
    if (std::count_if(rows.begin(), rows.end(), [&](const storage::TargetRow& r) { return r.name == t.name; }) > 1)
    {
      continue;
    }
    EXPECT_EQ(t.position.lat, last->position.lat);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> h(t.covariance_enu->topLeftCorner<2, 2>());
    const std::array<double, 2> lh{h.eigenvalues()[0], h.eigenvalues()[1]};
    ASSERT_TRUE(last->ce90.has_value());
    EXPECT_NEAR(radius_holding(lh, 0.9), *last->ce90, 1e-9) << t.name;
  }
  EXPECT_FALSE(load({}, false, false).scene.targets.front().covariance_enu.has_value());
}

TEST_F(ProjectScene, CalibratedTargetsKeepTheirRawPositionAndRawTracksDiffer)
{
  {
    storage::Project p = storage::Project::open(file_);
    (void)p.store_calibration("morning", "paper", survey_.true_errors, 0.1, "{}");
  }
  const viz::SceneData calibrated = load().scene;
  EXPECT_NE(calibrated.calibration.find("paper: heading"), std::string::npos) << calibrated.calibration;
  for (const viz::SceneTarget& t : calibrated.targets)
  {
    EXPECT_EQ(t.state, viz::TargetState::calibrated);
    ASSERT_TRUE(t.raw_position.has_value());
    EXPECT_NE(t.raw_position->lat, t.position.lat);
  }
  const viz::SceneData raw = load("morning", true).scene;
  ASSERT_EQ(raw.tracks.size(), 1u);
  ASSERT_EQ(calibrated.tracks.size(), 1u);
  // A 0.2 deg heading bias moves a target hundreds of metres away by about a metre.
  const LocalFrame f(*raw.origin);
  const double moved
    = (f.enu(raw.tracks[0].points[0].position) - f.enu(calibrated.tracks[0].points[0].position)).norm();
  EXPECT_GT(moved, 0.1);
}

TEST_F(ProjectScene, SessionErrors)
{
  EXPECT_THROW((void)load("evening"), storage::StorageError);
  {
    storage::Project p = storage::Project::open(file_);
    storage::ImportOptions options;
    options.session = "afternoon";
    options.allow_duplicates = true;
    (void)p.import(survey_.sightings, {}, options);
  }
  try
  {
    (void)load();
    FAIL() << "several sessions and no --session: expected a UsageError";
  }
  catch (const UsageError& e)
  {
    EXPECT_NE(std::string(e.what()).find("'morning', 'afternoon'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(load("afternoon").scene.session, "afternoon");
  SceneRequest with_references;
  with_references.source = file_.string();
  with_references.session = "morning";
  with_references.references = "ref.csv";
  EXPECT_THROW((void)load_scene(with_references), UsageError);
}

} // namespace
} // namespace tnav::ops
