#pragma once
/// @file
/// Joining the sessions of several project files into one (`tnav merge`): what a merge will do
/// (`plan_merge`, every check and refusal before anything is written) and doing it
/// (`apply_merge`). Sessions are kept apart: each is copied whole (`Project::record`,
/// `Project::write_record`) and its derived layers are recomputed in the project it is written to.

#include <tnav/storage/project.hpp>

#include <array>
#include <optional>
#include <cstdint>
#include <string_view>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace tnav::storage
{

/// Reference points of one name in sessions of different files are one point when they are
/// within this distance of each other (metres, between their ECEF positions); further apart a
/// merge refuses them.
inline constexpr double kReferenceMatchTolerance = 0.05;

/// A 64-bit hash of a session's observations (FNV-1a over each one's kind, name, the eight
/// measured values, the motion, the station label and the reported sigmas, in order): two
/// sessions with the same fingerprint and count hold the same observations. Sources, line
/// numbers, renames, calibrations and deletions are not part of it.
[[nodiscard]] std::uint64_t fingerprint(const SessionRecord& record);

/// What is merged from one place: every session of a project file (`source_of`), or of a
/// project pushed to a database (`tnav pull`).
struct MergeSource
{
  std::string file; ///< as messages name it
  std::string stem; ///< what a session whose name is taken is prefixed with (`STEM/NAME`)
  std::vector<SessionRecord> sessions;
  std::optional<ProjectCrs> crs; ///< its project CRS (Project::crs), none when it has none
};

/// Every session of `project`, named as `file` (its stem: the file name without extension).
[[nodiscard]] MergeSource source_of(const Project& project, const std::filesystem::path& file);

/// What a merge does with one session of an input.
struct MergeAction
{
  enum class Kind
  {
    add,    ///< a new session `as`
    extend, ///< the same observations as session `as`: its missing calibrations and deletions added
    same,   ///< already there, whole: nothing to do
  };
  Kind kind = Kind::add;
  std::string file;  ///< the input it comes from
  std::string from;  ///< its name there
  std::string as;    ///< its name in the merged file
  std::size_t observations = 0;
  std::size_t calibrations = 0; ///< added (all of them for a new session)
  std::size_t deletions = 0;    ///< log entries added
  SessionRecord record;
};

/// What `merge` and `pull` print for an action: "added", "extended" or "already there".
[[nodiscard]] constexpr std::string_view action_name(MergeAction::Kind kind)
{
  switch (kind)
  {
  case MergeAction::Kind::add:
    return "added";
  case MergeAction::Kind::extend:
    return "extended";
  case MergeAction::Kind::same:
    return "already there";
  }
  return "?";
}

/// A reference point name found in sessions of different files within kReferenceMatchTolerance.
struct MatchedReference
{
  std::string name;
  std::string file;     ///< the input of the session being added
  std::string other;    ///< the file of the session it matched (the output's own, or an earlier input)
  double distance_m = 0;
};

/// An input whose project CRS is not the one the merged file keeps.
struct CrsDisagreement
{
  std::string file;  ///< the input
  std::string code;  ///< its CRS
  std::string kept;  ///< the merged file's CRS
  std::string other; ///< the file that CRS comes from (the output itself, or an earlier input)
};

struct MergePlan
{
  std::vector<MergeAction> actions;
  std::vector<MatchedReference> matched;
  /// The project CRS the merged file gets when it has none yet: the first input's that has one
  /// (none: the output's own stays, or there is none).
  std::optional<ProjectCrs> crs;
  /// The inputs whose project CRS differs from the one kept (the output's own, else the first
  /// input's): merged all the same, their sessions shown in the kept CRS.
  std::vector<CrsDisagreement> crs_disagreements;
  /// Whether applying it writes anything (false: every session is already there, whole).
  [[nodiscard]] bool changes() const;
};

/// What merging `inputs`, in order, into `out` (none: a new, empty file named `out_file`) does.
/// A session of an input whose observations a session of the output (or one added earlier in
/// the merge) already holds (`fingerprint`) is that session (`same` or `extend`); any other is
/// added under its own name, or `STEM/NAME` when the name is taken (STEM: the input's file name
/// without its extension), or `STEM/NAME#2`, `#3`... Throws Error, naming both files, the
/// sessions and the distance, when a reference point of a session to add has the name of one of
/// a session from another file more than kReferenceMatchTolerance away. The project CRS: the
/// output's own when it has one, else the first input's that has one (`MergePlan::crs`); an input
/// with another is a `crs_disagreements` entry, not a refusal. Reads only.
[[nodiscard]] MergePlan plan_merge(
  const Project* out, const std::filesystem::path& out_file, std::span<const MergeSource> inputs);

/// Writes `plan` into `out` (opened read-write): `write_record` of each added session,
/// `extend_record` of each extended one, and `set_crs` of `plan.crs`.
void apply_merge(Project& out, const MergePlan& plan);

/// The names of the sensor model's 14 columns of `sessions` and `calibrations` (schema 3) and of
/// the reported sigmas' 5 of `observations` (schema 4), in the order of `sensor_model_of_columns`
/// and of ShotSigma's members: for a copy of the tables elsewhere (`tnav push`, `pull`).
[[nodiscard]] std::span<const std::string_view> sensor_model_columns();
[[nodiscard]] std::span<const std::string_view> reported_sigma_columns();
[[nodiscard]] SensorModel sensor_model_of_columns(const std::array<double, 14>& values);

} // namespace tnav::storage
