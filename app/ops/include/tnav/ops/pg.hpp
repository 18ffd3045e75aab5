#pragma once
/// @file
/// `tnav push` and `tnav pull`: a project's sessions in a PostgreSQL/PostGIS schema (libpq).
///
/// Each table of the project file that is pushed (sessions, observations, calibrations,
/// deletions, reference_points, observer_positions, shots, targets, tracks, stations) has a table
/// of the same name and columns in the schema, plus `project_id` (the project file's id,
/// `Project::project_id`), so that the rows of two projects never meet; geometries are PostGIS
/// `geometry(PointZ, 4979)` and `geometry(LineStringZ, 4979)` with a GiST index; the primary key
/// is `project_id` with the row's key in its project (its id for what was measured and stored,
/// its observation, name or station for the derived layers). `projects` lists the projects pushed.

#include <tnav/storage/merge.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tnav::ops
{

/// The PostgreSQL schema push and pull use unless told otherwise.
inline constexpr std::string_view kPgSchema = "tnav";

/// What a push did to one table.
struct PushedTable
{
  std::string table;
  std::int64_t rows = 0;    ///< the file's rows
  std::int64_t written = 0; ///< rows inserted or changed in the database
  std::int64_t removed = 0; ///< rows of the project the file no longer has
};

struct PushReport
{
  std::string project_id;
  std::vector<PushedTable> tables;
  /// Whether the push wrote anything (false: the database held the project as the file has it).
  [[nodiscard]] bool changed() const;
};

/// Upserts the project `file` into `target` (`PG:CONNINFO`: libpq's connection string or URI
/// after `PG:`), schema `schema`: the schema, its tables and indexes (and PostGIS, when the role
/// may) made first when missing, under an advisory lock so that first pushes at once do not race;
/// then the project in one transaction, under an advisory lock of its id: each table's rows sent
/// by COPY, inserted or updated where they differ, and the project's rows the file no longer has
/// removed, so that the database holds the project as the file has it and a second push writes
/// nothing. Refuses, writing nothing, when an observation stored under the project's id differs
/// from the file's (a copy of the project surveyed on its own). A file of an older schema is
/// migrated first, and one made before tnav kept a project id is given one.
PushReport push_project(
  const std::filesystem::path& file, const std::string& target, const std::string& schema = std::string(kPgSchema));

struct PullOptions
{
  std::string schema{kPgSchema};
  std::optional<std::string> session; ///< only the sessions of this name
  std::optional<std::string> project; ///< only this project id
};

/// Reads the sessions pushed to `source` (`PG:CONNINFO`) back, in one read-only snapshot, and
/// merges them into `out` as `tnav merge` merges files (ops `merge_sources`: new or existing,
/// atomic, idempotent, the derived layers recomputed), each project as one source named by the
/// file it was pushed from. The rows of each project go through a project file of their own in a
/// temporary folder (storage `write_tables`), which `Project::record` reads, so a pulled session
/// is the one `merge` would copy from the pushed file. Throws Error when there is nothing to pull
/// (no such schema, project or session), naming what exists.
storage::MergePlan pull_projects(const std::string& source, const std::filesystem::path& out, const PullOptions& options);

} // namespace tnav::ops
