#pragma once
/// @file
/// Private to tnav_storage: how `Project::create` makes a new file without ever leaving a
/// half-made one under its name.

#include <filesystem>

namespace tnav::storage::detail
{

/// Creates an empty file beside `file` (the same folder, `FILE.new.XXXXXX`, O_EXCL, mode 0666 less
/// the umask) and returns its path. Throws StorageError naming `file` when the folder does not
/// exist or is not writable.
[[nodiscard]] std::filesystem::path create_beside(const std::filesystem::path& file);

/// Renames `built` to `file` unless `file` exists (then `built` is removed and a StorageError says
/// so), and syncs the folder so that the rename is durable.
void rename_into_place(const std::filesystem::path& built, const std::filesystem::path& file);

} // namespace tnav::storage::detail
