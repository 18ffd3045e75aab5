// The ziggurat normal generator (random.hpp): moments and tail probabilities of 4e6 draws against
// the normal's, each within 5 standard errors, and determinism for a seed.

#include <tnav/core/random.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace
{

TEST(NormalGenerator, MomentsAndTails)
{
  tnav::NormalGenerator g(42);
  constexpr int kN = 4'000'000;
  double s1 = 0;
  double s2 = 0;
  double s3 = 0;
  double s4 = 0;
  // |x| above 1, 2, 3, 3.6541 (the base layer's edge, where the tail sampler takes over), 4.
  const std::vector<double> edges{1, 2, 3, 3.6541528853610088, 4};
  std::vector<int> above(edges.size());
  for (int i = 0; i < kN; ++i)
  {
    const double x = g();
    s1 += x;
    s2 += x * x;
    s3 += x * x * x;
    s4 += x * x * x * x;
    for (std::size_t k = 0; k < edges.size(); ++k)
    {
      above[k] += std::abs(x) > edges[k] ? 1 : 0;
    }
  }
  const double n = kN;
  EXPECT_NEAR(s1 / n, 0, 5 * std::sqrt(1 / n));
  EXPECT_NEAR(s2 / n, 1, 5 * std::sqrt(2 / n));
  EXPECT_NEAR(s3 / n, 0, 5 * std::sqrt(15 / n));
  EXPECT_NEAR(s4 / n, 3, 5 * std::sqrt(96 / n));
  for (std::size_t k = 0; k < edges.size(); ++k)
  {
    const double p = std::erfc(edges[k] / std::sqrt(2.0));
    EXPECT_NEAR(above[k] / n, p, 5 * std::sqrt(p * (1 - p) / n)) << "P(|x| > " << edges[k] << ")";
  }
}

TEST(NormalGenerator, HistogramAgainstTheDensity)
{
  // 40 bins over [-4, 4], chi-square against the normal's probabilities: 39 degrees of freedom,
  // 99.9 % point 72.1.
  tnav::NormalGenerator g(7);
  constexpr int kN = 2'000'000;
  constexpr int kBins = 40;
  std::vector<int> count(kBins);
  int inside = 0;
  for (int i = 0; i < kN; ++i)
  {
    const double x = g();
    const int b = static_cast<int>(std::floor((x + 4) / 8 * kBins));
    if (b >= 0 && b < kBins)
    {
      ++count[static_cast<std::size_t>(b)];
      ++inside;
    }
  }
  const auto cdf = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  double chi2 = 0;
  for (int b = 0; b < kBins; ++b)
  {
    const double lo = -4 + 8.0 * b / kBins;
    const double hi = lo + 8.0 / kBins;
    const double expected = kN * (cdf(hi) - cdf(lo));
    const double d = count[static_cast<std::size_t>(b)] - expected;
    chi2 += d * d / expected;
  }
  EXPECT_LT(chi2, 72.1);
  EXPECT_GT(inside, 0);
}

TEST(NormalGenerator, SameSeedSameNumbers)
{
  tnav::NormalGenerator a(3);
  tnav::NormalGenerator b(3);
  tnav::NormalGenerator c(4);
  std::vector<double> va(1000);
  std::vector<double> vb(1000);
  std::vector<double> vc(1000);
  a.fill(va);
  b.fill(vb);
  c.fill(vc);
  EXPECT_EQ(va, vb);
  EXPECT_NE(va, vc);
  for (int i = 0; i < 1000; ++i)
  {
    const double u = a.uniform();
    ASSERT_GE(u, 0);
    ASSERT_LT(u, 1);
  }
}

} // namespace
