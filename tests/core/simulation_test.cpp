// The paper's figures, reproduced by tnav's own code (docs/method.md section 8; issue's expectations).

#include <tnav/core/uncertainty.hpp>
#include <tnav/simulation/simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace
{

const tnav::PaperSimulation& sim()
{
  static const tnav::PaperSimulation s = tnav::simulate_paper({});
  return s;
}

TEST(PaperFigure3, ErrorBudgets)
{
  // cond 1: the 0.2 m + 0.2 m position error, 0.2828 m at every range (to within the tilt of the
  // moved observer's frame, 0.28 m / 6.4e6 m = 4e-8 rad times the range).
  for (const auto& row : sim().fig3)
  {
    EXPECT_NEAR(row.error[0], std::hypot(0.2, 0.2), 5e-8 * row.range + 1e-9) << row.range;
  }
  EXPECT_NEAR(sim().fig3_at_1km[1], 1.7, 0.1);
  EXPECT_NEAR(sim().fig3_at_1km[2], 4.4, 0.2);
  // cond 3 grows linearly with range: the error per km is the same over each half.
  const double half = sim().fig3[50].error[2];
  EXPECT_NEAR(sim().fig3_at_1km[2] - half, half - sim().fig3[0].error[2], 0.35);
}

TEST(PaperFigure4, CalibrationResiduals)
{
  const auto& s = sim().fig4_summary;
  EXPECT_LT(s[0].heading_rms, 0.02);
  EXPECT_LT(s[0].pitch_rms, 0.02);
  EXPECT_LE(s[1].heading_rms, 0.075);
  EXPECT_NEAR(s[1].pitch_rms, 0.01, 0.008);
  EXPECT_LE(s[2].heading_rms, 0.045);
  EXPECT_LT(s[2].heading_rms, s[1].heading_rms);
  EXPECT_NEAR(s[2].pitch_rms, 0.005, 0.004);
  // Time-varying errors: the per-epoch estimate follows with the same residuals.
  for (std::size_t c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(s[c + 3].heading_rms, s[c].heading_rms, 0.2 * s[c].heading_rms + 0.002) << c;
    EXPECT_NEAR(s[c + 3].pitch_rms, s[c].pitch_rms, 0.2 * s[c].pitch_rms + 0.002) << c;
  }
  // And the Kalman filter over all epochs does at least as well as one epoch at a time.
  EXPECT_LT(sim().fig4_filter_summary[0].heading_rms, s[3].heading_rms);
}

TEST(PaperFigure5, AfterCalibration)
{
  const auto& e = sim().fig5_at_1km_rms;
  EXPECT_LT(e[1], 2.0);
  EXPECT_LT(e[2], 2.0);
  EXPECT_GT(e[2], e[1]);
  EXPECT_LT(e[0], e[1]);
  // Calibration helps: all three are far below the uncalibrated 4.3 m of figure 3.
  EXPECT_LT(e[2], 0.5 * sim().fig3_at_1km[2]);
}

TEST(PaperBeyond, FullCalibrationWithTwoReferences)
{
  double full = 0;
  double exact = 0;
  double paper = 0;
  for (const auto& b : sim().beyond)
  {
    (b.name == "full_2ref_400m" ? full : b.name == "exact_1ref_400m" ? exact : b.name == "paper_1ref_400m" ? paper : full) =
      b.name == "uncalibrated" ? full : b.p95;
  }
  EXPECT_LT(full, 0.5);
  EXPECT_LT(full, exact);
  EXPECT_LT(exact, paper);
}

TEST(PaperSimulation, DeterministicForASeed)
{
  const tnav::PaperSimulation again = tnav::simulate_paper({});
  EXPECT_EQ(again.fig4_summary[1].heading_rms, sim().fig4_summary[1].heading_rms);
  tnav::PaperSimulationOptions other;
  other.seed = 2;
  EXPECT_NE(tnav::simulate_paper(other).fig4_summary[1].heading_rms, sim().fig4_summary[1].heading_rms);
}

TEST(MonteCarlo, BatchCovarianceMatchesPropagation)
{
  const tnav::Observation truth{0, {45, 126, 200}, {30, 2, 0}, 1000};
  tnav::SensorModel model;
  model.east.sigma = 0.2;
  model.north.sigma = 0.2;
  model.heading.sigma = 0.2;
  model.pitch.sigma = 0.1;
  model.range.proportional.sigma = 0.0015;
  const tnav::ErrorVector v = tnav::random_variances(model);
  const std::array<double, 7> variances{v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  const tnav::Matrix3 mc = tnav::monte_carlo_covariance(truth, variances, 100'000, 5, 2);
  const tnav::Matrix3 analytic = tnav::target_covariance(truth, model);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(mc(k, k) / analytic(k, k), 1.0, 0.03);
  }
}

TEST(MonteCarlo, WholeCovarianceMatchesPropagationOnOneAndTwoThreads)
{
  // 1e6 draws: every entry within 1.5 % of the largest variance (the sampling error of a variance
  // is sqrt(2 / 1e6) = 0.14 %), with a pitch that couples north and up and all seven sources.
  const tnav::Observation truth{0, {-33, 151, 50}, {120, 25, 0}, 2500};
  tnav::SensorModel model;
  model.east.sigma = 0.3;
  model.north.sigma = 0.2;
  model.up.sigma = 0.5;
  model.heading.sigma = 0.05;
  model.pitch.sigma = 0.03;
  model.range.constant.sigma = 0.1;
  model.range.proportional.sigma = 0.0005;
  const tnav::ErrorVector v = tnav::random_variances(model);
  const std::array<double, 7> variances{v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  const tnav::Matrix3 analytic = tnav::target_covariance(truth, model);
  for (const unsigned threads : {1U, 2U})
  {
    const tnav::Matrix3 mc = tnav::monte_carlo_covariance(truth, variances, 1'000'000, 9, threads);
    const double scale = analytic.diagonal().maxCoeff();
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        EXPECT_NEAR(mc(r, c), analytic(r, c), 0.015 * scale) << r << ' ' << c << " threads " << threads;
      }
    }
  }
}

} // namespace
