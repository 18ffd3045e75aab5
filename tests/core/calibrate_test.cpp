// The calibration estimators on simulated sightings with known truth.

#include <tnav/core/calibrate.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>

#include <GeographicLib/Math.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace
{

using tnav::Geodetic;
using tnav::ReferenceSighting;
using tnav::Vector3;

const Geodetic kTrueObserver{45, 126, 200};

struct Truth
{
  double heading_bias = 0.2; // deg
  double pitch_bias = 0.1;   // deg
  double scale = 1.0015;
  Vector3 offset = Vector3::Zero(); // true observer = measured + offset
};

// A reference point at `bearing` (deg), horizontal distance `distance` and height above the
// observer `dh`, and the sighting the biased unit would report; `noise` perturbs the known
// reference position by N(0, noise^2) per axis.
ReferenceSighting sight(const Truth& t, double bearing, double distance, double dh, std::mt19937_64* rng = nullptr,
  double noise = 0, std::string name = "R")
{
  const tnav::LocalFrame true_frame(kTrueObserver);
  const Vector3 ref_enu(distance * std::sin(bearing * M_PI / 180), distance * std::cos(bearing * M_PI / 180), dh);
  const Geodetic ref = true_frame.geodetic(ref_enu);
  const tnav::Inverse truth = tnav::inverse(kTrueObserver, ref);
  ReferenceSighting s;
  s.name = std::move(name);
  s.observation.observer = true_frame.geodetic(-t.offset);
  // From the measured observer the unit still sees the true direction (its errors are the biases).
  s.observation.attitude = {truth.azimuth + t.heading_bias, truth.elevation + t.pitch_bias, 0};
  s.observation.range = truth.slant_range * t.scale;
  s.reference = ref;
  if (rng != nullptr)
  {
    std::normal_distribution<double> z(0, noise);
    s.reference = true_frame.geodetic(ref_enu + Vector3(z(*rng), z(*rng), z(*rng)));
    s.reference_sigma = noise;
  }
  return s;
}

std::string error_of(const auto& f)
{
  try
  {
    f();
  }
  catch (const tnav::ParseError& e)
  {
    return e.what();
  }
  return "(no error)";
}

TEST(Calibrate, ExactRecoversOneSightingExactly)
{
  const Truth t;
  const std::vector<ReferenceSighting> s{sight(t, 105, 400, 8)};
  const tnav::CalibrationResult r = tnav::calibrate(s, tnav::CalibrationMethod::exact, {}, tnav::SensorModel::paper());
  EXPECT_NEAR(r.calibration.heading_bias, 0.2, 1e-10);
  EXPECT_NEAR(r.calibration.pitch_bias, 0.1, 1e-10);
  EXPECT_NEAR(r.calibration.range_scale, 1.0015, 1e-12);
  EXPECT_NEAR(r.residual_rms_m, 0, 1e-6);
  EXPECT_EQ(r.degrees_of_freedom, 0);
}

TEST(Calibrate, PaperIsLinearisedAndCloseButNotExact)
{
  const Truth t;
  const std::vector<ReferenceSighting> s{sight(t, 105, 400, 8)};
  const tnav::CalibrationResult paper = tnav::calibrate(s, tnav::CalibrationMethod::paper, {}, tnav::SensorModel::paper());
  // Eq. 38 absorbs nothing of the range error (it is along the line of sight, orthogonal to both
  // columns of C); what remains is the linearisation error, second order in the bias.
  EXPECT_NEAR(paper.calibration.heading_bias, 0.2, 2e-3);
  EXPECT_NEAR(paper.calibration.pitch_bias, 0.1, 2e-3);
  EXPECT_GT(std::abs(paper.calibration.heading_bias - 0.2) + std::abs(paper.calibration.pitch_bias - 0.1), 1e-8);
  EXPECT_EQ(paper.calibration.range_scale, 1.0);
  EXPECT_EQ(paper.parameters, (std::vector<std::string>{"heading_bias_deg", "pitch_bias_deg"}));
}

TEST(Calibrate, FullRecoversScaleAndOffsetFromTwoReferences)
{
  Truth t;
  t.offset = Vector3(0.3, -0.2, 0);
  const std::vector<ReferenceSighting> s{sight(t, -15, 400, 5, nullptr, 0, "R1"), sight(t, 75, 400, 10, nullptr, 0, "R2")};
  tnav::Unknowns u;
  u.scale = true;
  u.offset = true;
  const tnav::CalibrationResult r = tnav::calibrate(s, tnav::CalibrationMethod::full, u, tnav::SensorModel::paper());
  EXPECT_NEAR(r.calibration.heading_bias, 0.2, 1e-8);
  EXPECT_NEAR(r.calibration.pitch_bias, 0.1, 1e-8);
  EXPECT_NEAR(r.calibration.range_scale, 1.0015, 1e-10);
  EXPECT_NEAR(r.calibration.observer_offset_enu.x(), 0.3, 1e-6);
  EXPECT_NEAR(r.calibration.observer_offset_enu.y(), -0.2, 1e-6);
  EXPECT_NEAR(r.residual_rms_m, 0, 1e-5);
  EXPECT_EQ(r.degrees_of_freedom, 1);
  EXPECT_LT(r.iterations, 10);
}

TEST(Calibrate, FullRecoversTheVerticalOffsetFromReferencesAtTwoRanges)
{
  Truth t;
  t.offset = Vector3(0.3, -0.2, 0.4);
  const std::vector<ReferenceSighting> s{
    sight(t, -15, 200, 5), sight(t, 75, 450, 10), sight(t, 170, 800, -20)};
  tnav::Unknowns u;
  u.scale = u.offset = u.offset_up = true;
  const tnav::CalibrationResult r = tnav::calibrate(s, tnav::CalibrationMethod::full, u, tnav::SensorModel::paper());
  EXPECT_NEAR(r.calibration.observer_offset_enu.z(), 0.4, 1e-6);
  EXPECT_NEAR(r.calibration.pitch_bias, 0.1, 1e-8);
}

TEST(Calibrate, RefusesWhatTheGeometryCannotDetermine)
{
  const Truth t;
  tnav::Unknowns offset;
  offset.offset = true;
  const std::vector<ReferenceSighting> one{sight(t, 105, 400, 8), sight(t, 105, 400, 8)};
  EXPECT_NE(error_of([&] { (void)tnav::calibrate(one, tnav::CalibrationMethod::full, offset, {}); })
              .find("cannot estimate offset: the sightings see the reference point(s) in one direction only"),
    std::string::npos);
  tnav::Unknowns up;
  up.offset_up = true;
  const std::vector<ReferenceSighting> same_range{sight(t, 0, 400, 8), sight(t, 90, 410, 8), sight(t, 200, 405, 0)};
  EXPECT_NE(error_of([&] { (void)tnav::calibrate(same_range, tnav::CalibrationMethod::full, up, {}); })
              .find("cannot estimate offset-up: the reference points are all at one range"),
    std::string::npos);
  tnav::Unknowns scale;
  scale.scale = true;
  EXPECT_NE(error_of([&] { (void)tnav::calibrate(one, tnav::CalibrationMethod::paper, scale, {}); })
              .find("the paper method estimates heading and pitch bias only"),
    std::string::npos);
  EXPECT_NE(error_of([] { (void)tnav::calibrate({}, tnav::CalibrationMethod::full, {}, {}); }).find("no reference sightings"),
    std::string::npos);
  EXPECT_NE(error_of([] { (void)tnav::Unknowns::parse("scale,tilt", "--estimate"); })
              .find("--estimate: 'tilt' is not an unknown"),
    std::string::npos);
}

TEST(Calibrate, FlagsABlunder)
{
  const Truth t;
  std::mt19937_64 rng(3);
  std::vector<ReferenceSighting> s;
  for (int i = 0; i < 6; ++i)
  {
    s.push_back(sight(t, 60.0 * i, 300 + 50.0 * i, 5, &rng, 0.05, "R" + std::to_string(i + 1)));
  }
  // R4's known coordinates are wrong by 3 m east (a typing error in the survey file).
  const tnav::LocalFrame f(s[3].reference);
  s[3].reference = f.geodetic(Vector3(3, 0, 0));
  const tnav::CalibrationResult r = tnav::calibrate(s, tnav::CalibrationMethod::full, {}, tnav::SensorModel::paper());
  EXPECT_TRUE(r.residuals[3].blunder) << r.verdict;
  for (std::size_t i = 0; i < s.size(); ++i)
  {
    if (i != 3)
    {
      EXPECT_FALSE(r.residuals[i].blunder) << i << ": " << r.residuals[i].w_max;
    }
  }
  // Data snooping excluded R4 and the estimate from the other five is sound.
  EXPECT_EQ(r.verdict.rfind("ok after excluding blunders: R4 (w = ", 0), 0U) << r.verdict;
  EXPECT_NEAR(r.calibration.heading_bias, t.heading_bias, 0.02);
  EXPECT_LE(r.chi_square, r.chi_square_limit);
  // Without snooping (the exact closed form, averaged) the same blunder drags the heading off.
  const tnav::CalibrationResult exact = tnav::calibrate(s, tnav::CalibrationMethod::exact, {}, tnav::SensorModel::paper());
  EXPECT_GT(std::abs(exact.calibration.heading_bias - t.heading_bias), 0.05);
  EXPECT_TRUE(exact.residuals[3].blunder);
}

TEST(Calibrate, WeightsAndCovarianceMatchTheScatterOfEstimates)
{
  // Over many trials with the noise the model states, the a-posteriori variance factor averages 1
  // and the estimates scatter as the reported covariance says.
  Truth t;
  t.offset = Vector3(0.2, 0.2, 0);
  tnav::SensorModel model;
  model.heading.sigma = 0.01;
  model.pitch.sigma = 0.01;
  model.range.constant.sigma = 0.01;
  tnav::Unknowns u;
  u.scale = u.offset = true;
  std::mt19937_64 rng(17);
  std::normal_distribution<double> z;
  constexpr int kTrials = 2000;
  double sum_factor = 0;
  double sum_sq_heading = 0;
  double sum_sq_east = 0;
  double sigma_heading = 0;
  double sigma_east = 0;
  for (int trial = 0; trial < kTrials; ++trial)
  {
    std::vector<ReferenceSighting> s;
    for (const double bearing : {-20.0, 70.0, 160.0})
    {
      for (int k = 0; k < 3; ++k)
      {
        ReferenceSighting x = sight(t, bearing, 300 + bearing, 5, &rng, 0.05);
        x.observation.attitude.heading += model.heading.sigma * z(rng);
        x.observation.attitude.pitch += model.pitch.sigma * z(rng);
        x.observation.range += model.range.constant.sigma * z(rng);
        s.push_back(x);
      }
    }
    const tnav::CalibrationResult r = tnav::calibrate(s, tnav::CalibrationMethod::full, u, model);
    sum_factor += r.variance_factor;
    sum_sq_heading += std::pow(r.calibration.heading_bias - t.heading_bias, 2);
    sum_sq_east += std::pow(r.calibration.observer_offset_enu.x() - t.offset.x(), 2);
    sigma_heading = r.sigma_of("heading_bias_deg");
    sigma_east = r.sigma_of("offset_east_m");
  }
  EXPECT_NEAR(sum_factor / kTrials, 1.0, 0.1);
  EXPECT_NEAR(std::sqrt(sum_sq_heading / kTrials) / sigma_heading, 1.0, 0.1);
  EXPECT_NEAR(std::sqrt(sum_sq_east / kTrials) / sigma_east, 1.0, 0.1);
}

TEST(TrackBias, FollowsThePapersSinusoid)
{
  // docs/method.md section 8, fig 4 conditions 4-6: dH = 0.2 sin(2 pi t / 50), dp = 0.1 sin(2 pi t / 50),
  // one reference sighting a second at 400 m with a 0.05 m reference error.
  std::mt19937_64 rng(8);
  std::vector<ReferenceSighting> s;
  for (int k = 0; k < 200; ++k)
  {
    Truth t;
    t.heading_bias = 0.2 * std::sin(2 * M_PI * k / 50);
    t.pitch_bias = 0.1 * std::sin(2 * M_PI * k / 50);
    t.scale = 1;
    ReferenceSighting x = sight(t, 105, 400, 8, &rng, 0.05);
    x.observation.time = k;
    s.push_back(x);
  }
  tnav::SensorModel model;
  const auto track = tnav::track_bias(s, model);
  ASSERT_EQ(track.size(), s.size());
  double sum_sq_filter = 0;
  double sum_sq_raw = 0;
  for (std::size_t k = 20; k < track.size(); ++k)
  {
    const double truth = 0.2 * std::sin(2 * M_PI * static_cast<double>(k) / 50);
    sum_sq_filter += std::pow(track[k].heading_bias_deg - truth, 2);
    const tnav::CalibrationResult one =
      tnav::calibrate(std::span(&s[k], 1), tnav::CalibrationMethod::exact, {}, model);
    sum_sq_raw += std::pow(one.calibration.heading_bias - truth, 2);
  }
  const double n = static_cast<double>(track.size() - 20);
  const double rms_filter = std::sqrt(sum_sq_filter / n);
  const double rms_raw = std::sqrt(sum_sq_raw / n);
  EXPECT_LT(rms_filter, 0.01); // deg
  EXPECT_LT(rms_filter, rms_raw);
  // Interpolation between estimates.
  const tnav::Calibration mid = tnav::bias_at(track, 10.5);
  EXPECT_NEAR(mid.heading_bias, 0.5 * (track[10].heading_bias_deg + track[11].heading_bias_deg), 1e-12);
}

} // namespace

