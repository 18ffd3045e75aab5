// One truth for every target, the viewer's doors: the balloon, the measurement and the ellipsoids
// the snapshot draws give the figures `tnav targets` stores and `tnav measure` prints, and those
// are the ones the method gives, worked out here from the raw shots: the stored calibration applied
// (calibration.hpp `apply`), the calibrated model with the device-reported 1-sigmas written in by
// hand, and for a pair the shared systematic parts of the session (the CLI doors are checked
// against an independent numpy propagation by tests/cli/test_consistency.py).

#include "image_compare.hpp"

#include <tnav/ops/measure_report.hpp>
#include <tnav/ops/scene_source.hpp>

#include <tnav/core/calibration.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/simulation/simulation.hpp>
#include <tnav/storage/project.hpp>
#include <tnav/viz/viewer.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <map>

namespace tnav::ops
{
namespace
{

// The model after the calibration, as a calibration would store it.
SensorModel calibrated(const SensorModel& imported)
{
  SensorModel m = imported;
  m.heading.bias = 0.006;
  m.pitch.bias = 0.004;
  m.range.proportional.bias = 0.0002;
  return m;
}

// What the "device" reported for shot i: the position for every third shot, the heading for every
// fifth (nothing for the others).
ShotSigma reported(std::size_t i)
{
  ShotSigma s;
  if (i % 3 == 0)
  {
    s.east = 0.45;
    s.north = 0.35;
    s.up = 0.8;
  }
  if (i % 5 == 0)
  {
    s.heading = 0.07;
  }
  return s;
}

class Consistency : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = viz::test::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    file_ = dir_ / "survey.gpkg";
    survey_ = simulate_survey({});
    storage::Project p = storage::Project::create(file_);
    for (std::size_t i = 0; i < survey_.sightings.size(); ++i)
    {
      reported_.push_back(reported(i));
    }
    storage::ImportOptions field;
    field.session = "field";
    field.source = "simulated";
    field.sensor_model = survey_.model;
    field.reported = reported_;
    (void)p.import(survey_.sightings, survey_.references, field);
    // A second session under another model, which must not leak into the first.
    storage::ImportOptions other;
    other.session = "other";
    other.source = "simulated";
    other.sensor_model = SensorModel::paper();
    (void)p.import(std::span(survey_.sightings).first(20), survey_.references, other);
    calibration_.heading_bias = 0.2;
    calibration_.pitch_bias = 0.1;
    calibration_.range_scale = 1.0015;
    calibration_.observer_offset_enu = Vector3(0.2, 0.2, 0);
    (void)p.store_calibration("field", "full", calibration_, 0.1, "{}", calibrated(survey_.model));
    ASSERT_EQ(p.rename_target("field", "M1", "lorry"), 60);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // The covariance of the latest shot of `name`, from the raw sighting, by hand.
  [[nodiscard]] Covariance3 expected(const std::string& name) const
  {
    const std::string shot_name = name == "lorry" ? "M1" : name;
    std::size_t last = survey_.sightings.size();
    for (std::size_t i = 0; i < survey_.sightings.size(); ++i)
    {
      if (survey_.sightings[i].kind == SightingKind::target && survey_.sightings[i].name == shot_name)
      {
        last = i;
      }
    }
    EXPECT_LT(last, survey_.sightings.size()) << name;
    SensorModel m = calibrated(survey_.model);
    const ShotSigma& r = reported_[last];
    if (std::isfinite(r.east))
    {
      m.east.sigma = r.east;
      m.north.sigma = r.north;
      m.up.sigma = r.up;
    }
    if (std::isfinite(r.heading))
    {
      m.heading.sigma = r.heading;
    }
    return target_covariance(apply(calibration_, survey_.sightings[last].observation), m);
  }

