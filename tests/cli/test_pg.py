"""tnav push and tnav pull against a throwaway PostgreSQL server with PostGIS.

The server is the test's own: initdb in a temporary folder, listening only on a Unix socket in
that folder (listen_addresses='', no TCP), run as the postgres user when the test runs as root,
stopped and removed at the end, also on failure. PostgreSQL and PostGIS are installed by
scripts/install-deps.sh, so their absence fails the test. What a push wrote is read back with psql
(counts and checksums of every table, the geometry columns, keys and spatial indexes) and with
GDAL's PostgreSQL driver (ogrinfo) as an independent client; what a pull writes is compared with
the pushed file's own `targets --json`, `targets --shots --json` and `sessions --json`.
"""

import json
import os
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

from projectdata import OBS_HEADER, ProjectCase, observation_rows, write_csv
from tnavcli import TNAV, run

PGBIN = "/usr/lib/postgresql/15/bin"
TABLES = ("sessions", "calibrations", "observations", "deletions", "reference_points", "observer_positions", "shots",
          "targets", "tracks", "stations")


class Server:
    """A PostgreSQL server in a temporary folder, on a Unix socket there only."""

    def __init__(self):
        for program in (os.path.join(PGBIN, "initdb"), os.path.join(PGBIN, "pg_ctl"), shutil.which("psql")):
            if not program or not os.path.exists(program):
                raise AssertionError(f"{program}: PostgreSQL 15 is not installed (scripts/install-deps.sh installs "
                                     "postgresql-15 and postgresql-15-postgis-3)")
        self.dir = tempfile.mkdtemp(prefix="tnav_pg_")
        self.data = os.path.join(self.dir, "data")
        self.started = False
        self.as_user = []
        if os.geteuid() == 0:
            # initdb refuses root; the folder itself must be the server user's.
            shutil.chown(self.dir, "postgres", "postgres")
            self.as_user = ["runuser", "-u", "postgres", "--"]
        self.sh(os.path.join(PGBIN, "initdb"), "-D", self.data, "-A", "trust", "-U", "postgres", "-E", "UTF8",
                "--locale=C.UTF-8", "--no-sync")
        self.sh(os.path.join(PGBIN, "pg_ctl"), "-D", self.data, "-l", os.path.join(self.dir, "log"), "-w", "-o",
                f"-c listen_addresses='' -k {self.dir} -c fsync=off -c max_connections=40", "start")
        self.started = True
        self.conninfo = f"host={self.dir} dbname=postgres user=postgres"
        self.psql("CREATE EXTENSION postgis")

    def sh(self, *args):
        proc = subprocess.run([*self.as_user, *args], capture_output=True, text=True, timeout=60)
        if proc.returncode != 0:
            raise AssertionError(f"{' '.join(args)}: {proc.stdout}{proc.stderr}")
        return proc.stdout

    def psql(self, sql):
        """The rows of a query, each a list of text."""
        proc = subprocess.run(["psql", "-X", "-q", "-A", "-t", "-F", "\t", "-v", "ON_ERROR_STOP=1", "-h", self.dir,
                               "-U", "postgres", "-d", "postgres", "-c", sql], capture_output=True, text=True,
                              timeout=60)
        if proc.returncode != 0:
            raise AssertionError(f"psql {sql}: {proc.stderr}")
        return [line.split("\t") for line in proc.stdout.splitlines() if line]

    def stop(self):
        if self.started:
            subprocess.run([*self.as_user, os.path.join(PGBIN, "pg_ctl"), "-D", self.data, "-m", "immediate", "-w",
                            "stop"], capture_output=True, timeout=60)
        shutil.rmtree(self.dir, True)


def file_count(gpkg, table):
    db = sqlite3.connect(gpkg)
    try:
        return db.execute(f"SELECT count(*) FROM {table}").fetchone()[0]
    finally:
        db.close()


def file_hash(path):
    with open(path, "rb") as f:
        return hash(f.read())


