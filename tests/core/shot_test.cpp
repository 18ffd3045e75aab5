// The one derivation of a shot (shot.hpp): which observation and model hold for it, and the
// covariance of a difference of two shots against an independent construction (the joint error
// vector of the two shots and the map of it onto each target).

#include <tnav/core/calibration.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/shot.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace
{

using tnav::Observation;
using tnav::SensorModel;
using tnav::Vector3;

SensorModel imported()
{
  SensorModel m = SensorModel::paper();
  m.east.sigma = 0.05;
  m.north.sigma = 0.05;
  m.up.sigma = 0.1;
  m.heading.sigma = 0.03;
  m.pitch.sigma = 0.02;
  m.range.constant.sigma = 0.01;
  return m;
}

tnav::SessionModels calibrated_session()
{
  tnav::SessionModels s;
  s.imported = imported();
  tnav::Calibration c;
  c.heading_bias = 0.2;
  c.pitch_bias = 0.1;
  c.range_scale = 1.0015;
  c.observer_offset_enu = Vector3(0.1, -0.2, 0);
  s.calibration = c;
  SensorModel after = imported();
  after.heading.bias = 0.004;
  after.pitch.bias = 0.003;
  after.range.proportional.bias = 0.0001;
  s.calibrated = after;
  return s;
}

const Observation kShot{10, {45, 126, 200}, {30, 2, 0}, 1000};

TEST(Derivation, AnUncalibratedSessionKeepsTheRawShotAndItsModel)
{
  tnav::SessionModels s;
  s.imported = imported();
  EXPECT_FALSE(tnav::shot_is_calibrated(s, false));
  const tnav::DerivedShot d = tnav::derive_shot(kShot, {}, s, tnav::shot_is_calibrated(s, false), 0);
  EXPECT_EQ(d.corrected.attitude.heading, 30);
  EXPECT_EQ(d.corrected.range, 1000);
  EXPECT_EQ(d.model.heading.bias, imported().heading.bias);
  EXPECT_EQ(d.model.heading.sigma, imported().heading.sigma);
}

TEST(Derivation, ACalibratedShotIsCorrectedAndUnderTheCalibratedModel)
{
  const tnav::SessionModels s = calibrated_session();
  ASSERT_TRUE(tnav::shot_is_calibrated(s, false));
  const tnav::DerivedShot d = tnav::derive_shot(kShot, {}, s, true, 0);
  // corrected = measured - bias; range / scale (the calibration's own rule, calibration.hpp).
  EXPECT_NEAR(d.corrected.attitude.heading, 29.8, 1e-12);
  EXPECT_NEAR(d.corrected.attitude.pitch, 1.9, 1e-12);
  EXPECT_NEAR(d.corrected.range, 1000 / 1.0015, 1e-9);
  EXPECT_NEAR(tnav::LocalFrame(kShot.observer).enu(d.corrected.observer).x(), 0.1, 1e-6);
  EXPECT_EQ(d.model.heading.bias, 0.004);
  // A raw view of the same session: the raw shot and the imported model.
  EXPECT_FALSE(tnav::shot_is_calibrated(s, true));
  const tnav::DerivedShot raw = tnav::derive_shot(kShot, {}, s, false, 0);
  EXPECT_EQ(raw.corrected.attitude.heading, 30);
  EXPECT_EQ(raw.model.heading.bias, imported().heading.bias);
  // A calibration stored without a model after it: the imported model still holds.
  tnav::SessionModels old = s;
  old.calibrated.reset();
  EXPECT_EQ(tnav::derive_shot(kShot, {}, old, true, 0).model.heading.bias, imported().heading.bias);
}

TEST(Derivation, ASetUpWithItsOwnCalibrationCorrectsItsShotsOnly)
{
  tnav::SessionModels s = calibrated_session();
  tnav::StationCalibration own;
  own.station = 2;
  own.heading_bias = -0.3;
  own.pitch_bias = 0.05;
  own.range_scale = 1.0;
  own.observer_offset_enu = Vector3(0, 0, 0.5);
  own.sigmas = {{"heading_bias_deg", 0.02}, {"pitch_bias_deg", 0.01}};
  s.calibration->stations.push_back(own);
  EXPECT_TRUE(tnav::shot_model_varies(s, true));
  // From station 2: its own values, and its 1-sigmas as the biases of the model.
  const tnav::DerivedShot two = tnav::derive_shot(kShot, {}, s, true, 2);
  EXPECT_NEAR(two.corrected.attitude.heading, 30.3, 1e-12);
  EXPECT_NEAR(two.corrected.attitude.pitch, 1.95, 1e-12);
  EXPECT_EQ(two.corrected.range, 1000);
  EXPECT_NEAR(tnav::LocalFrame(kShot.observer).enu(two.corrected.observer).z(), 0.5, 1e-6);
  EXPECT_NEAR(tnav::LocalFrame(kShot.observer).enu(two.corrected.observer).x(), 0, 1e-6);
  EXPECT_EQ(two.model.heading.bias, 0.02);
  EXPECT_EQ(two.model.pitch.bias, 0.01);
  EXPECT_EQ(two.model.range.proportional.bias, 0.0001); // not estimated there: the session's model
  // From station 1 (and an unknown one): the session's.
  for (const std::int64_t station : {std::int64_t{1}, std::int64_t{0}})
  {
    const tnav::DerivedShot one = tnav::derive_shot(kShot, {}, s, true, station);
    EXPECT_NEAR(one.corrected.attitude.heading, 29.8, 1e-12);
    EXPECT_NEAR(one.corrected.range, 1000 / 1.0015, 1e-9);
    EXPECT_EQ(one.model.heading.bias, 0.004);
  }
  // Raw: nothing applies.
  EXPECT_EQ(tnav::derive_shot(kShot, {}, s, false, 2).corrected.attitude.heading, 30);
}

TEST(Derivation, ReportedSigmasReplaceTheRandomPartsOnly)
{
  const tnav::SessionModels s = calibrated_session();
  tnav::ShotSigma reported;
  reported.east = 0.7;
  reported.heading = 0.05;
  const SensorModel m = tnav::shot_model(s, reported, true, kShot.time, 0);
  EXPECT_EQ(m.east.sigma, 0.7);
  EXPECT_EQ(m.north.sigma, 0.05); // not reported: the model's
  EXPECT_EQ(m.heading.sigma, 0.05);
  EXPECT_EQ(m.heading.bias, 0.004); // the calibrated model's bias stays
  // Its figures are those of its covariance, which grows with the reported east sigma.
  const tnav::DerivedShot with = tnav::derive_shot(kShot, reported, s, true, 0);
  const tnav::DerivedShot without = tnav::derive_shot(kShot, {}, s, true, 0);
  EXPECT_GT(tnav::shot_figures(with).ce90, tnav::shot_figures(without).ce90);
  const tnav::TargetFigures f = tnav::shot_figures(with);
  const tnav::TargetFigures g = tnav::target_figures(tnav::target_covariance(with.corrected, with.model));
  EXPECT_EQ(f.ce90, g.ce90);
  EXPECT_EQ(f.le90, g.le90);
  EXPECT_EQ(f.sep50, g.sep50);
}

// The covariance of b - a built independently: the joint error vector of the two shots is
// [systematic of set-up A (7), systematic of set-up B (7), random of a (7), random of b (7)];
// target a's error is J_a (s_A + r_a) and b's J_b (s_A or s_B + r_b), where one fix gives b a's
// random position error instead of its own; each Jacobian in its own observer's ENU frame, taken
// to ECEF and from there to the frame `at`.
tnav::Covariance3 joint(
  const tnav::DerivedShot& a, const tnav::DerivedShot& b, bool same_setup, bool same_fix, const tnav::LocalFrame& at)
{
  using Matrix28 = Eigen::Matrix<double, 28, 28>;
  using Map = Eigen::Matrix<double, 7, 28>;
  Matrix28 sigma = Matrix28::Zero();
  sigma.diagonal().segment<7>(0) = tnav::systematic_variances(a.model);
  sigma.diagonal().segment<7>(7) = tnav::systematic_variances(b.model);
  sigma.diagonal().segment<7>(14) = tnav::random_variances(a.model);
  sigma.diagonal().segment<7>(21) = tnav::random_variances(b.model);
  Map ma = Map::Zero();
  ma.block<7, 7>(0, 0).setIdentity();
  ma.block<7, 7>(0, 14).setIdentity();
  Map mb = Map::Zero();
  mb.block<7, 7>(0, same_setup ? 0 : 7).setIdentity();
  mb.block<7, 7>(0, 21).setIdentity();
  if (same_fix)
  {
    mb.block<3, 3>(0, 21).setZero();
    mb.block<3, 3>(0, 14).setIdentity();
  }
  const Eigen::Matrix<double, 3, 28> d =
    at.rotation().transpose() * (tnav::enu_to_ecef_rotation(b.corrected.observer) * tnav::target_jacobian(b.corrected) * mb -
                                  tnav::enu_to_ecef_rotation(a.corrected.observer) * tnav::target_jacobian(a.corrected) * ma);
  return d * sigma * d.transpose();
}

tnav::Covariance3 difference(const tnav::DerivedShot& a, std::int64_t setup_a, const tnav::DerivedShot& b,
  std::int64_t setup_b, const tnav::LocalFrame& at)
{
  return tnav::difference_covariance(
    tnav::shot_errors(tnav::shot_terms(a, setup_a)), tnav::shot_errors(tnav::shot_terms(b, setup_b)), at);
}

TEST(Difference, AgreesWithTheJointErrorVector)
{
  const tnav::SessionModels s = calibrated_session();
  tnav::ShotSigma reported;
  reported.heading = 0.08;
  reported.north = 0.4;
  const tnav::DerivedShot a = tnav::derive_shot(kShot, {}, s, true, 0);
  Observation other = kShot;
  other.attitude = {110, -3, 0};
  other.range = 420;
  const tnav::DerivedShot b_one_fix = tnav::derive_shot(other, reported, s, true, 0);
  other.observer = tnav::LocalFrame(kShot.observer).geodetic(Vector3(30, -40, 1));
  const tnav::DerivedShot b_elsewhere = tnav::derive_shot(other, reported, s, true, 0);
  const auto check = [](const tnav::Covariance3& got, const tnav::Covariance3& want) {
    EXPECT_LT((got - want).norm(), 1e-12 * (1 + want.norm())) << got << "\nexpected\n" << want;
  };
  const tnav::LocalFrame at(tnav::shot_fix(a).geodetic);
  check(difference(a, 1, b_one_fix, 1, at), joint(a, b_one_fix, true, true, at));
  check(difference(a, 1, b_elsewhere, 1, at), joint(a, b_elsewhere, true, false, at));
  // Two set-ups share nothing, even from one spot.
  check(difference(a, 1, b_one_fix, 2, at), joint(a, b_one_fix, false, false, at));
  EXPECT_TRUE(tnav::same_fix(tnav::shot_terms(a, 1), tnav::shot_terms(b_one_fix, 1)));
  EXPECT_FALSE(tnav::same_fix(tnav::shot_terms(a, 1), tnav::shot_terms(b_one_fix, 2)));
  EXPECT_FALSE(tnav::same_fix(tnav::shot_terms(a, 1), tnav::shot_terms(b_elsewhere, 1)));
}

TEST(Difference, MeasureUncertaintyIsThatOfTheDifference)
{
  const tnav::SessionModels s = calibrated_session();
  const tnav::DerivedShot a = tnav::derive_shot(kShot, {}, s, true, 0);
  Observation other = kShot;
  other.attitude = {80, 1, 0};
  other.range = 700;
  const tnav::DerivedShot b = tnav::derive_shot(other, {}, s, true, 0);
  const tnav::Geodetic pa = tnav::shot_fix(a).geodetic;
  const tnav::Geodetic pb = tnav::shot_fix(b).geodetic;
  const tnav::InverseUncertainty u = tnav::measure_uncertainty(pa, a, 1, pb, b, 1);
  const tnav::InverseUncertainty v =
    tnav::inverse_uncertainty(tnav::LocalFrame(pa).enu(pb), joint(a, b, true, true, tnav::LocalFrame(pa)));
  EXPECT_NEAR(u.slant_range, v.slant_range, 1e-12);
  EXPECT_NEAR(u.horizontal_range, v.horizontal_range, 1e-12);
  EXPECT_NEAR(u.height_difference, v.height_difference, 1e-12);
  EXPECT_NEAR(u.azimuth, v.azimuth, 1e-12);
  EXPECT_NEAR(u.elevation, v.elevation, 1e-12);
}

} // namespace

