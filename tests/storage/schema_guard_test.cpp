// The schema check of every open (storage/src/schema_guard.cpp): what tnav and GDAL make is
// accepted whatever its layout and quoting, anything else is named.

#include "schema_guard.hpp"

#include "project_testing.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace
{

using tnav::storage::Project;
using tnav::storage::test_support::error_of;
using tnav::storage::test_support::ProjectTest;
using tnav::storage::detail::Connection;

class SchemaGuard : public ProjectTest
{
protected:
  void SetUp() override
  {
    ProjectTest::SetUp();
    (void)Project::create(path("p.gpkg"));
    db_.emplace(path("p.gpkg").string(), SQLITE_OPEN_READWRITE);
  }

  Connection& db() { return *db_; }

  std::vector<std::string> foreign()
  {
    std::vector<std::string> names;
    for (const auto& o : tnav::storage::detail::foreign_objects(db()))
    {
      names.push_back(o.type + " " + o.name);
    }
    return names;
  }

  // tnav makes an R-tree on every feature layer: the tests that plant one of their own on
  // `targets` take tnav's away first.
  void without_tnavs_rtree()
  {
    for (const char* t : {"insert", "update1", "update2", "update3", "update4", "delete"})
    {
      db().exec(std::string("DROP TRIGGER \"rtree_targets_geom_") + t + "\"");
    }
    db().exec("DROP TABLE rtree_targets_geom; DELETE FROM gpkg_extensions WHERE table_name = 'targets' AND "
              "extension_name = 'gpkg_rtree_index'");
  }

  void rtree(const std::string& table = "targets")
  {
    db().exec("INSERT INTO gpkg_extensions VALUES ('" + table + "', 'geom', 'gpkg_rtree_index', "
              "'http://www.geopackage.org/spec120/#extension_rtree', 'write-only');"
              "CREATE VIRTUAL TABLE \"rtree_" + table + "_geom\" USING rtree(id, minx, maxx, miny, maxy)");
  }

  std::optional<Connection> db_;
};

TEST_F(SchemaGuard, AFreshProjectHasNothingForeign)
{
  EXPECT_EQ(foreign(), std::vector<std::string>{});
}

// GDAL 3.6's triggers, as sqlite_master holds them after CreateSpatialIndex.
TEST_F(SchemaGuard, AcceptsGdalsRtreeTriggers)
{
  without_tnavs_rtree();
  rtree();
  db().exec(R"(CREATE TRIGGER "rtree_targets_geom_insert" AFTER INSERT ON "targets" WHEN (new."geom" NOT NULL AND NOT ST_IsEmpty(NEW."geom")) BEGIN INSERT OR REPLACE INTO "rtree_targets_geom" VALUES (NEW."fid",ST_MinX(NEW."geom"), ST_MaxX(NEW."geom"),ST_MinY(NEW."geom"), ST_MaxY(NEW."geom")); END;
CREATE TRIGGER "rtree_targets_geom_update2" AFTER UPDATE OF "geom" ON "targets" WHEN OLD."fid" = NEW."fid" AND (NEW."geom" ISNULL OR ST_IsEmpty(NEW."geom")) BEGIN DELETE FROM "rtree_targets_geom" WHERE id = OLD."fid"; END;
CREATE TRIGGER "rtree_targets_geom_update4" AFTER UPDATE ON "targets" WHEN OLD."fid" != NEW."fid" AND (NEW."geom" ISNULL OR ST_IsEmpty(NEW."geom")) BEGIN DELETE FROM "rtree_targets_geom" WHERE id IN (OLD."fid", NEW."fid"); END;
CREATE TRIGGER "rtree_targets_geom_delete" AFTER DELETE ON "targets" WHEN old."geom" NOT NULL BEGIN DELETE FROM "rtree_targets_geom" WHERE id = OLD."fid"; END)");
  // The specification's update7, laid out as it prints it.
  db().exec("CREATE TRIGGER rtree_targets_geom_update7 AFTER UPDATE OF geom ON targets\n"
            "  WHEN OLD.fid = NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom))\n"
            "  AND (OLD.geom NOTNULL AND NOT ST_IsEmpty(OLD.geom))\nBEGIN\n"
            "  UPDATE rtree_targets_geom SET minx = ST_MinX(NEW.geom), maxx = ST_MaxX(NEW.geom),\n"
            "    miny = ST_MinY(NEW.geom), maxy = ST_MaxY(NEW.geom) WHERE id = NEW.fid;\nEND;");
  EXPECT_EQ(foreign(), std::vector<std::string>{});
}

TEST_F(SchemaGuard, RefusesTriggersDressedAsRtreeOnes)
{
  without_tnavs_rtree();
  // No gpkg_extensions row: the name alone is not enough.
  db().exec("CREATE VIRTUAL TABLE rtree_targets_geom USING rtree(id, minx, maxx, miny, maxy);"
            "CREATE TRIGGER rtree_targets_geom_delete AFTER DELETE ON targets BEGIN "
            "DELETE FROM rtree_targets_geom WHERE id = OLD.fid; END");
  EXPECT_EQ(foreign(), (std::vector<std::string>{"virtual table rtree_targets_geom", "trigger rtree_targets_geom_delete"}));
  db().exec("DROP TRIGGER rtree_targets_geom_delete; DROP TABLE rtree_targets_geom");
  rtree();
  const std::vector<std::string> bodies = {
    "DELETE FROM rtree_targets_geom WHERE id = (SELECT max(fid) FROM targets)", // a query
    "DELETE FROM targets WHERE fid = OLD.fid",                                   // the table itself
    "DELETE FROM sessions WHERE id = OLD.session_id",                            // another table
    "DELETE FROM rtree_targets_geom WHERE id = abs(OLD.fid)",                     // another function
    "DELETE FROM rtree_targets_geom WHERE id = 1",                                // a literal
  };
  for (const std::string& body : bodies)
  {
    db().exec("CREATE TRIGGER rtree_targets_geom_delete AFTER DELETE ON targets BEGIN " + body + "; END");
    EXPECT_EQ(foreign(), std::vector<std::string>{"trigger rtree_targets_geom_delete"}) << body;
    db().exec("DROP TRIGGER rtree_targets_geom_delete");
  }
  // On another table than its name says.
  db().exec("CREATE TRIGGER rtree_targets_geom_insert AFTER INSERT ON sessions BEGIN "
            "DELETE FROM rtree_targets_geom WHERE id = NEW.id; END");
  EXPECT_EQ(foreign(), std::vector<std::string>{"trigger rtree_targets_geom_insert"});
}

TEST_F(SchemaGuard, TnavsOwnTriggerOnlyWithItsOwnBody)
{
  db().exec("DROP TRIGGER observations_immutable;"
            "CREATE TRIGGER observations_immutable BEFORE UPDATE ON observations BEGIN "
            "UPDATE targets SET name = 'x'; END");
  EXPECT_EQ(foreign(), std::vector<std::string>{"trigger observations_immutable"});
}

TEST_F(SchemaGuard, GdalsFeatureCountTriggersWithItsTable)
{
  const std::string triggers =
    "CREATE TRIGGER \"trigger_insert_feature_count_targets\" AFTER INSERT ON \"targets\" BEGIN UPDATE "
    "gpkg_ogr_contents SET feature_count = feature_count + 1 WHERE lower(table_name) = lower('targets'); END;"
    "CREATE TRIGGER \"trigger_delete_feature_count_targets\" AFTER DELETE ON \"targets\" BEGIN UPDATE "
    "gpkg_ogr_contents SET feature_count = feature_count - 1 WHERE lower(table_name) = lower('targets'); END;";
  db().exec(triggers);
  EXPECT_EQ(foreign().size(), 2U) << "without gpkg_ogr_contents they are no GDAL's";
  db().exec("CREATE TABLE gpkg_ogr_contents (table_name TEXT NOT NULL PRIMARY KEY, feature_count INTEGER DEFAULT NULL)");
  EXPECT_EQ(foreign(), std::vector<std::string>{});
}

TEST_F(SchemaGuard, OpenRefusesAndNamesEveryObject)
{
  db().exec("CREATE VIEW v AS SELECT 1; CREATE TRIGGER t AFTER INSERT ON sessions BEGIN SELECT 1; END");
  db_.reset();
  const std::string message = error_of([&] { (void)Project::open(path("p.gpkg"), tnav::storage::OpenMode::read_only); });
  EXPECT_NE(message.find("view 'v'"), std::string::npos) << message;
  EXPECT_NE(message.find("trigger 't' on 'sessions'"), std::string::npos) << message;
  EXPECT_NE(message.find("tnav repair"), std::string::npos) << message;
  const auto removed = tnav::storage::write_repaired_copy(path("p.gpkg"), path("q.gpkg"));
  EXPECT_EQ(removed.size(), 2U);
  EXPECT_NO_THROW((void)Project::open(path("q.gpkg")));
}

} // namespace
