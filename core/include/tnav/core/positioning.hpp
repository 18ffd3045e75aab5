#pragma once
/// @file
/// Observation -> target: the paper's eq. 12-14 with the correct line of sight (its eq. 9 is
/// wrong; see docs/method.md section 9).

#include <tnav/core/types.hpp>

#include <span>

namespace tnav
{

/// The line of sight in the observer's ENU frame (metres):
/// `range * [cos p sin H, cos p cos H, sin p]`, the body y axis rotated by pitch about body x, then
/// by heading about up.
[[nodiscard]] Vector3 line_of_sight_enu(const Attitude& attitude, double range);

/// Throws ParseError naming the field when an observation is outside the domain positioning
/// accepts: latitude in [-90, 90], longitude in [-180, 360), pitch in [-90, 90], heading, roll
/// and height finite, range finite and > 0.
void validate(const Observation& observation);

/// The target of one observation. Pure computation: it does not validate (call `validate` on
/// untrusted input); NaN in gives NaN out.
[[nodiscard]] TargetFix locate(const Observation& observation);

/// Which implementation of the batch kernel (core/include/tnav/core/batch.hpp) runs.
enum class BatchKernel
{
  /// The SIMD kernel, on the best instruction set of this CPU chosen at run time (AVX-512, AVX2,
  /// SSE4, ...; Highway's dynamic dispatch).
  simd,
  /// The same method in plain C++ with libm's sines and arc tangents: the fallback, and the
  /// reference the SIMD kernel is tested against (both within 1e-8 m of GeographicLib).
  scalar,
};

/// Options of the batch path.
struct BatchOptions
{
  /// Worker threads; 0 means one per hardware thread. Batches smaller than `min_chunk` per thread
  /// use fewer threads.
  unsigned threads = 1;
  /// The fewest observations a thread is given.
  std::size_t min_chunk = 4096;
  /// The kernel that computes each observation.
  BatchKernel kernel = BatchKernel::simd;
};

/// The batch path: the target of every observation, split across threads, by the batch kernel of
/// batch.hpp (exact to 1e-8 m against GeographicLib, the reference of the one-observation
/// `locate`; the two agree to that, not bit for bit). The result does not depend on the number of
/// threads. An observation with any non-finite field gives NaN in every output field. Throws
/// std::invalid_argument when the spans differ in size.
void locate(std::span<const Observation> in, std::span<TargetFix> out, BatchOptions options = {});

} // namespace tnav