TEST(Derivation, ATrackedCalibrationHoldsAtTheShotsTime)
{
  tnav::SessionModels s = calibrated_session();
  s.calibration->track = {{0, 0.1, 0.05, 0.01, 0.02}, {100, 0.3, 0.05, 0.03, 0.02}};
  // Halfway between the epochs: the bias and its 1-sigma halfway too.
  const Observation mid{50, {45, 126, 200}, {30, 2, 0}, 1000};
  const tnav::DerivedShot d = tnav::derive_shot(mid, {}, s, true, 0);
  EXPECT_NEAR(d.corrected.attitude.heading, 30 - 0.2, 1e-12);
  EXPECT_NEAR(d.corrected.attitude.pitch, 2 - 0.05, 1e-12);
  EXPECT_NEAR(d.model.heading.bias, 0.02, 1e-12);
  EXPECT_NEAR(d.model.pitch.bias, 0.02, 1e-12);
  EXPECT_TRUE(tnav::shot_model_varies(s, true));
  EXPECT_FALSE(tnav::shot_model_varies(s, false));
  // Outside the epochs: held at the nearest.
  const Observation late{500, {45, 126, 200}, {30, 2, 0}, 1000};
  const tnav::DerivedShot l = tnav::derive_shot(late, {}, s, true, 0);
  EXPECT_NEAR(l.corrected.attitude.heading, 30 - 0.3, 1e-12);
  EXPECT_NEAR(l.model.heading.bias, 0.03, 1e-12);
  // The range scale and offset of the calibration still apply.
  EXPECT_NEAR(l.corrected.range, 1000 / 1.0015, 1e-9);
  // Raw: untouched, under the imported model.
  const tnav::DerivedShot r = tnav::derive_shot(late, {}, s, false, 0);
  EXPECT_EQ(r.corrected.attitude.heading, 30);
  EXPECT_EQ(r.model.heading.bias, imported().heading.bias);
}
