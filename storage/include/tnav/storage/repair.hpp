#pragma once
/// @file
/// The project file's defence against objects planted in it (docs/user-guide.md, "The project
/// file"): a trigger, view or virtual table that neither tnav nor GDAL makes would run its own SQL
/// on tnav's writes, so `Project::open` refuses a file that holds one. `write_repaired_copy` is the
/// way out (`tnav repair FILE -o OUT`): a copy of the file without them.

#include <filesystem>
#include <string>
#include <vector>

namespace tnav::storage
{

/// An object of a project file's schema that neither tnav nor GDAL makes.
struct ForeignObject
{
  std::string type;  ///< "trigger", "view" or "virtual table"
  std::string name;
  std::string table; ///< the table a trigger is on (for a view or virtual table: its own name)
};

/// Writes a copy of `project` to `copy` (an empty or missing file, normally a temporary one that
/// the caller renames into place) without the objects `Project::open` refuses, and returns them.
/// The copy keeps everything else: tnav's rows, GDAL's R-tree indexes, other tables. It does not
/// undo what a removed trigger already did to the rows. Throws StorageError when `project` is not
/// a tnav project or the copy cannot be written, or when the copy still fails the checks of a
/// read-only `Project::open`.
std::vector<ForeignObject> write_repaired_copy(const std::filesystem::path& project, const std::filesystem::path& copy);

} // namespace tnav::storage
