#pragma once
/// @file
/// `tnav merge`: field units' project files joined into one, written safely (`write_file`).

#include <tnav/storage/merge.hpp>

#include <filesystem>
#include <span>

namespace tnav::ops
{

/// Merges the sessions of `inputs`, in order, into `out` (an existing project, which is then read
/// and replaced, or a new file): every input is opened and the whole merge planned
/// (storage `plan_merge`: its refusals) before anything is written; the merged project is built in
/// a temporary file beside `out` (a copy of it, or a new project) and renamed over it only when
/// all of it is written, so on any error `out` is as it was. When nothing would change (every
/// session already there, whole) `out` is not written at all. Returns the plan it carried out.
storage::MergePlan merge_files(const std::filesystem::path& out, std::span<const std::filesystem::path> inputs);

/// As merge_files, of sessions already read (`tnav pull`): planned against `out` and written the
/// same way.
storage::MergePlan merge_sources(const std::filesystem::path& out, std::span<const storage::MergeSource> sources);

} // namespace tnav::ops
