#include <tnav/core/random.hpp>

#include <cmath>

namespace tnav
{
namespace
{

// The ziggurat's 256 layers for the right half of exp(-x^2 / 2): x[0] = v / f(r) (the base
// layer's width, which includes the tail), x[1] = r, x[i + 1] = f^-1(v / x[i] + f(x[i])),
// x[256] = 0; every layer has area v. r and v are Marsaglia and Tsang's for 256 layers.
struct Ziggurat
{
  static constexpr int kLayers = 256;
  static constexpr double kR = 3.6541528853610088;
  static constexpr double kV = 0.00492867323399;
  std::array<double, kLayers + 1> x{};
  std::array<double, kLayers> ratio{}; // x[i + 1] / x[i]: the part of layer i under the curve
  std::array<double, kLayers + 1> f{}; // exp(-x[i]^2 / 2)

  Ziggurat()
  {
    const auto density = [](double t) { return std::exp(-0.5 * t * t); };
    x[0] = kV / density(kR);
    x[1] = kR;
    for (int i = 1; i < kLayers - 1; ++i)
    {
      const auto k = static_cast<std::size_t>(i);
      x[k + 1] = std::sqrt(-2 * std::log(kV / x[k] + density(x[k])));
    }
    x[kLayers] = 0;
    for (std::size_t i = 0; i < kLayers; ++i)
    {
      ratio[i] = x[i + 1] / x[i];
    }
    for (std::size_t i = 0; i <= kLayers; ++i)
    {
      f[i] = density(x[i]);
    }
  }
};

const Ziggurat& ziggurat()
{
  static const Ziggurat z;
  return z;
}

} // namespace

NormalGenerator::NormalGenerator(std::uint64_t seed)
{
  for (std::uint64_t& word : s_)
  {
    seed += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = seed;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    word = z ^ (z >> 31);
  }
  (void)ziggurat(); // build the tables now, not in the first draw
}

double NormalGenerator::operator()() noexcept
{
  const Ziggurat& z = ziggurat();
  const std::uint64_t r = bits();
  const std::size_t i = r & 0xFF;
  // u uniform in [-1, 1) from the top 53 bits (independent of the 8 layer bits).
  const double u = static_cast<double>(r >> 11) * 0x1.0p-52 - 1;
  if (std::abs(u) < z.ratio[i])
  {
    return u * z.x[i]; // inside the layer's rectangle that lies wholly under the curve
  }
  return slow(r);
}

double NormalGenerator::slow(std::uint64_t r) noexcept
{
  const Ziggurat& z = ziggurat();
  for (;;)
  {
    const std::size_t i = r & 0xFF;
    const double u = static_cast<double>(r >> 11) * 0x1.0p-52 - 1;
    if (std::abs(u) < z.ratio[i])
    {
      return u * z.x[i];
    }
    if (i == 0)
    {
      // The tail beyond r (Marsaglia 1964): x = -ln(u1) / r, accepted when -2 ln(u2) > x^2.
      double t = 0;
      double y = 0;
      do
      {
        t = -std::log1p(-uniform()) / Ziggurat::kR;
        y = -std::log1p(-uniform());
      } while (2 * y < t * t);
      return u < 0 ? -(Ziggurat::kR + t) : Ziggurat::kR + t;
    }
    // The wedge between the rectangle and the curve: accept by the density.
    const double x = u * z.x[i];
    if (z.f[i] + uniform() * (z.f[i + 1] - z.f[i]) < std::exp(-0.5 * x * x))
    {
      return x;
    }
    r = bits();
  }
}

void NormalGenerator::fill(std::span<double> out) noexcept
{
  for (double& v : out)
  {
    v = (*this)();
  }
}

} // namespace tnav
