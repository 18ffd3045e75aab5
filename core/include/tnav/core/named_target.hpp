#pragma once
/// @file
/// One named target from all its shots: static (adjusted from every shot, adjust.hpp) or moving
/// (its track, track.hpp, and its current position the latest smoothed fix). The motion is what
/// the user gave (the observation file's `motion` column, PTNAV's motion field, `shoot --moving`)
/// or, where nothing was given, the global test of the static adjustment at 99 %: static when the
/// shots agree with one point under their random errors, moving otherwise. Every front-end's
/// figures for a named target come from `estimate_target` (through the project file's `targets`
/// layer, which storage writes with it).

#include <tnav/core/adjust.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/track.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace tnav
{

/// One shot of a named target, as the estimate needs it.
struct TargetShot
{
  DerivedShot shot;
  std::int64_t setup = 0;       ///< the observer set-up (station) whose systematic errors it shares
  std::size_t line = 0;         ///< its line in its source, for the track's epochs
  std::optional<Motion> given;  ///< the motion given with the shot, if any
};

/// What became of one shot in its target's estimate.
enum class ShotUse
{
  used,    ///< in the static adjustment or the track
  blunder, ///< failed its test in the static adjustment and was left out
  gated,   ///< failed the track's gate
};

struct ShotOutcome
{
  Vector3 residual_enu = Vector3::Zero(); ///< shot minus the estimate (static: ENU at the estimate; moving: the track's epoch)
  double test = 0;                        ///< static: w_i (chi-square, 3 dof); moving: the innovation's NIS
  ShotUse use = ShotUse::used;
};

struct TargetEstimate
{
  Motion motion = Motion::static_target;
  bool motion_given = false;     ///< the user gave it (else decided by the global test)
  std::size_t shots = 0;
  std::size_t used = 0;          ///< shots in the estimate
  double first_time = 0;
  double last_time = 0;
  TargetFix fix;                 ///< the estimate (static) or the latest smoothed fix (moving)
  Covariance3 covariance = Covariance3::Zero(); ///< ENU at the estimate (square metres)
  TargetFigures figures;
  double chi_square = 0;         ///< the static adjustment's global statistic over all its used shots
  int dof = 0;
  double chi_square_limit = 0;
  std::vector<ShotOutcome> outcomes; ///< one per shot, in the order given
  std::optional<Track> track;        ///< a moving target's track (in the frame given)
  /// What a measure to another target needs (shot.hpp `difference_covariance`): its covariance and
  /// the set-ups' (and fixes') errors it shares.
  EstimateErrors errors;
};

/// The estimate of one named target from its shots (any order; at least one). One shot: that
/// shot's own target, covariance and figures (shot.hpp), exactly. A moving target's track runs in
/// `frame` (the session's); two shots at one time cannot be a track, and such a target is taken
/// as static.
[[nodiscard]] TargetEstimate estimate_target(std::span<const TargetShot> shots, const LocalFrame& frame,
  const AdjustOptions& adjust = {}, const TrackOptions& track = {});

} // namespace tnav
