// The batch API of batch.hpp and positioning.hpp: size checks, the split across threads, and the
// array-of-structures path, which feeds the column kernel through small cache-resident blocks.

#include <tnav/core/batch.hpp>

#include "batch_kernel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

namespace tnav
{
namespace
{

using detail::KernelCov;
using detail::KernelIn;
using detail::KernelJob;
using detail::KernelOut;

void run_kernel(const KernelJob& job, BatchKernel kernel)
{
  if (kernel == BatchKernel::scalar)
  {
    detail::run_scalar_kernel(job);
  }
  else
  {
    detail::run_simd_kernel(job);
  }
}

// Calls work(begin, end) on contiguous chunks of [0, n), one per thread; the calling thread takes
// the first chunk. Each observation is computed on its own, so results do not depend on the split.
template <class Work>
void split(std::size_t n, const BatchOptions& options, const Work& work)
{
  std::size_t threads = options.threads != 0 ? options.threads : std::thread::hardware_concurrency();
  threads = std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(1, n / std::max<std::size_t>(1, options.min_chunk)));
  if (threads == 1)
  {
    work(std::size_t{0}, n);
    return;
  }
  const std::size_t chunk = (n + threads - 1) / threads;
  std::vector<std::jthread> workers;
  workers.reserve(threads - 1);
  for (std::size_t t = 1; t < threads; ++t)
  {
    workers.emplace_back([&work, n, chunk, t] { work(std::min(n, t * chunk), std::min(n, (t + 1) * chunk)); });
  }
  work(std::size_t{0}, std::min(n, chunk));
  // jthread joins on destruction.
}

void check_size(std::size_t size, std::size_t n, const char* what)
{
  if (size != n)
  {
    throw std::invalid_argument(std::string("tnav::locate: column ") + what + " differs in size from the observations");
  }
}

void check(const ObservationColumns& in, std::size_t n, bool positions)
{
  if (positions)
  {
    check_size(in.lat.size(), n, "lat");
    check_size(in.lon.size(), n, "lon");
    check_size(in.h.size(), n, "h");
  }
  check_size(in.heading.size(), n, "heading");
  check_size(in.pitch.size(), n, "pitch");
  check_size(in.range.size(), n, "range");
}

void check(const TargetColumns& out, std::size_t n)
{
  check_size(out.lat.size(), n, "lat (out)");
  check_size(out.lon.size(), n, "lon (out)");
  check_size(out.h.size(), n, "h (out)");
  check_size(out.ecef_x.size(), n, "ecef_x");
  check_size(out.ecef_y.size(), n, "ecef_y");
  check_size(out.ecef_z.size(), n, "ecef_z");
  check_size(out.east.size(), n, "east");
  check_size(out.north.size(), n, "north");
  check_size(out.up.size(), n, "up");
}

void check(const CovarianceColumns& cov, std::size_t n)
{
  check_size(cov.ee.size(), n, "ee");
  check_size(cov.en.size(), n, "en");
  check_size(cov.eu.size(), n, "eu");
  check_size(cov.nn.size(), n, "nn");
  check_size(cov.nu.size(), n, "nu");
  check_size(cov.uu.size(), n, "uu");
}

detail::CovarianceModel covariance_model(const SensorModel& model)
{
  // The same variances as target_covariance (uncertainty.cpp): systematic plus random parts.
  const ErrorVector v = systematic_variances(model) + random_variances(model);
  return {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
}

void run_columns(const ObservationColumns& in, const TargetColumns* out, const detail::CovarianceModel* model,
  const CovarianceColumns* cov, std::size_t n, const BatchOptions& options)
{
  split(n, options, [&](std::size_t begin, std::size_t end) {
    const auto at = [begin](auto span) { return span.empty() ? nullptr : span.data() + begin; };
    KernelOut kout;
    KernelCov kcov;
    KernelJob job{{at(in.lat), at(in.lon), at(in.h), at(in.heading), at(in.pitch), at(in.range)}, nullptr, model,
      nullptr, end - begin};
    if (out != nullptr)
    {
      kout = {at(out->lat), at(out->lon), at(out->h), at(out->ecef_x), at(out->ecef_y), at(out->ecef_z), at(out->east),
        at(out->north), at(out->up)};
      job.out = &kout;
    }
    if (cov != nullptr)
    {
      kcov = {at(cov->ee), at(cov->en), at(cov->eu), at(cov->nn), at(cov->nu), at(cov->uu)};
      job.cov = &kcov;
    }
    if (job.n > 0)
    {
      run_kernel(job, options.kernel);
    }
  });
}

} // namespace

void locate(const ObservationColumns& in, const TargetColumns& out, BatchOptions options)
{
  const std::size_t n = in.size();
  check(in, n, true);
  check(out, n);
  run_columns(in, &out, nullptr, nullptr, n, options);
}

void locate(const ObservationColumns& in, const TargetColumns& out, const SensorModel& model,
  const CovarianceColumns& cov, BatchOptions options)
{
  const std::size_t n = in.size();
  check(in, n, true);
  check(out, n);
  check(cov, n);
  const detail::CovarianceModel m = covariance_model(model);
  run_columns(in, &out, &m, &cov, n, options);
}

void target_covariance(
  const ObservationColumns& in, const SensorModel& model, const CovarianceColumns& cov, BatchOptions options)
{
  const std::size_t n = in.range.size();
  check(in, n, false);
  check(cov, n);
  const detail::CovarianceModel m = covariance_model(model);
  run_columns(in, nullptr, &m, &cov, n, options);
}

void accuracy_figures(const CovarianceColumns& cov, const FigureColumns& out, BatchOptions options)
{
  const std::size_t n = cov.ee.size();
  check(cov, n);
  check_size(out.ce90.size(), n, "ce90");
  check_size(out.le90.size(), n, "le90");
  check_size(out.sep50.size(), n, "sep50");
  // Each figure costs about a thousand times a kernel observation: smaller chunks still pay for a thread.
  options.min_chunk = std::max<std::size_t>(1, options.min_chunk / 64);
  split(n, options, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
    {
      Matrix3 c;
      c << cov.ee[i], cov.en[i], cov.eu[i], cov.en[i], cov.nn[i], cov.nu[i], cov.eu[i], cov.nu[i], cov.uu[i];
      if (!c.allFinite())
      {
        out.ce90[i] = out.le90[i] = out.sep50[i] = std::nan("");
        continue;
      }
      const TargetFigures f = target_figures(c);
      out.ce90[i] = f.ce90;
      out.le90[i] = f.le90;
      out.sep50[i] = f.sep50;
    }
  });
}

