#include <tnav/ops/ground.hpp>
#include <tnav/ops/merge.hpp>
#include <tnav/ops/write_file.hpp>

#include <fmt/format.h>

#include <optional>
#include <system_error>
#include <vector>

namespace tnav::ops
{
namespace
{

bool remembers(const storage::ProjectGround& g)
{
  return !g.terrain.empty() || !g.imagery.empty();
}

// `ground`: the rasters an input remembers, for an output that remembers none.
storage::MergePlan merge_into(const std::filesystem::path& out, std::span<const storage::MergeSource> sources,
  std::span<const KeptFile> keep, const std::optional<storage::ProjectGround>& ground = std::nullopt)
{
  std::error_code ec;
  const bool exists = std::filesystem::exists(out, ec);
  check_output(out, keep);
  storage::MergePlan plan;
  {
    std::optional<storage::Project> current;
    if (exists)
    {
      current.emplace(storage::Project::open(out, storage::OpenMode::read_only));
    }
    plan = storage::plan_merge(current ? &*current : nullptr, out, sources);
  }
  if (exists && !plan.changes())
  {
    return plan;
  }
  write_file(
    out,
    [&](PendingFile& pending) {
      const std::filesystem::path& building = pending.path();
      if (exists)
      {
        storage::Project::open(out, storage::OpenMode::read_only).copy_to(building);
      }
      else
      {
        // Project::create makes a file of its own name only.
        std::filesystem::remove(building);
        (void)storage::Project::create(building);
      }
      storage::Project merged = storage::Project::open(building, storage::OpenMode::read_write);
      storage::apply_merge(merged, plan);
      if (ground && !remembers(merged.ground()))
      {
        merged.set_ground(*ground);
      }
      const storage::IntegrityReport check = merged.check_integrity();
      if (!check.ok)
      {
        throw storage::StorageError(fmt::format("{}: the merged project fails its integrity check ({}); nothing "
                                                "was written",
          out.string(), check.problems.empty() ? std::string("?") : check.problems.front()));
      }
    },
    keep);
  return plan;
}

} // namespace

storage::MergePlan merge_files(const std::filesystem::path& out, std::span<const std::filesystem::path> inputs)
{
  std::error_code ec;
  const bool exists = std::filesystem::exists(out, ec);
  std::vector<storage::MergeSource> sources;
  std::vector<KeptFile> keep;
  // The rasters of the first input that remembers any, for an output that remembers none.
  std::optional<storage::ProjectGround> ground;
  for (const std::filesystem::path& file : inputs)
  {
    // A file that is not a GeoPackage, or not a tnav project, is refused here, by its name.
    const storage::Project project = storage::Project::open(file, storage::OpenMode::read_only);
    sources.push_back(storage::source_of(project, file));
    if (!ground && remembers(project.ground()))
    {
      ground = moved_ground(project, out);
    }
    if (!(exists && std::filesystem::equivalent(file, out, ec)))
    {
      keep.push_back({file, "an input of the merge"});
    }
  }
  return merge_into(out, sources, keep, ground);
}

storage::MergePlan merge_sources(const std::filesystem::path& out, std::span<const storage::MergeSource> sources)
{
  return merge_into(out, sources, {});
}

} // namespace tnav::ops