  std::filesystem::path dir_;
  std::filesystem::path file_;
  SimulatedSurvey survey_;
  std::vector<ShotSigma> reported_;
  Calibration calibration_;
};

std::size_t index_of(const viz::SceneData& scene, const std::string& name)
{
  for (std::size_t i = 0; i < scene.targets.size(); ++i)
  {
    if (scene.targets[i].name == name)
    {
      return i;
    }
  }
  ADD_FAILURE() << "no target " << name;
  return 0;
}

TEST_F(Consistency, TheViewerAndTheSnapshotShowTheStoredFigures)
{
  SceneRequest request;
  request.source = file_.string();
  request.session = "field";
  request.model = SensorModel::paper(); // a model asked for on the command line: a project ignores it
  const auto loaded = std::make_shared<LoadedScene>(load_scene(request));
  const storage::Project project = storage::Project::open(file_, storage::OpenMode::read_only);
  const std::vector<storage::TargetRow> rows = project.targets(std::string("field"));
  const LatestTargets latest(rows);
  ASSERT_EQ(loaded->scene.targets.size(), latest.order.size());

  // The ellipsoids the snapshot draws (the scene's covariances) and the stored figures, target by
  // target: a target shot once against its shot's covariance by hand; one shot more often (the
  // moving lorry) against its estimate (storage name_targets, the function the targets layer and
  // `tnav targets` use).
  const std::vector<storage::NamedTarget> named = storage::name_targets(rows);
  const auto wanted = [&](const std::string& name) {
    const auto n = std::find_if(named.begin(), named.end(), [&](const storage::NamedTarget& x) { return x.name == name; });
    EXPECT_NE(n, named.end()) << name;
    return n == named.end() || n->rows.size() == 1 ? expected(name) : n->estimate.covariance;
  };
  for (const viz::SceneTarget& t : loaded->scene.targets)
  {
    ASSERT_TRUE(t.covariance_enu.has_value()) << t.name;
    const Covariance3 want = wanted(t.name);
    EXPECT_LT((*t.covariance_enu - want).norm(), 1e-12 * want.norm()) << t.name;
    const Accuracy a = accuracy(want);
    const storage::TargetRow& row = latest.find(t.name, file_.string(), "field");
    EXPECT_NEAR(*row.ce90, a.ce90, 1e-9 * a.ce90) << t.name;
    EXPECT_NEAR(*row.le90, a.le90, 1e-9 * a.le90) << t.name;
    EXPECT_NEAR(*row.sep, a.sep50, 1e-9 * a.sep50) << t.name;
    EXPECT_LT((accuracy(*t.covariance_enu).ellipsoid.semi_axes - a.ellipsoid.semi_axes).norm(), 1e-9) << t.name;
  }

  // The viewer: clicks at two targets, as a user would.
  viz::ViewerOptions o;
  o.offscreen = true;
  o.size = {800, 500};
  o.scene.view = viz::ViewPreset::top;
  o.difference_covariance = [loaded](std::size_t a, std::size_t b) { return loaded->difference(a, b); };
  viz::Viewer viewer(loaded->scene, o);
  viewer.render();
  const auto click = [&viewer](std::size_t i) {
    const auto p = viewer.display_position(i);
    ASSERT_TRUE(p.has_value());
    viewer.click(static_cast<int>(std::lround((*p)[0])), static_cast<int>(std::lround((*p)[1])));
  };
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"T01", "T09"}, {"T03", "lorry"}})
  {
    viewer.press_key("Escape");
    const std::size_t a = index_of(loaded->scene, from);
    const std::size_t b = index_of(loaded->scene, to);
    click(a);
    const Accuracy fa = accuracy(wanted(from));
    EXPECT_NE(viewer.balloon_text().find(fmt::format("CE90 {:.2f} m  LE90 {:.2f} m", fa.ce90, fa.le90)),
      std::string::npos)
      << viewer.balloon_text();
    click(b);
    const Accuracy fb = accuracy(wanted(to));
    EXPECT_NE(viewer.balloon_text().find(fmt::format("CE90 {:.2f} m  LE90 {:.2f} m", fb.ce90, fb.le90)),
      std::string::npos)
      << viewer.balloon_text();
    const std::optional<viz::Measurement> measured = viewer.measurement();
    ASSERT_TRUE(measured.has_value());
    ASSERT_TRUE(measured->sigma.has_value());
    // What `tnav measure FILE A B --session field` prints.
    const storage::TargetRow& ra = latest.find(from, file_.string(), "field");
    const storage::TargetRow& rb = latest.find(to, file_.string(), "field");
    const InverseUncertainty want = measure_uncertainty(ra, rb);
    const InverseUncertainty& got = *measured->sigma;
    EXPECT_NEAR(got.slant_range, want.slant_range, 1e-9 * want.slant_range) << from << " " << to;
    EXPECT_NEAR(got.horizontal_range, want.horizontal_range, 1e-9 * want.horizontal_range);
    EXPECT_NEAR(got.height_difference, want.height_difference, 1e-9 * want.height_difference);
    EXPECT_NEAR(got.azimuth, want.azimuth, 1e-9 * want.azimuth);
    EXPECT_NEAR(got.elevation, want.elevation, 1e-9 * want.elevation);
    const std::string text = viewer.measurement_text();
    EXPECT_NE(text.find(fmt::format("± {:.3f} m", want.slant_range)), std::string::npos) << text;
    EXPECT_NE(text.find(fmt::format("± {:.4f} deg", want.azimuth)), std::string::npos) << text;
    // The shared systematic errors cancel in part: the difference is better known than the sum
    // of the two targets' own errors would say.
    const Covariance3 sum = expected(from) + expected(to);
    const InverseUncertainty independent = inverse_uncertainty(LocalFrame(ra.position).enu(rb.position), sum);
    EXPECT_LT(want.azimuth, independent.azimuth) << from << " " << to;
  }
}

} // namespace
} // namespace tnav::ops
