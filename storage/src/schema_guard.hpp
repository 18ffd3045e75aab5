#pragma once
/// @file
/// Private to tnav_storage: the check `Project::open` runs on a file's schema before anything reads
/// or writes tnav's tables (tnav/storage/repair.hpp says why).

#include "sqlite.hpp"

#include <tnav/storage/repair.hpp>

#include <string>
#include <vector>

namespace tnav::storage::detail
{

/// The triggers, views and virtual tables of `db`'s schema that neither tnav nor GDAL makes, in
/// sqlite_master order. Accepted: tnav's own `observations_immutable`; for each row of
/// `gpkg_extensions` with extension `gpkg_rtree_index` on (T, C), the R-tree `rtree_T_C` and the
/// triggers GDAL and the GeoPackage specification name `rtree_T_C_{insert, update1..update7,
/// delete}` on T, whose statements write to that R-tree alone; GDAL's `trigger_insert_feature_count_T`
/// and `trigger_delete_feature_count_T` on T when `gpkg_ogr_contents` exists. Everything else
/// (any other trigger, any view, any other virtual table) is foreign.
[[nodiscard]] std::vector<ForeignObject> foreign_objects(const Connection& db);

/// Turns `trusted_schema` off for `db` (SQL functions and virtual tables that the schema uses must
/// be innocuous), then checks that tnav's tables are all there (else "not a tnav project") and that
/// no object is foreign (else a StorageError naming them and `tnav repair`). `file` names the file
/// in messages.
void guard_schema(Connection& db, const std::string& file);

} // namespace tnav::storage::detail
