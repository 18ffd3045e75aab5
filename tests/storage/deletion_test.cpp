// Deleting and restoring shots and sightings (schema 7): the observation stays as measured, the
// deletions log records each change, the named targets leave a deleted shot out and come back
// exactly on a restore.

#include "project_testing.hpp"

#include <tnav/core/error.hpp>
#include <tnav/storage/project.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

namespace
{

using namespace tnav::storage::test_support;
using tnav::storage::NamedTarget;
using tnav::storage::TargetRow;

// T1 shot three times, T2 once, a sighting of R1.
std::vector<tnav::Sighting> three_shots_of_t1()
{
  return {sighting("T1", 30, 1000, 2), sighting("T2", 120, 850, 3),
    sighting("R1", 200, 400, 4, tnav::SightingKind::reference), sighting("T1", 30.01, 1000.4, 5),
    sighting("T1", 29.995, 999.8, 6)};
}

// Every column of the `targets` layer but its fid, a row a line, by name: what a restore must give back.
std::string targets_layer(const fs::path& file)
{
  RawDb db(file);
  return db.text("SELECT group_concat(row, char(10)) FROM (SELECT quote(hex(geom)) || ' ' || name || ' ' || motion || "
                 "' ' || shots || ' ' || used || ' ' || first_time || ' ' || last_time || ' ' || quote(lat) || ' ' || "
                 "quote(lon) || ' ' || quote(h) || ' ' || quote(e) || ' ' || quote(n) || ' ' || quote(u) || ' ' || "
                 "quote(ce90) || ' ' || quote(le90) || ' ' || quote(sep) || ' ' || quote(chi_square) || ' ' || dof AS "
                 "row FROM targets ORDER BY name)");
}

std::string shots_layer(const fs::path& file)
{
  RawDb db(file);
  return db.text("SELECT group_concat(row, char(10)) FROM (SELECT fid || ' ' || name || ' ' || quote(lat) || ' ' || "
                 "quote(residual_m) || ' ' || quote(test) || ' ' || quote(flag) AS row FROM shots ORDER BY fid)");
}

std::string observations_table(const fs::path& file)
{
  RawDb db(file);
  return db.text("SELECT group_concat(row, char(10)) FROM (SELECT id || ' ' || kind || ' ' || name || ' ' || "
                 "quote(time) || ' ' || quote(heading) || ' ' || quote(range) AS row FROM observations ORDER BY id)");
}

const NamedTarget& named(const std::vector<NamedTarget>& all, const std::string& name)
{
  const auto it = std::find_if(all.begin(), all.end(), [&](const NamedTarget& t) { return t.name == name; });
  EXPECT_NE(it, all.end()) << name;
  return *it;
}

std::int64_t observation_of(const Project& p, const std::string& name, std::size_t k)
{
  return p.sightings_named("s1", name).at(k).observation_id;
}

TEST_F(ProjectTest, ADeletedShotIsLeftOutAndARestoreGivesTheFiguresBackExactly)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(three_shots_of_t1(), references(), options());
  const std::vector<NamedTarget> before = p.named_targets("s1");
  const std::string layer_before = targets_layer(path("p.gpkg"));
  const std::string observations_before = observations_table(path("p.gpkg"));
  ASSERT_EQ(named(before, "T1").estimate.shots, 3U);

  const std::int64_t second = observation_of(p, "T1", 1);
  EXPECT_TRUE(p.set_deleted(second, true, "the beam hit the fence"));
  EXPECT_FALSE(p.set_deleted(second, true)) << "deleting a deleted shot writes nothing";

  // Left out of the named target (the layer and every query), kept as a flagged shot.
  const std::vector<NamedTarget> after = p.named_targets("s1");
  EXPECT_EQ(named(after, "T1").estimate.shots, 2U);
  EXPECT_NE(named(after, "T1").estimate.fix.geodetic.lat, named(before, "T1").estimate.fix.geodetic.lat);
  EXPECT_EQ(named(after, "T2").estimate.fix.geodetic.lat, named(before, "T2").estimate.fix.geodetic.lat);
  EXPECT_EQ(p.targets("s1").size(), 3U);
  const std::vector<TargetRow> all = p.targets("s1", false, true);
  ASSERT_EQ(all.size(), 4U);
  EXPECT_EQ(std::count_if(all.begin(), all.end(), [](const TargetRow& t) { return t.deleted; }), 1);
  EXPECT_TRUE(p.target(second)->deleted);
  {
    RawDb db(path("p.gpkg"));
    EXPECT_EQ(db.integer("SELECT shots FROM targets WHERE name = 'T1'"), 2);
    EXPECT_EQ(db.text("SELECT flag FROM shots WHERE observation_id = " + std::to_string(second)), "deleted");
    EXPECT_EQ(db.text("SELECT quote(residual_m) FROM shots WHERE observation_id = " + std::to_string(second)), "NULL");
    EXPECT_EQ(db.integer("SELECT count(*) FROM shots"), 4);
  }
  EXPECT_EQ(observations_table(path("p.gpkg")), observations_before) << "the observations are never changed";

