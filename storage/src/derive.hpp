#pragma once
/// @file
/// Private to tnav_storage: the targets and figures of stored shots, through core's one derivation
/// (tnav/core/shot.hpp: `corrected_observation`, `shot_model`, `shot_figures`) on the batch path.
/// What an import, a recompute and a raw listing give a shot.

#include <tnav/core/shot.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>

#include <atomic>
#include <cstddef>
#include <exception>
#include <memory>
#include <span>
#include <thread>
#include <vector>

namespace tnav::storage::detail
{

/// The uncertainty figures of one target (metres): CE90, LE90 and SEP (50 %).
using Figures = TargetFigures;

/// Targets and their figures, each under its model (core `shot_model`), through core's batch path
/// (SIMD kernel, covariance kernel, batch figures) on every hardware thread; the shots that
/// reported sigmas one at a time. `corrected` are the corrected observations (core
/// `corrected_observation`), `reported` empty or one per observation.
/// `stations`: the set-up of each shot (empty: none known), for a calibration with set-ups of
/// its own.
void position_all(std::span<const Observation> corrected, std::span<const ShotSigma> reported,
  std::span<const std::int64_t> stations, const SessionModels& models, bool calibrated, std::vector<TargetFix>& fixes,
  std::vector<Figures>& figures);

/// The targets of `sightings` (under the session's calibration when there is one) and their figures
/// under the model of each shot (with the reported sigmas in place, when `uncertainty`), computed
/// chunk by chunk on a worker thread while an import writes the rows that do not need them.
/// A calibration with set-ups of its own is applied as the session's here (the set-ups are
/// found as the rows are written): the import recomputes the session's shots after it.
/// `await(i)` returns when target i is done, computing chunks itself until then, so both threads
/// work to the end. A chunk's memory is allocated by the thread that computes it. The destructor
/// lets the worker finish its chunk and take no other.
class TargetChunks
{
public:
  static constexpr std::size_t kChunk = 2048;

  TargetChunks(std::span<const Sighting> sightings, const SessionModels& models, std::span<const ShotSigma> reported,
    bool uncertainty);
  ~TargetChunks() { next_.store(chunks_); }
  TargetChunks(const TargetChunks&) = delete;
  TargetChunks& operator=(const TargetChunks&) = delete;

  /// Waits for target i; rethrows what computing its chunk threw.
  void await(std::size_t i);
  /// Target i and its figures (zero without uncertainty), once `await(i)` returned.
  [[nodiscard]] const TargetFix& fix(std::size_t i) const { return chunk_[i / kChunk].fixes[i % kChunk]; }
  [[nodiscard]] const Figures& figures(std::size_t i) const { return chunk_[i / kChunk].figures[i % kChunk]; }

private:
  static constexpr int kPending = 0;
  static constexpr int kDone = 1;
  static constexpr int kFailed = 2;

  struct Chunk
  {
    std::vector<TargetFix> fixes;
    std::vector<Figures> figures;
    std::exception_ptr error;
    std::atomic<int> state{kPending};
  };

  // Computes the next chunk no thread has taken; false when none is left.
  bool claim();

  std::span<const Sighting> sightings_;
  SessionModels models_;
  bool calibrated_;
  SensorModel model_; // of a shot that reported nothing (unless the model varies with time)
  std::span<const ShotSigma> reported_;
  bool uncertainty_;
  std::size_t chunks_;
  std::unique_ptr<Chunk[]> chunk_;
  std::atomic<std::size_t> next_{0};
  std::jthread worker_; // last: it starts once the rest is built, and is joined first
};

} // namespace tnav::storage::detail