class PushPullTest(ProjectCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="tnav_pg_demo_")
        cls.addClassCleanup(shutil.rmtree, cls.work, True)
        cls.server = Server()
        cls.addClassCleanup(cls.server.stop)
        cls.pg = "PG:" + cls.server.conninfo
        cls.demos = {}

    def make_demos(self, seeds):
        """The demo surveys of `seeds` not made yet, side by side (each once for the class)."""
        jobs = {seed: subprocess.Popen([TNAV, "demo", "--out", os.path.join(self.work, f"demo{seed}"), "--no-pictures",
                                        "--seed", str(seed)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                       text=True) for seed in seeds if seed not in self.demos}
        for seed, job in jobs.items():
            _, err = job.communicate(timeout=120)
            self.assertEqual(job.returncode, 0, err)
            self.demos[seed] = os.path.join(self.work, f"demo{seed}", "demo.gpkg")

    def demo_copy(self, name, seed=1):
        """A copy of the demo survey of `seed`: a project of its own."""
        self.make_demos([seed])
        gpkg = self.path(name)
        shutil.copy(self.demos[seed], gpkg)
        return gpkg

    def push(self, gpkg, *args):
        return json.loads(run("push", gpkg, self.pg, *args, "--json").stdout)

    def count(self, schema, table, project):
        return int(self.server.psql(f"SELECT count(*) FROM {schema}.{table} WHERE project_id = '{project}'")[0][0])

    def checksums(self, schema):
        """Each table's row count and the md5 of its rows, in a stable order."""
        return {t: tuple(self.server.psql(f"SELECT count(*), md5(coalesce(string_agg(x::text, '|' ORDER BY x::text), "
                                          f"'')) FROM {schema}.{t} x")[0]) for t in TABLES + ("projects",)}

    def test_round_trip_idempotent_push_and_gdal(self):
        gpkg = self.demo_copy("unitA.gpkg")
        run("delete", gpkg, "T03", "--note", "behind the mast")
        run("rename", gpkg, "T04", "tower")
        first = self.push(gpkg)  # the default schema, tnav
        project = first["project_id"]
        self.assertTrue(first["changed"])
        self.assertEqual(sorted(first["tables"]), sorted(TABLES))
        for table, n in first["tables"].items():
            self.assertEqual(n["rows"], file_count(gpkg, table), table)
            self.assertEqual(n["written"], n["rows"], table)
            self.assertEqual(self.count("tnav", table, project), n["rows"], table)
        self.assertGreater(first["tables"]["shots"]["rows"], 60)
        self.assertEqual(first["tables"]["deletions"]["rows"], 1)
        # Pushed twice: nothing written, every table's rows as they were.
        before = self.checksums("tnav")
        again = self.push(gpkg)
        self.assertEqual(again["project_id"], project)
        self.assertFalse(again["changed"])
        self.assertTrue(all(n["written"] == 0 and n["removed"] == 0 for n in again["tables"].values()), again)
        self.assertEqual(self.checksums("tnav"), before)
        # QGIS-ready: PostGIS's own catalogue, the keys and the GiST indexes.
        geometry = {r[0]: r[1:] for r in self.server.psql(
            "SELECT f_table_name, type, coord_dimension, srid FROM geometry_columns WHERE f_table_schema = 'tnav'")}
        for table in ("targets", "shots", "stations", "reference_points", "observer_positions"):
            self.assertEqual(geometry[table], ["POINT", "3", "4979"], table)
        self.assertEqual(geometry["tracks"], ["LINESTRING", "3", "4979"])
        indexed = {r[0] for r in self.server.psql(
            "SELECT tablename FROM pg_indexes WHERE schemaname = 'tnav' AND indexdef LIKE '%USING gist%'")}
        self.assertEqual(indexed, set(geometry))
        keyed = {r[0] for r in self.server.psql(
            "SELECT table_name FROM information_schema.table_constraints WHERE table_schema = 'tnav' "
            "AND constraint_type = 'PRIMARY KEY'")}
        self.assertEqual(keyed, set(TABLES) | {"projects"})
        # A target's point is where the file has it.
        own = {t["name"]: t for t in self.targets_json(gpkg)}
        lon, lat, h = map(float, self.server.psql(
            f"SELECT ST_X(geom), ST_Y(geom), ST_Z(geom) FROM tnav.targets WHERE project_id = '{project}' "
            "AND name = 'tower'")[0])
        self.assertEqual((lat, lon, h), (own["tower"]["lat"], own["tower"]["lon"], own["tower"]["h"]))
        self.assertEqual(self.count("tnav", "targets", project), len(own))
        # GDAL's PostgreSQL driver, an independent client, lists the layers with their types and SRID.
        listing = subprocess.run(["ogrinfo", "-ro", f"{self.pg} schemas=tnav"], capture_output=True, text=True,
                                 timeout=60)
        self.assertEqual(listing.returncode, 0, listing.stderr)
        for table in ("targets", "shots", "stations", "reference_points"):
            self.assertRegex(listing.stdout, rf"\b{table} \(3D Point\)")
        self.assertRegex(listing.stdout, r"\btracks \(3D Line String\)")
        summary = subprocess.run(["ogrinfo", "-ro", "-so", f"{self.pg} schemas=tnav", "targets"], capture_output=True,
                                 text=True, timeout=60)
        self.assertEqual(summary.returncode, 0, summary.stderr)
        self.assertIn("Geometry: 3D Point", summary.stdout)
        self.assertIn(f"Feature Count: {len(own)}", summary.stdout)
        self.assertRegex(summary.stdout, r'ID\["EPSG",4979\]')
        # Back into a new file (the one session by name): the same targets, shots and figures, byte
        # for byte.
        out = self.path("pulled.gpkg")
        report = json.loads(run("pull", self.pg, out, "--session", "demo", "--json").stdout)
        self.assertTrue(report["changed"])
        self.assertEqual([(s["session"], s["as"], s["action"]) for s in report["sessions"]],
                         [("demo", "demo", "added")])
        for args in ([], ["--shots"]):
            self.assertEqual(run("targets", out, *args, "--json").stdout, run("targets", gpkg, *args, "--json").stdout,
                             args)
        self.assertEqual(run("sessions", out, "--json").stdout, run("sessions", gpkg, "--json").stdout)
        self.validate(out)
        # Pulled again: nothing new, the file not rewritten.
        stamp = (os.stat(out).st_mtime_ns, file_hash(out))
        self.assertIn("nothing new", run("pull", self.pg, out).stdout)
        self.assertEqual((os.stat(out).st_mtime_ns, file_hash(out)), stamp)
        # A target renamed after the push: the next push removes the old name's feature.
        run("rename", gpkg, "tower", "mast2")
        third = self.push(gpkg)
        self.assertEqual(third["tables"]["targets"]["removed"], 1)
        self.assertEqual(third["tables"]["targets"]["written"], 1)
        self.assertEqual(self.server.psql(f"SELECT name FROM tnav.targets WHERE project_id = '{project}' AND "
                                          "name IN ('tower', 'mast2')"), [["mast2"]])

    def test_concurrent_pushes_of_four_projects_lose_and_duplicate_nothing(self):
        schema = "units"  # new: the four pushes make it at once
        self.make_demos([1, 2, 3, 4])
        files = [self.demo_copy(f"unit{k}.gpkg", seed=k + 1) for k in range(4)]
        run("delete", files[1], "T02")
        jobs = [subprocess.Popen([TNAV, "push", f, self.pg, "--schema", schema, "--json"], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True) for f in files]
        results = [j.communicate(timeout=120) + (j.returncode,) for j in jobs]
        for out, err, code in results:
            self.assertEqual(code, 0, err)
        ids = [json.loads(out)["project_id"] for out, _, _ in results]
        self.assertEqual(len(set(ids)), 4)
        for f, pid in zip(files, ids):
            for table in TABLES:
                self.assertEqual(self.count(schema, table, pid), file_count(f, table), f"{f} {table}")
        for table in TABLES:
            total = int(self.server.psql(f"SELECT count(*) FROM {schema}.{table}")[0][0])
            self.assertEqual(total, sum(file_count(f, table) for f in files), table)
        # One project pulled by its id: its own targets (the four demos' reference points are not
        # within the merge's tolerance of each other, so they cannot be pulled into one file).
        one = self.path("unit2.gpkg")
        run("pull", self.pg, one, "--schema", schema, "--project", ids[2])
        self.assertEqual(run("targets", one, "--shots", "--json").stdout,
                         run("targets", files[2], "--shots", "--json").stdout)

    def test_bad_input_is_refused_and_nothing_is_half_written(self):
        gpkg = self.demo_copy("unitA.gpkg")
        self.push(gpkg, "--schema", "bad")
        before = self.checksums("bad")
        # An unreachable server: a socket folder with no server in it.
        nowhere = self.path("nowhere")
        os.mkdir(nowhere)
        proc = run("push", gpkg, f"PG:host={nowhere} dbname=postgres user=postgres", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("cannot connect", proc.stderr)
        self.assertIn(nowhere, proc.stderr)
        self.assertTrue(proc.stderr.startswith("tnav: error: "))
        out = self.path("out.gpkg")
        proc = run("pull", f"PG:host={nowhere} dbname=postgres user=postgres", out, check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("cannot connect", proc.stderr)
        # Not a PG: connection: a usage error.
        proc = run("push", gpkg, "host=/tmp dbname=postgres", check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("PG:CONNINFO", proc.stderr)
        # Not a project file.
        text = self.path("notes.gpkg")
        with open(text, "w") as f:
            f.write("not a project\n")
        proc = run("push", text, self.pg, "--schema", "bad", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("notes.gpkg", proc.stderr)
        proc = run("push", self.path("missing.gpkg"), self.pg, "--schema", "bad", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("missing.gpkg", proc.stderr)
        # An unknown session, schema or project: named, and OUT not made.
        proc = run("pull", self.pg, out, "--schema", "bad", "--session", "nope", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("'nope'", proc.stderr)
        self.assertIn("'demo'", proc.stderr)  # what there is
        proc = run("pull", self.pg, out, "--schema", "nothere", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("nothere", proc.stderr)
        proc = run("pull", self.pg, out, "--schema", "bad", "--project", "0000", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("0000", proc.stderr)
        # A copy of the project surveyed on its own: refused, nothing written.
        copy = self.path("copy.gpkg")
        shutil.copy(gpkg, copy)
        for f, seed in ((gpkg, 1), (copy, 2)):
            write_csv(self.path("x.csv"), OBS_HEADER, observation_rows(3, seed=seed, prefix="X"))
            run("import", f, self.path("x.csv"), "--session", "extra")
        self.push(gpkg, "--schema", "bad")
        after_a = self.checksums("bad")
        proc = run("push", copy, self.pg, "--schema", "bad", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("differs", proc.stderr)
        self.assertIn("nothing was pushed", proc.stderr)
        self.assertEqual(self.checksums("bad"), after_a)
        self.assertNotEqual(after_a, before)
        # Nothing left beside OUT, and no OUT.
        self.assertFalse(os.path.exists(out))
        self.assertEqual(sorted(os.listdir(self.dir)),
                         sorted(["unitA.gpkg", "copy.gpkg", "notes.gpkg", "x.csv", "nowhere"]))


if __name__ == "__main__":
    unittest.main()