  EXPECT_TRUE(p.set_deleted(second, false, "it was the mast after all"));
  const std::vector<NamedTarget> restored = p.named_targets("s1");
  ASSERT_EQ(restored.size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i)
  {
    const tnav::TargetEstimate& a = before[i].estimate;
    const tnav::TargetEstimate& b = restored[i].estimate;
    EXPECT_EQ(restored[i].name, before[i].name);
    EXPECT_EQ(b.shots, a.shots);
    EXPECT_EQ(b.fix.geodetic.lat, a.fix.geodetic.lat);
    EXPECT_EQ(b.fix.geodetic.lon, a.fix.geodetic.lon);
    EXPECT_EQ(b.fix.geodetic.h, a.fix.geodetic.h);
    EXPECT_EQ(b.figures.ce90, a.figures.ce90);
    EXPECT_EQ(b.figures.le90, a.figures.le90);
    EXPECT_EQ(b.figures.sep50, a.figures.sep50);
  }
  EXPECT_EQ(targets_layer(path("p.gpkg")), layer_before);
  EXPECT_EQ(p.targets("s1").size(), 4U);

  // The log: both changes, in order, with their notes and UTC times.
  const std::vector<tnav::storage::DeletionEntry> log = p.deletions("s1");
  ASSERT_EQ(log.size(), 2U);
  EXPECT_TRUE(log[0].deleted);
  EXPECT_FALSE(log[1].deleted);
  EXPECT_EQ(log[0].observation_id, second);
  EXPECT_EQ(log[0].note, "the beam hit the fence");
  EXPECT_EQ(log[1].note, "it was the mast after all");
  EXPECT_EQ(log[0].time.back(), 'Z');
  EXPECT_TRUE(p.check_integrity().ok);
}

TEST_F(ProjectTest, ANameShotOnceHasNoTargetWhileItsShotIsDeleted)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(three_shots_of_t1(), references(), options());
  const std::string layer_before = targets_layer(path("p.gpkg"));
  const std::string shots_before = shots_layer(path("p.gpkg"));
  const std::int64_t t2 = observation_of(p, "T2", 0);
  ASSERT_TRUE(p.set_deleted(t2, true));
  const auto names = [&] {
    std::vector<std::string> out;
    for (const NamedTarget& t : p.named_targets("s1"))
    {
      out.push_back(t.name);
    }
    return out;
  };
  EXPECT_EQ(names(), (std::vector<std::string>{"T1"}));
  // A recompute of the whole session (a calibration) keeps it out.
  tnav::Calibration cal;
  cal.heading_bias = 0.05;
  p.store_calibration("s1", "exact", cal, 0.01, "{}");
  EXPECT_EQ(names(), (std::vector<std::string>{"T1"}));
  {
    RawDb db(path("p.gpkg"));
    EXPECT_EQ(db.integer("SELECT count(*) FROM targets WHERE name = 'T2'"), 0);
    EXPECT_EQ(db.text("SELECT flag FROM shots WHERE name = 'T2'"), "deleted");
  }
  p.remove_calibration("s1");
  ASSERT_TRUE(p.set_deleted(t2, false));
  EXPECT_EQ(names(), (std::vector<std::string>{"T1", "T2"}));
  EXPECT_EQ(targets_layer(path("p.gpkg")), layer_before);
  EXPECT_EQ(shots_layer(path("p.gpkg")), shots_before);
}

