"""The cases a hostile or careless user found (nothing lost, nothing planted), one test each,
named for the case: outputs that could destroy the project or a device, temporary files, objects
planted in the project file, standard output errors, bad values let in at the door, and the
messages. Each test failed before its case was fixed."""

import glob
import json
import os
import sqlite3
import stat
import subprocess
import threading
import time
import unittest

from projectdata import HAVE_GDAL, OBS_HEADER, ProjectCase, gdal, observation_rows, write_csv
from tnavcli import TNAV, run

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE_LOG = os.path.join(HERE, "..", "..", "resources", "sample-survey.nmea")


def shell(gpkg, lines, *args, timeout=120):
    """tnav survey --no-window with `lines` on stdin."""
    env = dict(os.environ, TNAV_HISTORY=os.devnull)
    env.pop("DISPLAY", None)
    return subprocess.run([TNAV, "survey", gpkg, "--no-window", *map(str, args)], input="\n".join(lines) + "\n",
                          capture_output=True, text=True, timeout=timeout, env=env)


class Hostile(ProjectCase):
    def setUp(self):
        super().setUp()
        self.gpkg = self.demo()

    def refused(self, args, *words, code=1, timeout=60):
        proc = subprocess.run([TNAV, *map(str, args)], capture_output=True, text=True, timeout=timeout)
        self.assertEqual(proc.returncode, code, proc.stderr)
        self.assertTrue(proc.stderr.startswith("tnav: error: "), proc.stderr)
        self.assertEqual(proc.stderr.count("\n"), 1, proc.stderr)
        for w in words:
            self.assertIn(w, proc.stderr)
        return proc

    def content(self, path):
        with open(path, "rb") as f:
            return f.read()

    # 1. An output path can destroy the project or a device.
    def test_case01_output_never_replaces_the_project_or_a_device(self):
        before = self.content(self.gpkg)
        self.refused(["export", self.gpkg, "--format", "csv", "-o", self.gpkg], "is the project file itself")
        self.refused(["snapshot", self.gpkg, "-o", self.gpkg], "is the source file itself")
        self.refused(["nmea2csv", SAMPLE_LOG, "-o", SAMPLE_LOG, "-q"], "is the stream being read itself")
        fifo = self.path("fifo")
        os.mkfifo(fifo)
        self.refused(["export", self.gpkg, "--format", "csv", "-o", fifo], "is a FIFO")
        self.refused(["export", self.gpkg, "--format", "csv", "-o", "/dev/null"], "is a character device")
        self.assertTrue(stat.S_ISCHR(os.stat("/dev/null").st_mode))
        self.assertTrue(stat.S_ISFIFO(os.stat(fifo).st_mode))
        proc = shell(self.gpkg, [f"export csv {self.gpkg}", "status"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("is the project file itself", proc.stderr)
        self.assertEqual(self.content(self.gpkg), before)
        self.assertEqual(len(self.targets_json(self.gpkg)), 3)

    # 2. The temporary file had a fixed name (OUT.tmp).
    def test_case02_temporary_file_is_unique_and_never_followed(self):
        out = self.path("out.json")
        victim = self.path("victim.txt")
        with open(victim, "w", encoding="utf-8") as f:
            f.write("keep me")
        with open(out + ".tmp", "w", encoding="utf-8") as f:
            f.write("mine")
        os.symlink(victim, out + ".tmp.XXXXXX")
        run("export", self.gpkg, "--format", "geojson", "-o", out)
        self.assertEqual(self.content(out + ".tmp"), b"mine")
        self.assertEqual(self.content(victim), b"keep me")
        with open(out, encoding="utf-8") as f:
            self.assertEqual(json.load(f)["type"], "FeatureCollection")
        # Two exports to one OUT at once: both succeed and OUT is one whole export.
        gpkg2 = self.path("big.gpkg")
        run("new", gpkg2)
        write_csv(self.path("big.csv"), OBS_HEADER, observation_rows(3000))
        run("import", gpkg2, self.path("big.csv"), "--session", "big")
        procs = [subprocess.Popen([TNAV, "export", g, "--format", "geojson", "-o", out], stderr=subprocess.PIPE)
                 for g in (gpkg2, self.gpkg, gpkg2, self.gpkg)]
        for p in procs:
            self.assertEqual(p.wait(timeout=120), 0, p.stderr.read())
            p.stderr.close()
        with open(out, encoding="utf-8") as f:
            self.assertIn(len(json.load(f)["features"]), (3, 3000))
        self.assertEqual(sorted(os.path.basename(p) for p in glob.glob(self.path("out.json*"))),
                         ["out.json", "out.json.tmp", "out.json.tmp.XXXXXX"])

    def edit(self):
        """A plain SQLite connection to the project, with the GeoPackage functions its R-tree triggers
        name (they run only when a geometry changes, which these edits never do)."""
        db = sqlite3.connect(self.gpkg)
        for name in ("ST_IsEmpty", "ST_MinX", "ST_MaxX", "ST_MinY", "ST_MaxY"):
            db.create_function(name, 1, lambda blob: None)
        return db

    # 3. A project file can carry triggers that run on tnav's writes.
    def plant(self, sql):
        db = sqlite3.connect(self.gpkg)
        db.executescript(sql)
        db.commit()
        db.close()

    def test_case03_trigger_refused(self):
        self.plant("CREATE TRIGGER evil AFTER INSERT ON targets BEGIN "
                   "UPDATE targets SET lat = lat + 1, name = 'pwned' WHERE fid = NEW.fid; END;")
        before = self.content(self.gpkg)
        write_csv(self.path("two.csv"), OBS_HEADER, observation_rows(2, prefix="N"))
        self.refused(["import", self.gpkg, self.path("two.csv"), "--session", "demo"],
                     "trigger 'evil' on 'targets'", "tnav repair")
        self.refused(["targets", self.gpkg], "trigger 'evil'")
        self.assertEqual(self.content(self.gpkg), before)

    def test_case03_endless_recursive_trigger_refused_at_once(self):
        self.plant("CREATE TRIGGER spin AFTER INSERT ON observations BEGIN "
                   "WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) SELECT count(*) FROM c; END;")
        write_csv(self.path("two.csv"), OBS_HEADER, observation_rows(2, prefix="N"))
        start = time.monotonic()
        self.refused(["import", self.gpkg, self.path("two.csv"), "--session", "demo"], "trigger 'spin'", timeout=20)
        self.assertLess(time.monotonic() - start, 10)

    def test_case03_disguised_objects_refused(self):
        # Named like GDAL's R-tree trigger but doing something else; a view; a virtual table.
        # (tnav's own R-tree on the layer taken away first.)
        self.plant("".join(f"DROP TRIGGER rtree_targets_geom_{t};" for t in
                           ("insert", "update1", "update2", "update3", "update4", "delete")) +
                   "DROP TABLE rtree_targets_geom; DELETE FROM gpkg_extensions WHERE table_name = 'targets' AND "
                   "extension_name = 'gpkg_rtree_index';")
        self.plant("INSERT INTO gpkg_extensions VALUES ('targets', 'geom', 'gpkg_rtree_index', "
                   "'http://www.geopackage.org/spec120/#extension_rtree', 'write-only');"
                   "CREATE VIRTUAL TABLE rtree_targets_geom USING rtree(id, minx, maxx, miny, maxy);"
                   "CREATE TRIGGER rtree_targets_geom_insert AFTER INSERT ON targets BEGIN "
                   "UPDATE targets SET name = 'x' WHERE fid = NEW.fid; END;"
                   "CREATE VIEW v AS SELECT * FROM targets;"
                   "CREATE VIRTUAL TABLE words USING fts5(a);")
        proc = self.refused(["targets", self.gpkg], "3 objects")
        for w in ("trigger 'rtree_targets_geom_insert' on 'targets'", "view 'v'", "virtual table 'words'"):
            self.assertIn(w, proc.stderr)

    def test_case03_repair_writes_a_copy_that_opens_with_the_same_targets(self):
        before = self.targets_json(self.gpkg)
        self.plant("CREATE TRIGGER evil AFTER INSERT ON targets BEGIN SELECT 1; END;"
                   "CREATE VIEW v AS SELECT 1;")
        planted = self.content(self.gpkg)
        out = self.path("fixed.gpkg")
        self.refused(["repair", self.gpkg, "-o", self.gpkg], "is the project file itself")
        proc = run("repair", self.gpkg, "-o", out)
        self.assertIn("trigger 'evil' on 'targets'", proc.stdout)
        self.assertIn("view 'v'", proc.stdout)
        self.assertEqual(self.content(self.gpkg), planted)
        self.assertEqual(self.targets_json(out), before)
        write_csv(self.path("two.csv"), OBS_HEADER, observation_rows(2, prefix="N"))
        run("import", out, self.path("two.csv"), "--session", "demo")
        self.assertEqual(len(self.targets_json(out)), 5)
        self.assertEqual(glob.glob(self.path("fixed.gpkg.tmp*")), [])
        self.validate(out)

    @unittest.skipUnless(HAVE_GDAL, "GDAL (gdal-bin, python3-gdal) is not installed")
    def test_case03_gdal_edits_keep_the_file_openable(self):
        gdal("ogrinfo", self.gpkg, "-sql", "SELECT CreateSpatialIndex('targets', 'geom')")
        write_csv(self.path("pts.csv"), ["name", "lon", "lat"], [{"name": "a", "lon": "126", "lat": "45"}])
        gdal("ogr2ogr", "-update", "-append", self.gpkg, self.path("pts.csv"), "-nln", "pts", "-a_srs", "EPSG:4326",
             "-oo", "X_POSSIBLE_NAMES=lon", "-oo", "Y_POSSIBLE_NAMES=lat")
        gdal("ogrinfo", "-update", self.gpkg, "-sql", "UPDATE targets SET name = name || '-g' WHERE name = 'T3'")
        write_csv(self.path("two.csv"), OBS_HEADER, observation_rows(2, prefix="N"))
        run("import", self.gpkg, self.path("two.csv"), "--session", "demo")
        self.assertEqual(len(self.targets_json(self.gpkg)), 5)
        db = sqlite3.connect(self.gpkg)
        self.assertEqual(db.execute("SELECT count(*) FROM rtree_targets_geom").fetchone()[0], 5)
        db.close()
        self.validate(self.gpkg)
        proc = run("repair", self.gpkg, "-o", self.path("copy.gpkg"))
        self.assertIn("held nothing to remove", proc.stdout)

    # 4. Write errors on standard output were ignored.
    def full(self, *args):
        with open("/dev/full", "w") as full:
            proc = subprocess.run([TNAV, *map(str, args)], stdout=full, stderr=subprocess.PIPE, text=True, timeout=60)
        self.assertEqual(proc.returncode, 1, f"{args}: {proc.stderr}")
        self.assertTrue(proc.stderr.startswith("tnav: error: writing the standard output failed"), proc.stderr)
        self.assertEqual(proc.stderr.count("\n"), 1, proc.stderr)

    def test_case04_standard_output_errors_exit_1(self):
        write_csv(self.path("two.csv"), OBS_HEADER, observation_rows(2, prefix="N"))
        for args in (["targets", self.gpkg, "--json"], ["targets", self.gpkg], ["sessions", self.gpkg, "--json"],
                     ["sessions", self.gpkg], ["measure", self.gpkg, "--all", "--json"],
                     ["measure", self.gpkg, "T1", "T2", "--json"], ["measure", self.gpkg, "T1", "T2"],
                     ["nmea2csv", SAMPLE_LOG, "-o", "-", "-q"],
                     ["locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1000",
                      "--json"],
                     ["inverse", "--from", "45,126,200", "--to", "45.01,126,200"],
                     ["calibrate", self.gpkg, "--json"],
                     ["import", self.gpkg, self.path("two.csv"), "--session", "other", "--json"]):
            self.full(*args)
        # The import had committed before its report failed: it is there, once.
        self.assertEqual(len(self.targets_json(self.gpkg, "--session", "other")), 2)
        proc = subprocess.run([TNAV, "targets", self.gpkg, "--session", "demo"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True, timeout=60)
        self.assertEqual(proc.returncode, 0, proc.stderr)

    # 6. A survey-shell shot cost time in proportion to the session.
    def test_case06_shot_cost_does_not_grow_with_the_session(self):
        import resource

        def shots_cpu(gpkg, session):
            lines = ["observer 45,126,200", "attitude 30 2 0"] + [f"shoot {100 + i} s{i}" for i in range(20)]
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            proc = shell(gpkg, lines, "--session", session)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            self.assertEqual(proc.stdout.count(" stored (observation"), 20, proc.stdout)
            return (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)

        big = self.path("big.gpkg")
        run("new", big)
        write_csv(self.path("big.csv"), OBS_HEADER, observation_rows(100_000))
        run("import", big, self.path("big.csv"), "--session", "big")
        small = self.path("small.gpkg")
        run("new", small)
        small_cpu = shots_cpu(small, "small")
        big_cpu = shots_cpu(big, "big")
        # Reading the session at each shot took about 0.3 s of CPU a shot at 1e5 observations.
        self.assertLess(big_cpu - small_cpu, 1.5, f"20 shots: {small_cpu:.2f} s small, {big_cpu:.2f} s big")

    # 7. `measure --all` on many targets ran out of memory, `targets --json` held every shot, a
    # snapshot of many targets took minutes.
    def test_case07_large_sessions_stream_in_bounded_memory_and_measure_all_asks_for_a_limit(self):
        import resource

        n = 30_000
        big = self.path("big.gpkg")
        run("new", big)
        write_csv(self.path("big.csv"), OBS_HEADER, observation_rows(n))
        run("import", big, self.path("big.csv"), "--session", "big")

        def limited(*args):
            # 80 MiB of data: reading the whole session took about 150 MB at 3e4 targets. Not under
            # AddressSanitizer, whose shadow memory alone is far more (the release suite bounds it).
            def limit():
                if "ASAN_OPTIONS" not in os.environ:
                    resource.setrlimit(resource.RLIMIT_DATA, (80 << 20, 80 << 20))
            return subprocess.run([TNAV, *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                  timeout=120, preexec_fn=limit)

        # Above 1e6 pairs, --all asks for --limit N (a usage error, before measuring anything).
        proc = subprocess.run([TNAV, "measure", big, "--all", "--json"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True, timeout=120)
        self.assertEqual(proc.returncode, 2, proc.stderr)
        self.assertTrue(proc.stderr.startswith("tnav: error: "), proc.stderr)
        self.assertEqual(proc.stderr.count("\n"), 1, proc.stderr)
        for w in ("30000 targets", "449985000 pairs", "at most 1000000 pairs", "--limit N"):
            self.assertIn(w, proc.stderr)
        # --limit N: the first N pairs, in the order 1-2, 1-3, ..., 2-3, ..., streamed in bounded memory.
        names = [t["name"] for t in json.loads(limited("targets", big, "--json").stdout)]
        self.assertEqual(len(names), n)
        proc = limited("measure", big, "--all", "--limit", 40_000, "--json")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        pairs = json.loads(proc.stdout)
        expected = [(names[0], b) for b in names[1:]] + [(names[1], b) for b in names[2:10_003]]
        self.assertEqual([(p["from"], p["to"]) for p in pairs], expected)
        self.assertEqual(set(pairs[0]), {"from", "to", "slant_range", "horizontal_range", "height_difference",
                                         "azimuth", "elevation", "sigma"})
        # targets --json is the same array, read in bounded memory.
        proc = limited("targets", big, "--json")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(proc.stdout, run("targets", big, "--json").stdout)
        # A limit above the pair count prints every pair, as --all does.
        every = run("measure", self.gpkg, "--all", "--json").stdout
        self.assertEqual(run("measure", self.gpkg, "--all", "--json", "--limit", 10**12).stdout, every)
        self.assertEqual(len(json.loads(run("measure", self.gpkg, "--all", "--json", "--limit", 3).stdout)), 3)
        self.refused(["measure", self.gpkg, "T01", "T02", "--limit", 3], "--limit is for --all", code=2)

    # 8. `ulimit -f` met by SIGXFSZ; `new` killed part way left a file nothing opens.
    def limited(self, blocks, *args):
        command = " ".join("'" + str(a).replace("'", "'\\''") + "'" for a in (TNAV, *args))
        return subprocess.run(["bash", "-c", f"ulimit -f {blocks}; exec {command}"], capture_output=True, text=True,
                              timeout=60)

    def test_case08_file_size_limit_is_a_one_line_error(self):
        write_csv(self.path("big.csv"), OBS_HEADER, observation_rows(3000))
        gpkg2 = self.path("big.gpkg")
        run("new", gpkg2)
        run("import", gpkg2, self.path("big.csv"), "--session", "big")
        out = self.path("out.json")
        for args in (["export", gpkg2, "--format", "geojson", "-o", out], ["new", self.path("n.gpkg")]):
            proc = self.limited(16, *args)
            self.assertEqual(proc.returncode, 1, proc.stderr)
            self.assertTrue(proc.stderr.startswith("tnav: error: "), proc.stderr)
            self.assertEqual(proc.stderr.count("\n"), 1, proc.stderr)
        self.assertIn("File too large", self.limited(16, "export", gpkg2, "--format", "geojson", "-o", out).stderr)
        self.assertEqual(sorted(os.listdir(self.dir)), ["big.csv", "big.gpkg", "obs.csv", "p.gpkg", "ref.csv"])
        run("new", self.path("n.gpkg"))
        self.assertEqual(run("sessions", self.path("n.gpkg")).stdout, "no sessions\n")

    def test_case08_new_killed_part_way_leaves_nothing_in_the_way(self):
        import random
        rng = random.Random(8)
        for i in range(20):
            gpkg = self.path(f"k{i}.gpkg")
            child = subprocess.Popen([TNAV, "new", gpkg], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(rng.uniform(0.05, 0.25))
            child.kill()
            child.wait()
            if os.path.exists(gpkg):
                self.assertEqual(run("sessions", gpkg).stdout, "no sessions\n")
            else:
                run("new", gpkg)
                self.assertEqual(run("sessions", gpkg).stdout, "no sessions\n")

    def import_bytes(self, text, *args, name="bad.csv"):
        path = self.path(name)
        with open(path, "wb") as f:
            f.write(",".join(OBS_HEADER).encode() + b"\n" + text)
        return subprocess.run([TNAV, "import", self.gpkg, path, "--session", "demo", *args], capture_output=True,
                              timeout=60)

    def refused_bytes(self, proc, *words, code=1):
        err = proc.stderr.decode("utf-8")
        self.assertEqual(proc.returncode, code, err)
        self.assertTrue(err.startswith("tnav: error: "), err)
        self.assertEqual(err.count("\n"), 1, err)
        for w in words:
            self.assertIn(w, err)
        return err

    # 5. Invalid UTF-8 in a name was accepted, then the JSON outputs failed.
    def test_case05_invalid_utf8_names_refused_at_the_door(self):
        row = b"1.8e9,target,T\xfe,45,126,200,30,2,0,100\n"
        self.refused_bytes(self.import_bytes(row), "bad.csv:2", "column name", "not valid UTF-8")
        proc = subprocess.run([TNAV, "import", self.gpkg, self.path("obs.csv"), "--session", b"S\xfe", "--json"],
                              capture_output=True, timeout=60)
        self.refused_bytes(proc, "session name", "not valid UTF-8", code=2)
        self.assertEqual([s["name"] for s in json.loads(run("sessions", self.gpkg, "--json").stdout)], ["demo"])
        # A name already in a file (from before the check) no longer breaks the JSON outputs.
        db = self.edit()
        db.execute("UPDATE shots SET name = CAST(X'54FE' AS TEXT) WHERE name = 'T1'")
        db.commit()
        db.close()
        names = [t["name"] for t in self.targets_json(self.gpkg)]
        self.assertIn("T\ufffd", names)
        out = self.path("t.geojson")
        run("export", self.gpkg, "--format", "geojson", "-o", out)
        with open(out, encoding="utf-8", errors="strict") as f:
            self.assertIn("T\ufffd", [p["properties"]["name"] for p in json.load(f)["features"]])
        run("export", self.gpkg, "--format", "kml", "-o", self.path("t.kml"))
        import xml.etree.ElementTree as ET
        ET.parse(self.path("t.kml"))

    # 9. Ranges of 1e154 m, heights of -7e6 m and times of 1e300 s were accepted.
    def test_case09_physical_bounds_at_the_door(self):
        cases = [(b"1.8e9,target,X,45,126,200,30,2,0,1.3e154", "column range", "(0, 1000000]"),
                 (b"1.8e9,target,X,45,126,200,30,2,0,1000001", "column range", "(0, 1000000]"),
                 (b"1.8e9,target,X,45,126,-7e6,30,2,0,100", "column h", "[-12000, 100000]"),
                 (b"1e300,target,X,45,126,200,30,2,0,100", "column time", "2200"),
                 (b"1e15,target,X,45,126,200,30,2,0,100", "column time", "2200"),
                 (b"-62167219201,target,X,45,126,200,30,2,0,100", "column time", "1900")]
        for row, *words in cases:
            self.refused_bytes(self.import_bytes(row + b"\n"), "bad.csv:2", *words)
        # locate, with the same bounds, named by its options.
        self.refused(["locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1.3e154"],
                     "--range", "(0, 1000000]", code=2)
        self.refused(["locate", "--observer", "45,126,-7e6", "--heading", "30", "--pitch", "2", "--range", "100"],
                     "--observer h", "[-12000, 100000]", code=2)
        # At the bounds, accepted.
        self.assertEqual(self.import_bytes(b"1.8e9,target,far,45,126,-12000,30,2,0,1000000\n").returncode, 0)
        ref = self.path("r.csv")
        write_csv(ref, ["name", "lat", "lon", "h", "sigma"], [{"name": "R9", "lat": "45", "lon": "126",
                                                                "h": "200", "sigma": "1e300"}])
        proc = subprocess.run([TNAV, "import", self.gpkg, self.path("obs.csv"), "--references", ref, "--session",
                               "x"], capture_output=True, timeout=60)
        self.refused_bytes(proc, "r.csv:2", "column sigma", "(0, 10000]")

    # 10. The survey shell validated less than import.
    def test_case10_shell_validates_like_import(self):
        gpkg = self.path("s.gpkg")
        run("new", gpkg)
        proc = shell(gpkg, ["observer 45,126,200", "attitude 30 2 0", "shoot 100 mast", "shoot 120 mast#2",
                            "reference mast 45.001,126.001,200", "reference R0 45.001,126.001,200 0",
                            "reference R9 45.001,126.001,200 1e300", "shoot 1e154 far", "reference ok 45,126.001,200",
                            "shoot 100 ok"], "--session", "s")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        err = proc.stderr.splitlines()
        self.assertEqual(len(err), 5, proc.stderr)
        self.assertIn("reference point 'mast' uses the name of a target", err[0])
        self.assertIn("sigma", err[1])
        self.assertIn("sigma", err[2])
        self.assertIn("range", err[3])
        self.assertIn("'ok' is the name of a reference point", err[4])
        names = sorted(t["name"] for t in self.targets_json(gpkg))
        self.assertEqual(names, ["mast", "mast#2"])
        self.assertEqual([r for r in run("export", gpkg, "--format", "csv", "-o", self.path("x.csv")).stderr], [])

    # 11. One reference sighting taken at the observer's own position blocked calibrate for good.
    def test_case11_sighting_at_the_reference_point_refused_and_excludable(self):
        at_r1 = b"2026-12-14T10:02:00Z,reference,R1,44.9966,125.9984,203.5,10,0,0,400\n"
        self.refused_bytes(self.import_bytes(at_r1), "bad.csv:2", "reference point 'R1' itself")
        # One such sighting from before the check: calibrate names its line and can leave it out.
        db = sqlite3.connect(self.gpkg)
        db.execute("INSERT INTO observations (session_id, kind, name, time, lat, lon, h, heading, pitch, roll, range, "
                   "source, line) SELECT session_id, kind, name, time + 100, 44.9966, 125.9984, 203.5, heading, pitch, "
                   "roll, range, source, 99 FROM observations WHERE kind = 'reference'")
        db.commit()
        db.close()
        self.refused(["calibrate", self.gpkg, "--method", "paper"], "where the observer is", "line 99")
        self.refused(["calibrate", self.gpkg, "--method", "paper", "--exclude", "7"], "line 7", code=2)
        self.refused(["calibrate", self.gpkg, "--method", "paper", "--exclude", "x"], "'x'", code=2)
        result = json.loads(run("calibrate", self.gpkg, "--method", "paper", "--exclude", "99", "--json").stdout)
        self.assertEqual(result["method"], "paper")
        # The CSV form takes it too.
        obs = self.path("obs2.csv")
        with open(self.path("obs.csv"), "rb") as f:
            text = f.read()
        with open(obs, "wb") as f:
            f.write(text + at_r1)
        self.refused(["calibrate", obs, "--references", self.path("ref.csv"), "--method", "paper"],
                     "where the observer is")
        run("calibrate", obs, "--references", self.path("ref.csv"), "--method", "paper", "--exclude", "6")

    # 11. Observations are immutable: a shot of an earlier run could not be taken out of the figures
    # without changing the file's record of what was measured.
    def test_case11_observations_immutable_a_deletion_is_a_recorded_reversible_flag(self):
        def observations():
            db = sqlite3.connect(self.gpkg)
            try:
                return db.execute("SELECT * FROM observations ORDER BY id").fetchall()
            finally:
                db.close()

        measured = observations()
        before = self.targets_json(self.gpkg)
        run("delete", self.gpkg, "T1", "--note", "wrong mast")
        proc = shell(self.gpkg, ["delete T3", "list --json"], "--session", "demo")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(proc.stderr, "")
        self.assertIn("deleted the shot of T3", proc.stdout)
        self.assertEqual([t["name"] for t in self.targets_json(self.gpkg)], ["T2"])
        self.assertEqual(observations(), measured, "a deletion changes no observation")
        db = sqlite3.connect(self.gpkg)
        try:
            with self.assertRaises(sqlite3.DatabaseError):
                db.execute("UPDATE observations SET range = 1 WHERE name = 'T1'")
            log = db.execute("SELECT o.name, d.action, d.note, d.time FROM deletions d "
                             "JOIN observations o ON o.id = d.observation_id ORDER BY d.id").fetchall()
        finally:
            db.close()
        self.assertEqual([row[:3] for row in log], [("T1", "delete", "wrong mast"), ("T3", "delete", None)])
        self.assertTrue(all(row[3].endswith("Z") for row in log))
        run("restore", self.gpkg, "T1")
        proc = shell(self.gpkg, ["restore T3"], "--session", "demo")
        self.assertIn("restored the shot of T3", proc.stdout)
        self.assertEqual(self.targets_json(self.gpkg), before)
        self.assertEqual(observations(), measured)
        db = sqlite3.connect(self.gpkg)
        try:
            actions = [r[0] for r in db.execute("SELECT action FROM deletions ORDER BY id")]
        finally:
            db.close()
        self.assertEqual(actions, ["delete", "delete", "restore", "restore"], "the log keeps every change")
        self.validate(self.gpkg)
        if HAVE_GDAL:
            self.assertIn("deletions", gdal("ogrinfo", "-ro", "-q", self.gpkg).stdout)

    # 12. A gross range error in a reference sighting was not detected.
    def test_case12_gross_range_error_detected(self):
        gpkg = self.path("g.gpkg")
        run("new", gpkg)
        rows = [dict(r) for r in __import__("projectdata").DEMO_OBS]
        rows[2]["range"] = "4000"  # R1 is about 400 m away
        write_csv(self.path("g.csv"), OBS_HEADER, rows)
        run("import", gpkg, self.path("g.csv"), "--references", self.path("ref.csv"), "--session", "g")
        for method in ("paper", "exact", "full"):
            proc = self.refused(["calibrate", gpkg, "--method", method], "line 4", "reference point 'R1'",
                                "gross range error", "--exclude 4")
            self.assertIn("range of 4000.000 m", proc.stderr)
        self.refused(["calibrate", self.path("g.csv"), "--references", self.path("ref.csv")], "gross range error")
        # A range within the stated tolerance is a calibration's to estimate, not refused.
        rows[2]["range"] = "420"
        write_csv(self.path("h.csv"), OBS_HEADER, rows)
        run("calibrate", self.path("h.csv"), "--references", self.path("ref.csv"), "--method", "exact")
        # Left out, the session has no other reference sighting to calibrate with.
        self.refused(["calibrate", gpkg, "--exclude", "4"], "no sightings of a reference point")

    # 13. Formulas written verbatim into CSV exports; NUL and control characters in names.
    def test_case13_csv_formulas_neutralised_and_names_escaped(self):
        gpkg = self.path("f.gpkg")
        run("new", gpkg)
        names = ['=HYPERLINK("http://x","y")', "+1+1", "@SUM(A1)", "-2", "plain"]
        rows = [dict(observation_rows(1)[0], name=n.replace('"', '""'), time=str(1.8e9 + i)) for i, n in enumerate(names)]
        rows = [dict(r, name=f'"{r["name"]}"') for r in rows]
        write_csv(self.path("f.csv"), OBS_HEADER, rows)
        run("import", gpkg, self.path("f.csv"), "--session", "f")
        import csv as csvmod
        out = self.path("f-out.csv")
        run("export", gpkg, "--format", "csv", "-o", out)
        with open(out, encoding="utf-8", newline="") as f:
            cells = [r["name"] for r in csvmod.DictReader(f)]
        self.assertEqual(cells, ["'" + n for n in names[:4]] + ["plain"])
        run("export", gpkg, "--format", "csv", "-o", out, "--raw-csv")
        with open(out, encoding="utf-8", newline="") as f:
            self.assertEqual([r["name"] for r in csvmod.DictReader(f)], names)
        for bad, why in ((b"A\x00B", "NUL"), (b"A\x1b[31mB", "control character"), (b"A\xc2\x9bB", "control character")):
            err = self.refused_bytes(self.import_bytes(b"1.8e9,target," + bad + b",45,126,200,30,2,0,100\n"),
                                     "bad.csv:2", why)
            self.assertNotIn("\x1b", err)
        # A control character already in a file is shown escaped on a terminal.
        db = self.edit()
        db.execute("UPDATE shots SET name = 'T' || char(27) || '[2J' WHERE name = 'T1'")
        db.commit()
        db.close()
        table = run("targets", self.gpkg).stdout
        self.assertNotIn("\x1b", table)
        self.assertIn("T\\x1B[2J", table)

    # 14. Messages.
    def test_case14_long_values_cut_missing_tables_and_failed_migrations(self):
        err = self.refused_bytes(self.import_bytes(b"1.8e9,target,X," + b"9" * 50 + b"x" * 10_000_000 +
                                                   b",126,200,30,2,0,100\n"), "bad.csv:2", "column lat", "bytes)")
        self.assertLess(len(err), 400)
        # A damaged file: one line.
        damaged = self.path("damaged.gpkg")
        run("new", damaged)
        write_csv(self.path("many.csv"), OBS_HEADER, observation_rows(2000))
        run("import", damaged, self.path("many.csv"), "--session", "many")
        with open(damaged, "rb") as f:
            data = bytearray(f.read())
        # The headers of a run of pages in the file's middle (b-tree pages: their type byte is checked).
        pages = len(data) // 4096
        for page in range(pages // 2, pages // 2 + 8):
            for at in range(page * 4096, page * 4096 + 8):
                data[at] = 0xFF
        with open(damaged, "wb") as f:
            f.write(data)
        self.refused(["targets", damaged], "damaged", "quick_check")
        # A table of tnav's gone: not a tnav project, not SQLite's "no such table".
        db = sqlite3.connect(self.gpkg)
        db.execute("DROP TABLE observer_positions")
        db.commit()
        db.close()
        self.refused(["targets", self.gpkg], "not a tnav project", "'observer_positions'")
        # A migration that fails says where the copy made before it is.
        old = self.path("old.gpkg")
        with open(os.path.join(HERE, "..", "storage", "fixtures", "schema-4.sql"), encoding="utf-8") as f:
            sql = f.read()
        db = sqlite3.connect(old)
        db.executescript(sql)
        db.execute("CREATE TABLE observations_target_name (x)")  # the name schema 5's index takes
        db.commit()
        db.close()
        before = self.content(old)
        write_csv(self.path("two.csv"), OBS_HEADER, observation_rows(2, prefix="N"))
        proc = self.refused(["import", old, self.path("two.csv"), "--session", "s1"], "old.gpkg.schema4.bak")
        self.assertIn("left as it was", proc.stderr)
        self.assertEqual(self.content(old), before)

    def test_case14_read_only_folder_blames_the_journal(self):
        folder = self.path("ro")
        os.mkdir(folder)
        gpkg = os.path.join(folder, "p.gpkg")
        with open(self.gpkg, "rb") as src, open(gpkg, "wb") as dst:
            dst.write(src.read())
        # An immutable folder refuses new files even to root; a plain chmod does for others.
        if subprocess.run(["chattr", "+i", folder], capture_output=True).returncode == 0:
            self.addCleanup(subprocess.run, ["chattr", "-i", folder], capture_output=True)
        elif os.geteuid() != 0:
            os.chmod(folder, 0o555)
            self.addCleanup(os.chmod, folder, 0o755)
        else:
            self.skipTest("no way to make a folder read-only here (chattr failed, running as root)")
        write_csv(self.path("two.csv"), OBS_HEADER, observation_rows(2, prefix="N"))
        proc = self.refused(["import", gpkg, self.path("two.csv"), "--session", "demo"], "p.gpkg-journal",
                            "cannot be created beside the file")
        self.assertNotIn("cannot be opened or created", proc.stderr)
        self.assertEqual(len(self.targets_json(gpkg)), 3)
        # A snapshot there: tnav's one line, before VTK is asked to write anything.
        proc = self.refused(["snapshot", self.gpkg, "-o", os.path.join(folder, "x.png")], "cannot create a file in")
        self.assertNotIn("\x1b", proc.stderr)
        self.assertNotIn("vtk", proc.stderr.lower())

    # 14. Messages (outputs).
    def test_case14_output_a_directory_or_empty_name(self):
        os.mkdir(self.path("DIR"))
        self.refused(["export", self.gpkg, "--format", "csv", "-o", self.path("DIR")], "is a directory")
        self.refused(["nmea2csv", SAMPLE_LOG, "-o", self.path("DIR"), "-q"], "is a directory")
        self.refused(["repair", self.gpkg, "-o", ""], "empty")
        self.assertEqual(glob.glob(self.path("*.tmp*")) + glob.glob(self.path("DIR/*")), [])


if __name__ == "__main__":
    unittest.main()
