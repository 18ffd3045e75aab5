// Self-calibration (no known point) on simulated multi-station surveys against the simulated truth.

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/self_calibrate.hpp>
#include <tnav/simulation/simulation.hpp>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace
{

tnav::SurveySimulationOptions three_stations(std::uint64_t seed)
{
  tnav::SurveySimulationOptions o;
  o.seed = seed;
  o.stations = 3;
  o.static_targets = 6;
  o.shots_per_station = 3;
  o.moving_target = false;
  o.references = false;
  return o;
}

// The shots of a simulated survey, their stations by label.
std::vector<tnav::SelfShot> shots_of(const tnav::SimulatedSurvey& survey)
{
  std::map<std::string, std::int64_t> station;
  std::vector<tnav::SelfShot> out;
  for (const tnav::Sighting& s : survey.sightings)
  {
    const auto it = station.emplace(s.station, static_cast<std::int64_t>(station.size() + 1)).first;
    out.push_back({s.observation, s.name, it->second, s.line});
  }
  return out;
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
  return {};
}

double spread(const std::vector<double>& v)
{
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double s = 0;
  for (const double x : v)
  {
    s += (x - mean) * (x - mean);
  }
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double rms(const std::vector<double>& v)
{
  double s = 0;
  for (const double x : v)
  {
    s += x * x;
  }
  return std::sqrt(s / static_cast<double>(v.size()));
}

} // namespace

// The scenario: the paper's unit errors (heading +0.2, pitch +0.1 deg, 0.15 % long, GNSS
// +0.2 m E and N at every station), three stations about 500 m apart, six targets within 1 km
// shot three times from each, no reference point; 200 seeds.
TEST(SelfCalibrate, FindsThePaperErrorsWithoutAReferencePoint)
{
  const tnav::Unknowns scale{.scale = true};
  std::vector<double> dh, dp, dk, sh, sp, sk;
  int within = 0;
  double worst_target = 0;
  std::vector<double> target_errors;
  double nees = 0;
  constexpr int kSeeds = 200;
  for (int seed = 1; seed <= kSeeds; ++seed)
  {
    const tnav::SimulatedSurvey survey = tnav::simulate_survey(three_stations(static_cast<std::uint64_t>(seed)));
    ASSERT_EQ(survey.true_stations.size(), 3U);
    ASSERT_TRUE(survey.references.empty());
    const tnav::SelfCalibration c = tnav::self_calibrate(shots_of(survey), {}, scale, survey.model);
    ASSERT_EQ(c.stations, 3U);
    ASSERT_EQ(c.targets.size(), 6U);
    const tnav::Calibration& k = c.result.calibration;
    dh.push_back(k.heading_bias - survey.true_errors.heading_bias);
    dp.push_back(k.pitch_bias - survey.true_errors.pitch_bias);
    dk.push_back(k.range_scale - survey.true_errors.range_scale);
    sh.push_back(c.result.sigma_of("heading_bias_deg"));
    sp.push_back(c.result.sigma_of("pitch_bias_deg"));
    sk.push_back(c.result.sigma_of("range_scale"));
    within += std::abs(dh.back()) < 0.02 && std::abs(dp.back()) < 0.02 && std::abs(dk.back()) < 3e-4 ? 1 : 0;
    // The targets against the truth, less the GNSS error common to every station (the whole
    // survey reads 0.2 m east and north of the truth).
    for (const tnav::SelfTarget& t : c.targets)
    {
      std::size_t i = 0;
      while (survey.sightings[i].name != t.name)
      {
        ++i;
      }
      const tnav::Vector3 e = tnav::LocalFrame(survey.truth[i]).enu(t.position) + survey.true_errors.observer_offset_enu;
      worst_target = std::max(worst_target, e.norm());
      target_errors.push_back(e.norm());
      // Against the target's own covariance without the common GNSS part (0.2 m east and
      // north, systematic): the normalised squared error, chi-square with 3 degrees of freedom.
      tnav::Covariance3 own = t.covariance;
      own(0, 0) -= survey.model.east.bias * survey.model.east.bias;
      own(1, 1) -= survey.model.north.bias * survey.model.north.bias;
      nees += e.dot(own.ldlt().solve(e));
    }
    EXPECT_NE(c.unobservable.find("cannot be seen without a known point"), std::string::npos);
  }
  EXPECT_GE(within, 95 * kSeeds / 100);
  // The targets' errors less the common GNSS error: below 0.15 m for 99 % of them (1200 over the
  // seeds; the largest is a 3.5-sigma one, 0.159 m), and as large as their covariance says.
  std::sort(target_errors.begin(), target_errors.end());
  EXPECT_LT(target_errors[target_errors.size() * 99 / 100], 0.15);
  EXPECT_LT(worst_target, 0.2);
  EXPECT_NEAR(nees / static_cast<double>(target_errors.size()), 3.0, 0.3);
  std::cout << "target errors less the common GNSS error: rms " << rms(target_errors) << " m, p95 "
            << target_errors[target_errors.size() * 95 / 100] << " m, max " << worst_target << " m; within "
            << within << " of " << kSeeds << "; mean NEES " << nees / static_cast<double>(target_errors.size()) << "\n";
  // The estimated sigmas agree with the spread over the seeds (within 20 %), and the estimates
  // are unbiased (mean within 3 standard errors).
  const auto agree = [](const std::vector<double>& err, const std::vector<double>& sigma, const char* what) {
    const double s = spread(err);
    const double q = rms(sigma);
    EXPECT_NEAR(q / s, 1.0, 0.2) << what << ": estimated sigma " << q << ", spread " << s;
    std::cout << what << ": spread over the seeds " << s << ", estimated sigma (RMS) " << q << ", ratio " << q / s
              << ", largest error " << std::abs(*std::ranges::max_element(err, {}, [](double x) { return std::abs(x); }))
              << "\n";
    const double mean = std::accumulate(err.begin(), err.end(), 0.0) / static_cast<double>(err.size());
    EXPECT_LT(std::abs(mean), 3 * s / std::sqrt(static_cast<double>(err.size()))) << what << " mean " << mean;
  };
  agree(dh, sh, "heading");
  agree(dp, sp, "pitch");
  agree(dk, sk, "range scale");
}

TEST(SelfCalibrate, ReportsTheTestsAndKeepsTheCommonGnssErrorInTheTargets)
{
  const tnav::SimulatedSurvey survey = tnav::simulate_survey(three_stations(7));
  const tnav::SelfCalibration c = tnav::self_calibrate(shots_of(survey), {}, {.scale = true}, survey.model);
  const tnav::CalibrationResult& r = c.result;
  EXPECT_EQ(r.method, tnav::CalibrationMethod::self);
  EXPECT_EQ(r.parameters, (std::vector<std::string>{"heading_bias_deg", "pitch_bias_deg", "range_scale"}));
  // 54 shots of 3 observations; 3 calibration unknowns and 6 x 3 coordinates; the GNSS
  // nuisance's prior and parameter cancel.
  EXPECT_EQ(r.degrees_of_freedom, 54 * 3 - 3 - 18);
  EXPECT_LT(r.chi_square, r.chi_square_limit);
  EXPECT_EQ(r.verdict, "ok");
  EXPECT_EQ(r.residuals.size(), 54U);
  for (const tnav::SelfTarget& t : c.targets)
  {
    // The 0.2 m GNSS systematic part of each horizontal axis is in the target's covariance.
    EXPECT_GT(t.covariance(0, 0), 0.2 * 0.2);
    EXPECT_GT(t.covariance(1, 1), 0.2 * 0.2);
    EXPECT_LT(t.covariance(0, 0), 0.2 * 0.2 + 0.05 * 0.05);
    EXPECT_EQ(t.stations, 3U);
  }
}

TEST(SelfCalibrate, FindsAShotWithABlunder)
{
  const tnav::SimulatedSurvey survey = tnav::simulate_survey(three_stations(3));
  std::vector<tnav::SelfShot> shots = shots_of(survey);
  shots[10].observation.attitude.heading += 0.3; // 0.3 deg: 2 to 4 m at these ranges
  const tnav::SelfCalibration c = tnav::self_calibrate(shots, {}, {.scale = true}, survey.model);
  EXPECT_TRUE(c.result.residuals[10].blunder);
  EXPECT_NE(c.result.verdict.find("excluding blunders"), std::string::npos) << c.result.verdict;
  EXPECT_NEAR(c.result.calibration.heading_bias, 0.2, 0.02);
}

TEST(SelfCalibrate, RefusesWhatTheGeometryCannotSeparate)
{
  const tnav::SimulatedSurvey survey = tnav::simulate_survey(three_stations(5));
  std::vector<tnav::SelfShot> shots = shots_of(survey);
  // One station.
  std::vector<tnav::SelfShot> one;
  for (const tnav::SelfShot& s : shots)
  {
    if (s.station == 1)
    {
      one.push_back(s);
    }
  }
  EXPECT_NE(error_of([&] { (void)tnav::self_calibrate(one, {}, {}, survey.model); }).find("one station"), std::string::npos);
  // Every target seen from one station only.
  std::vector<tnav::SelfShot> apart = shots;
  for (tnav::SelfShot& s : apart)
  {
    s.name += std::to_string(s.station);
  }
  EXPECT_NE(error_of([&] { (void)tnav::self_calibrate(apart, {}, {}, survey.model); }).find("no static target was shot from two"),
    std::string::npos);
  // An observer offset without a known point.
  EXPECT_NE(error_of([&] { (void)tnav::self_calibrate(shots, {}, {.offset = true}, survey.model); })
              .find("cannot estimate offset without a reference point"),
    std::string::npos);
  // Stations at one place (relabelled: three set-ups within a metre).
  std::vector<tnav::SelfShot> together = one;
  for (std::size_t i = 0; i < together.size(); ++i)
  {
    together[i].station = static_cast<std::int64_t>(i % 3);
  }
  EXPECT_NE(error_of([&] { (void)tnav::self_calibrate(together, {}, {}, survey.model); }).find("stand within"),
    std::string::npos);
}

// Stations on one line through the targets (all on a north-south line, the targets beyond the
// stations): no two lines of sight cross, and the survey is refused with that reason. With ranges
// the unknowns would still be formally separable, by the difference of the stations' distances
// alone; the method asks for crossing shots. The same survey with its middle station moved 400 m
// off the line is solved.
TEST(SelfCalibrate, RefusesStationsOnOneLineThroughTheTargets)
{
  const tnav::Geodetic origin{45, 126, 200};
  const tnav::LocalFrame frame(origin);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> z;
  tnav::SensorModel m = tnav::SensorModel::paper();
  m.heading.sigma = m.pitch.sigma = 0.01;
  m.range.constant.sigma = 0.02;
  m.east.sigma = m.north.sigma = m.up.sigma = 0.02;
  const auto survey = [&](double off_line)
  {
    std::vector<tnav::SelfShot> shots;
    for (int s = 0; s < 3; ++s)
    {
      const tnav::Geodetic station = frame.geodetic(tnav::Vector3(off_line * (s == 1), 250.0 * s, 0));
      for (int t = 0; t < 6; ++t)
      {
        const tnav::Geodetic target = frame.geodetic(tnav::Vector3(0, 700 + 60 * t, -10 + 5 * t));
        for (int k = 0; k < 3; ++k)
        {
          const tnav::Inverse truth = tnav::inverse(station, target);
          tnav::Observation o;
          o.observer = tnav::LocalFrame(station).geodetic(tnav::Vector3(0.2 + 0.02 * z(rng), 0.2 + 0.02 * z(rng), 0.02 * z(rng)));
          o.attitude = {std::fmod(truth.azimuth + 0.2 + 0.01 * z(rng) + 360, 360), truth.elevation + 0.1 + 0.01 * z(rng), 0};
          o.range = truth.slant_range * 1.0015 + 0.02 * z(rng);
          shots.push_back({o, "T" + std::to_string(t), s, 0});
        }
      }
    }
    return shots;
  };
  const std::string why =
    error_of([&] { (void)tnav::self_calibrate(survey(0), {}, {.scale = true}, m); });
  EXPECT_NE(why.find("the stations stand on one line through the targets"), std::string::npos) << why;
  EXPECT_NE(why.find("below 5 deg"), std::string::npos) << why;
  const tnav::SelfCalibration c = tnav::self_calibrate(survey(400), {}, {.scale = true}, m);
  const tnav::CalibrationResult& r = c.result;
  EXPECT_LT(r.sigma_of("heading_bias_deg"), 0.01);
  EXPECT_LT(r.sigma_of("pitch_bias_deg"), 0.01);
  EXPECT_NEAR(r.calibration.heading_bias, 0.2, 4 * r.sigma_of("heading_bias_deg"));
  EXPECT_NEAR(r.calibration.pitch_bias, 0.1, 4 * r.sigma_of("pitch_bias_deg"));
  EXPECT_NEAR(r.calibration.range_scale, 1.0015, 4 * r.sigma_of("range_scale"));
  EXPECT_EQ(r.verdict, "ok");
}

// Each station's GNSS height off by its own amount (S2 0.3 m high, S3 0.25 m low): with
// offset-up each station but the first gets its own height offset against the first's, found
// within 3 sigma over seeds; with the two reference points (shot from S1) the common height is
// an unknown too and each station's offset is absolute. The shots' residuals are then as small as
// the noise, and each station's calibration corrects its own shots.
TEST(SelfCalibrate, FindsEachStationsHeightWithOffsetUp)
{
  const std::vector<double> heights{0.0, 0.3, -0.25};
  for (const bool references : {false, true})
  {
    int within = 0;
    constexpr int kSeeds = 20;
    for (int seed = 1; seed <= kSeeds; ++seed)
    {
      tnav::SurveySimulationOptions o = three_stations(static_cast<std::uint64_t>(seed));
      o.station_height_errors = heights;
      o.references = references;
      const tnav::SimulatedSurvey survey = tnav::simulate_survey(o);
      tnav::SensorModel model = survey.model;
      model.up.bias = 0.3;
      const tnav::SelfCalibration c =
        tnav::self_calibrate(shots_of(survey), survey.references, {.scale = true, .offset_up = true}, model);
      const tnav::CalibrationResult& r = c.result;
      ASSERT_EQ(r.calibration.stations.size(), 3U);
      const bool common = std::ranges::find(r.parameters, "offset_up_m") != r.parameters.end();
      EXPECT_EQ(common, references);
      EXPECT_NE(std::ranges::find(r.parameters, "offset_up_m_station_2"), r.parameters.end());
      EXPECT_NE(std::ranges::find(r.parameters, "offset_up_m_station_3"), r.parameters.end());
      EXPECT_EQ(std::ranges::find(r.parameters, "offset_up_m_station_1"), r.parameters.end());
      bool all = true;
      for (std::size_t k = 0; k < 3; ++k)
      {
        const tnav::StationCalibration& st = r.calibration.stations[k];
        EXPECT_EQ(st.station, static_cast<std::int64_t>(k + 1));
        EXPECT_DOUBLE_EQ(st.heading_bias, r.calibration.heading_bias);
        // The correction (true - measured): without a reference, against the first station's.
        const double truth = references ? -heights[k] : -(heights[k] - heights[0]);
        const double own = st.observer_offset_enu.z();
        if (k == 0 && !references)
        {
          EXPECT_EQ(own, 0.0);
          continue;
        }
        const std::string name = k == 0 ? "offset_up_m" : "offset_up_m_station_" + std::to_string(k + 1);
        const double sigma = k == 0 ? r.sigma_of("offset_up_m")
                                    : std::sqrt(r.sigma_of(name) * r.sigma_of(name) +
                                                (references ? r.sigma_of("offset_up_m") * r.sigma_of("offset_up_m") : 0.0));
        all = all && std::abs(own - truth) < 3 * sigma + 0.01;
        EXPECT_LT(std::abs(own - truth), 0.15) << "seed " << seed << " station " << k + 1;
      }
      within += all ? 1 : 0;
      EXPECT_LT(r.chi_square, 1.5 * r.chi_square_limit) << "seed " << seed;
    }
    EXPECT_GE(within, kSeeds - 2) << (references ? "with" : "without") << " reference points";
  }
}