namespace
{

TEST(Calibrate, RepeatedSightingsShareTheReferenceError)
{
  // Ten sightings of each of two references whose surveyed coordinates are off by 5 cm: the
  // repeats do not average that error away, and the covariance must say so (it would shrink by
  // sqrt(10) if the sightings were taken as independent).
  const Truth t;
  std::mt19937_64 rng(21);
  std::normal_distribution<double> z;
  tnav::SensorModel model;
  model.heading.sigma = 0.01;
  model.pitch.sigma = 0.01;
  double sum_sq = 0;
  double sigma = 0;
  constexpr int kTrials = 400;
  for (int trial = 0; trial < kTrials; ++trial)
  {
    std::vector<ReferenceSighting> s;
    for (const double bearing : {10.0, 100.0})
    {
      const ReferenceSighting first = sight(t, bearing, 400, 5, &rng, 0.05);
      for (int k = 0; k < 10; ++k)
      {
        ReferenceSighting x = first; // the same (wrong) known coordinates each time
        x.observation.attitude.heading += model.heading.sigma * z(rng);
        x.observation.attitude.pitch += model.pitch.sigma * z(rng);
        s.push_back(x);
      }
    }
    const tnav::CalibrationResult r = tnav::calibrate(s, tnav::CalibrationMethod::full, {}, model);
    sum_sq += std::pow(r.calibration.heading_bias - t.heading_bias, 2);
    sigma = r.sigma_of("heading_bias_deg");
  }
  EXPECT_NEAR(std::sqrt(sum_sq / kTrials) / sigma, 1.0, 0.15);
}

TEST(Calibrate, NoiseFreeModelOnNoisyDataSaysTheModelDoesNotFit)
{
  const Truth t;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> z;
  std::vector<ReferenceSighting> s;
  for (const double bearing : {10.0, 100.0, 200.0})
  {
    for (int k = 0; k < 5; ++k)
    {
      ReferenceSighting x = sight(t, bearing, 400, 5);
      x.observation.attitude.heading += 0.01 * z(rng);
      x.observation.attitude.pitch += 0.01 * z(rng);
      s.push_back(x);
    }
  }
  const tnav::CalibrationResult r = tnav::calibrate(s, tnav::CalibrationMethod::full, {}, tnav::SensorModel::paper());
  EXPECT_EQ(r.verdict.rfind("model does not fit", 0), 0U) << r.verdict;
  EXPECT_NEAR(r.calibration.heading_bias, 0.2, 0.01);
  for (const auto& res : r.residuals)
  {
    EXPECT_FALSE(res.blunder);
  }
}

} // namespace