std::string simd_target_name()
{
  return detail::simd_target();
}

void locate(std::span<const Observation> in, std::span<TargetFix> out, BatchOptions options)
{
  if (in.size() != out.size())
  {
    throw std::invalid_argument("tnav::locate: input and output spans differ in size");
  }
  split(in.size(), options, [&](std::size_t begin, std::size_t end) {
    // Columns of one block: 15 x 256 doubles (30 KiB) stay in the first-level cache between the
    // gather, the kernel and the scatter.
    constexpr std::size_t kBlock = 256;
    std::array<std::array<double, kBlock>, 15> col{};
    for (std::size_t b = begin; b < end; b += kBlock)
    {
      const std::size_t m = std::min(kBlock, end - b);
      for (std::size_t k = 0; k < m; ++k)
      {
        const Observation& o = in[b + k];
        col[0][k] = o.observer.lat;
        col[1][k] = o.observer.lon;
        col[2][k] = o.observer.h;
        col[3][k] = o.attitude.heading;
        col[4][k] = o.attitude.pitch;
        col[5][k] = o.range;
      }
      const KernelOut kout{col[6].data(), col[7].data(), col[8].data(), col[9].data(), col[10].data(), col[11].data(),
        col[12].data(), col[13].data(), col[14].data()};
      const KernelJob job{
        {col[0].data(), col[1].data(), col[2].data(), col[3].data(), col[4].data(), col[5].data()}, &kout, nullptr,
        nullptr, m};
      run_kernel(job, options.kernel);
      for (std::size_t k = 0; k < m; ++k)
      {
        TargetFix& f = out[b + k];
        f.geodetic = {col[6][k], col[7][k], col[8][k]};
        f.ecef = Vector3(col[9][k], col[10][k], col[11][k]);
        f.enu = Vector3(col[12][k], col[13][k], col[14][k]);
      }
    }
  });
}

} // namespace tnav
