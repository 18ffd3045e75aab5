// The all-pairs batch (pairs.hpp) against the pair-by-pair computation `tnav measure A B` does
// (shot.hpp measure_uncertainty), with shots under their own models and of two set-ups.

#include <tnav/core/geodesy.hpp>
#include <tnav/core/pairs.hpp>

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace
{

TEST(MeasureAllPairs, AgreesWithThePairByPairComputation)
{
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<tnav::Observation> obs;
  std::vector<tnav::Geodetic> positions;
  for (int i = 0; i < 60; ++i)
  {
    // Every third shot from the previous one's observer position (pairs from one fix).
    const tnav::Geodetic observer = (i % 3 == 2) ? obs.back().observer
                                                 : tnav::Geodetic{45 + 0.01 * u(rng), 126 + 0.01 * u(rng), 200};
    obs.push_back({0, observer, {360 * u(rng), 20 * u(rng) - 10, 0}, 20 + 2000 * u(rng)});
    positions.push_back(tnav::locate(obs.back()).geodetic);
  }
  tnav::SensorModel model = tnav::SensorModel::paper();
  model.east.sigma = 0.05;
  model.up.sigma = 0.1;
  model.heading.sigma = 0.02;
  model.range.constant.sigma = 0.01;
  // Every fifth shot reported its own attitude sigma; the last 20 shots are another set-up.
  std::vector<tnav::DerivedShot> shots;
  std::vector<std::int64_t> setups;
  std::vector<tnav::EstimateErrors> terms;
  for (std::size_t i = 0; i < obs.size(); ++i)
  {
    tnav::ShotSigma reported;
    if (i % 5 == 0)
    {
      reported.heading = 0.01 * static_cast<double>(i % 7 + 1);
    }
    shots.push_back({obs[i], tnav::sensor_model_for(reported, model)});
    setups.push_back(i < 40 ? 1 : 2);
    terms.push_back(tnav::shot_errors(tnav::shot_terms(shots.back(), setups.back())));
  }
  for (const unsigned threads : {1U, 2U, 3U})
  {
    const auto pairs = tnav::measure_all_pairs(positions, terms, {.threads = threads, .min_chunk = 1});
    ASSERT_EQ(pairs.size(), 60U * 59U / 2U);
    std::size_t k = 0;
    for (std::size_t i = 0; i < 60; ++i)
    {
      for (std::size_t j = i + 1; j < 60; ++j, ++k)
      {
        const tnav::PairMeasure& m = pairs[k];
        ASSERT_EQ(m.from, i);
        ASSERT_EQ(m.to, j);
        const tnav::Inverse inv = tnav::inverse(positions[i], positions[j]);
        EXPECT_NEAR(m.inverse.slant_range, inv.slant_range, 1e-9);
        EXPECT_NEAR(m.inverse.horizontal_range, inv.horizontal_range, 1e-9);
        EXPECT_EQ(m.inverse.height_difference, inv.height_difference);
        EXPECT_NEAR(m.inverse.azimuth, inv.azimuth, 1e-9);
        EXPECT_NEAR(m.inverse.elevation, inv.elevation, 1e-9);
        const tnav::InverseUncertainty s =
          tnav::measure_uncertainty(positions[i], shots[i], setups[i], positions[j], shots[j], setups[j]);
        EXPECT_NEAR(m.sigma.slant_range, s.slant_range, 1e-9 * (1 + s.slant_range));
        EXPECT_NEAR(m.sigma.horizontal_range, s.horizontal_range, 1e-9 * (1 + s.horizontal_range));
        EXPECT_NEAR(m.sigma.height_difference, s.height_difference, 1e-9 * (1 + s.height_difference));
        EXPECT_NEAR(m.sigma.azimuth, s.azimuth, 1e-9 * (1 + s.azimuth));
        EXPECT_NEAR(m.sigma.elevation, s.elevation, 1e-9 * (1 + s.elevation));
      }
    }
  }
  EXPECT_TRUE(tnav::measure_all_pairs({}, {}).empty());
  EXPECT_TRUE(tnav::measure_all_pairs(std::span(positions).first(1), std::span(terms).first(1)).empty());
  EXPECT_THROW((void)tnav::measure_all_pairs(std::span(positions).first(2), std::span(terms).first(1)),
    std::invalid_argument);
}

} // namespace