namespace
{

TEST(Calibrate, TrackNeedsTwoDistinctTimesAndSortsTheSightings)
{
  Truth t;
  t.scale = 1;
  std::vector<ReferenceSighting> s = {sight(t, 105, 400, 8), sight(t, 250, 500, 5)};
  s[0].observation.time = 60;
  s[1].observation.time = 60;
  tnav::SensorModel model;
  try
  {
    (void)tnav::calibrate(s, tnav::CalibrationMethod::track, {}, model);
    ADD_FAILURE() << "expected a refusal";
  }
  catch (const tnav::ParseError& e)
  {
    EXPECT_NE(std::string(e.what()).find("2 distinct times"), std::string::npos) << e.what();
  }
  // Out of time order: sorted, the epochs in time order, the mean bias the track's mean.
  s[0].observation.time = 120;
  const tnav::CalibrationResult r = tnav::calibrate(s, tnav::CalibrationMethod::track, {}, model);
  ASSERT_EQ(r.calibration.track.size(), 2U);
  EXPECT_EQ(r.calibration.track[0].time, 60);
  EXPECT_EQ(r.calibration.track[1].time, 120);
  EXPECT_NEAR(r.calibration.heading_bias,
    0.5 * (r.calibration.track[0].heading_bias_deg + r.calibration.track[1].heading_bias_deg), 1e-12);
  EXPECT_NEAR(r.calibration.heading_bias, t.heading_bias, 0.01);
  EXPECT_EQ(tnav::to_string(r.method), "track");
  EXPECT_THROW((void)tnav::calibrate(s, tnav::CalibrationMethod::track, tnav::Unknowns{.scale = true}, model),
    tnav::ParseError);
}

} // namespace