TEST_F(ProjectTest, ADeletedReferenceSightingIsLeftOutOfTheObservations)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(three_shots_of_t1(), references(), options());
  const std::int64_t r1 = observation_of(p, "R1", 0);
  EXPECT_EQ(p.sighting(r1)->kind, tnav::SightingKind::reference);
  ASSERT_TRUE(p.set_deleted(r1, true));
  const auto references_in = [](const std::vector<tnav::Sighting>& all) {
    return std::count_if(
      all.begin(), all.end(), [](const tnav::Sighting& s) { return s.kind == tnav::SightingKind::reference; });
  };
  EXPECT_EQ(references_in(p.observations("s1")), 0);
  EXPECT_EQ(p.observations("s1").size(), 4U);
  EXPECT_EQ(references_in(p.observations("s1", true)), 1);
  EXPECT_EQ(p.named_targets("s1").size(), 2U) << "the targets do not change";
  ASSERT_TRUE(p.set_deleted(r1, false));
  EXPECT_EQ(references_in(p.observations("s1")), 1);
}

TEST_F(ProjectTest, DeletionsNameTheirObservationAndGoWithAnUndo)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(three_shots_of_t1(), references(), options());
  EXPECT_THROW((void)p.set_deleted(999, true), tnav::storage::StorageError);
  EXPECT_FALSE(p.sighting(999));
  const std::int64_t last = *p.last_observation_id("s1");
  ASSERT_TRUE(p.set_deleted(last, true));
  ASSERT_TRUE(p.remove_observation(last));
  EXPECT_TRUE(p.deletions("s1").empty());
  EXPECT_TRUE(p.check_integrity().ok);
  EXPECT_EQ(named(p.named_targets("s1"), "T1").estimate.shots, 2U);
  // A read-only open refuses the write.
  ASSERT_TRUE(p.set_deleted(observation_of(p, "T1", 0), true));
  const Project ro = Project::open(path("p.gpkg"), tnav::storage::OpenMode::read_only);
  EXPECT_THROW((void)const_cast<Project&>(ro).set_deleted(observation_of(ro, "T1", 0), false), tnav::Error);
  EXPECT_TRUE(ro.sightings_named("s1", "T1").front().deleted);
}

TEST_F(ProjectTest, ASixthSchemaFileMigratesWithoutDeletions)
{
  load_fixture(6, path("v6.gpkg"));
  std::vector<double> lat_before;
  {
    const Project ro = Project::open(path("v6.gpkg"), tnav::storage::OpenMode::read_only);
    EXPECT_EQ(ro.schema_version(), 6);
    EXPECT_TRUE(ro.deletions(std::nullopt).empty());
    EXPECT_EQ(ro.targets(std::nullopt).size(), 2U);
    EXPECT_FALSE(ro.sightings_named("s1", "T1").front().deleted);
    for (const NamedTarget& t : ro.named_targets(std::nullopt))
    {
      lat_before.push_back(t.estimate.fix.geodetic.lat);
    }
  }
  {
    Project p = Project::open(path("v6.gpkg"));
    EXPECT_EQ(p.schema_version(), tnav::storage::kSchemaVersion);
    std::vector<double> lat_after;
    for (const NamedTarget& t : p.named_targets(std::nullopt))
    {
      lat_after.push_back(t.estimate.fix.geodetic.lat);
    }
    EXPECT_EQ(lat_after, lat_before) << "nothing is recomputed";
    ASSERT_TRUE(p.set_deleted(observation_of(p, "T1", 0), true, "after the migration"));
    EXPECT_EQ(p.named_targets(std::nullopt).size(), 1U);
    EXPECT_TRUE(p.check_integrity().ok);
  }
  RawDb db(path("v6.gpkg"));
  EXPECT_EQ(db.text("SELECT data_type FROM gpkg_contents WHERE table_name = 'deletions'"), "attributes");
  EXPECT_EQ(db.integer("SELECT count(*) FROM deletions"), 1);
  EXPECT_FALSE(fs::exists(path("v6.gpkg.schema6.bak")));
  if (std::system("command -v ogrinfo > /dev/null 2>&1") == 0 && fs::exists("/usr/bin/python3"))
  {
    const std::string file = path("v6.gpkg").string();
    EXPECT_EQ(std::system(("/usr/bin/python3 -m osgeo_utils.samples.validate_gpkg '" + file + "'").c_str()), 0);
    EXPECT_EQ(std::system(("ogrinfo -ro -q '" + file + "' deletions > /dev/null").c_str()), 0);
  }
}

} // namespace
