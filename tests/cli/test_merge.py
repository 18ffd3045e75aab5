"""tnav merge: field units' project files joined into one.

Unit A is `tnav demo` (calibrated, a moving target with its track, two reference points) with a
shot deleted and a target renamed; unit B a small survey of its own whose session has A's session
name. The merged file must give, session by session, what each unit's own file gives (`targets
--json`, `targets --shots --json`, the calibrations and deletions), be a valid GeoPackage
(validate_gpkg, ogrinfo), change nothing when merged again (byte for byte), and refuse a reference
point of one name in two places (the distance checked against an ECEF computation of this test's
own) and a file that is not a GeoPackage, leaving OUT as it was.
"""

import hashlib
import json
import math
import os
import shutil
import sqlite3
import tempfile
import unittest

from projectdata import HAVE_GDAL, OBS_HEADER, ProjectCase, gdal, write_csv
from tnavcli import run

B_OBS = [
    {"time": "2026-12-14T11:00:00.000Z", "kind": "target", "name": "B1", "lat": "45.01", "lon": "126.01", "h": "190",
     "heading": "10", "pitch": "1", "roll": "0", "range": "700"},
    {"time": "2026-12-14T11:00:05.000Z", "kind": "target", "name": "B1", "lat": "45.01", "lon": "126.01", "h": "190",
     "heading": "10.01", "pitch": "1.01", "roll": "0", "range": "700.4"},
    {"time": "2026-12-14T11:00:10.000Z", "kind": "reference", "name": "RB", "lat": "45.01", "lon": "126.01",
     "h": "190", "heading": "250", "pitch": "0.2", "roll": "0", "range": "300"},
    {"time": "2026-12-14T11:01:00.000Z", "kind": "target", "name": "B2", "lat": "45.011", "lon": "126.012",
     "h": "195", "heading": "80", "pitch": "-2", "roll": "0", "range": "1200"},
]
B_REF = [{"name": "RB", "lat": "45.0085", "lon": "126.0072", "h": "191", "sigma": "0.05"}]


def ecef(lat, lon, h):
    """WGS84 geodetic to ECEF (metres), the closed form."""
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    p, l = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1 - e2 * math.sin(p) ** 2)
    return ((n + h) * math.cos(p) * math.cos(l), (n + h) * math.cos(p) * math.sin(l), (n * (1 - e2) + h) * math.sin(p))


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def rows(gpkg, sql):
    db = sqlite3.connect(gpkg)
    try:
        return db.execute(sql).fetchall()
    finally:
        db.close()


def comparable(items):
    """A target listing without what names the file it is in (session name, calibration id)."""
    out = []
    for item in items:
        item = dict(item)
        item.pop("session", None)
        item.pop("calibration_id", None)
        item.pop("fid", None)
        item.pop("observation_id", None)
        out.append(item)
    return out


class MergeTest(ProjectCase):
    @classmethod
    def setUpClass(cls):
        # One demo survey for every test (each works on a copy of it).
        cls.demo_dir = tempfile.mkdtemp(prefix="tnav_merge_")
        cls.addClassCleanup(shutil.rmtree, cls.demo_dir, True)
        run("demo", "--out", cls.demo_dir, "--no-pictures")

    def setUp(self):
        super().setUp()
        self.a = self.path("unitA.gpkg")
        shutil.copy(os.path.join(self.demo_dir, "demo.gpkg"), self.a)
        run("delete", self.a, "T03", "--note", "behind the mast")
        run("rename", self.a, "T04", "tower")
        self.b = self.path("unitB.gpkg")
        write_csv(self.path("b.csv"), OBS_HEADER, B_OBS)
        write_csv(self.path("bref.csv"), ["name", "lat", "lon", "h", "sigma"], B_REF)
        run("new", self.b)
        run("import", self.b, self.path("b.csv"), "--references", self.path("bref.csv"), "--session", "demo")
        self.out = self.path("team.gpkg")

    def assert_close(self, got, want, where):
        if isinstance(want, dict):
            self.assertEqual(sorted(got), sorted(want), where)
            for k in want:
                self.assert_close(got[k], want[k], f"{where}.{k}")
        elif isinstance(want, list):
            self.assertEqual(len(got), len(want), where)
            for i, (g, w) in enumerate(zip(got, want)):
                self.assert_close(g, w, f"{where}[{i}]")
        elif isinstance(want, float):
            self.assertAlmostEqual(got, want, delta=1e-9 * max(1.0, abs(want)), msg=where)
        else:
            self.assertEqual(got, want, where)

    def assert_session_equals(self, merged_session, own_file, own_session):
        for args in ([], ["--shots"], ["--raw"]):
            got = self.targets_json(self.out, "--session", merged_session, *args)
            want = self.targets_json(own_file, "--session", own_session, *args)
            self.assertTrue(want, "the unit's session has targets")
            self.assertTrue(all(t["session"] == merged_session for t in got))
            self.assert_close(comparable(got), comparable(want), f"{merged_session} {args}")
        calibration = ("SELECT c.method, c.created, c.heading_bias_deg, c.pitch_bias_deg, c.range_scale, c.active, "
                       "c.report_json FROM calibrations c JOIN sessions s ON s.id = c.session_id WHERE s.name = ? "
                       "ORDER BY c.id")
        deletions = ("SELECT o.name, o.time, d.action, d.time, d.note FROM deletions d JOIN observations o ON "
                     "o.id = d.observation_id JOIN sessions s ON s.id = d.session_id WHERE s.name = ? ORDER BY d.id")
        for sql in (calibration, deletions):
            db_out, db_own = sqlite3.connect(self.out), sqlite3.connect(own_file)
            try:
                self.assertEqual(db_out.execute(sql, (merged_session,)).fetchall(),
                                 db_own.execute(sql, (own_session,)).fetchall())
            finally:
                db_out.close()
                db_own.close()

    def test_round_trip_each_session_as_in_its_own_file(self):
        proc = run("merge", self.out, self.a, self.b, "--json")
        report = json.loads(proc.stdout)
        self.assertTrue(report["changed"])
        self.assertEqual([(s["from"], s["as"], s["action"]) for s in report["sessions"]],
                         [("demo", "demo", "added"), ("demo", "unitB/demo", "added")])
        self.assertEqual(report["sessions"][0]["calibrations"], 1)
        self.assertEqual(report["sessions"][0]["deletions"], 1)
        sessions = json.loads(run("sessions", self.out, "--json").stdout)
        self.assertEqual([s["name"] for s in sessions], ["demo", "unitB/demo"])
        own = {s["name"]: s for s in json.loads(run("sessions", self.a, "--json").stdout)}
        self.assertEqual(sessions[0]["created"], own["demo"]["created"])
        self.assertEqual(sessions[0]["observations"], own["demo"]["observations"])
        self.assertEqual(sessions[0]["calibration"], "full")
        self.assert_session_equals("demo", self.a, "demo")
        self.assert_session_equals("unitB/demo", self.b, "demo")
        self.assertIn("tower", [t["name"] for t in self.targets_json(self.out, "--session", "demo")])
        track_a = json.loads(run("targets", self.a, "--session", "demo", "--track", "M1", "--json").stdout)
        track_out = json.loads(run("targets", self.out, "--session", "demo", "--track", "M1", "--json").stdout)
        self.assert_close(comparable([track_out])[0], comparable([track_a])[0], "track M1")
        # The derived layers hold what the two files hold together.
        for layer in ("observations", "shots", "targets", "tracks", "stations", "reference_points",
                      "observer_positions", "calibrations", "deletions"):
            count = f"SELECT count(*) FROM {layer}"
            self.assertEqual(rows(self.out, count)[0][0], rows(self.a, count)[0][0] + rows(self.b, count)[0][0], layer)
        self.assertEqual(rows(self.out, "PRAGMA integrity_check"), [("ok",)])
        self.validate(self.out)
        if HAVE_GDAL:
            info = gdal("ogrinfo", "-ro", "-so", "-al", self.out).stdout
            for layer in ("targets", "shots", "tracks", "stations", "reference_points"):
                self.assertIn(f"Layer name: {layer}", info)
            self.assertIn("Feature Count: " + str(rows(self.out, "SELECT count(*) FROM shots")[0][0]), info)

    def test_merging_again_changes_nothing(self):
        run("merge", self.out, self.a, self.b)
        digest, mtime = sha256(self.out), os.stat(self.out).st_mtime_ns
        for again in ([self.a, self.b], [self.b], [self.a, self.a], [self.out]):
            proc = run("merge", self.out, *again)
            self.assertIn("nothing to merge", proc.stdout)
            self.assertEqual(sha256(self.out), digest, f"merge {again} again")
            self.assertEqual(os.stat(self.out).st_mtime_ns, mtime, "not even rewritten")
        # Another team file made of the same units: nothing new either.
        other = self.path("other.gpkg")
        run("merge", other, self.b, self.a)
        self.assertIn("nothing to merge", run("merge", self.out, other).stdout)
        self.assertEqual(sha256(self.out), digest)
        # The same file twice in one merge: its sessions once.
        once = self.path("once.gpkg")
        report = json.loads(run("merge", once, self.a, self.a, "--json").stdout)
        self.assertEqual([s["action"] for s in report["sessions"]], ["added", "already there"])
        self.assertEqual(len(json.loads(run("sessions", once, "--json").stdout)), 1)

    def test_a_later_calibration_and_deletion_extend_the_merged_session(self):
        run("merge", self.out, self.a, self.b)
        run("calibrate", self.a, "--method", "exact")
        run("delete", self.a, "T05")
        report = json.loads(run("merge", self.out, self.a, "--json").stdout)
        self.assertEqual([(s["as"], s["action"], s["calibrations"], s["deletions"]) for s in report["sessions"]],
                         [("demo", "extended", 1, 1)])
        self.assert_session_equals("demo", self.a, "demo")
        self.assertIn("nothing to merge", run("merge", self.out, self.a).stdout)

    def with_reference_r1(self, name, offset_east_m):
        """A unit whose session sights A's R1, placed offset_east_m east of where A has it."""
        lat, lon, h = rows(self.a, "SELECT lat, lon, h FROM reference_points WHERE name = 'R1'")[0]
        moved = lon + offset_east_m / (111_320.0 * math.cos(math.radians(lat)))
        gpkg = self.path(name)
        obs = [dict(r) for r in B_OBS]
        for r in obs:
            if r["kind"] == "reference":
                r["name"] = "R1"
        write_csv(self.path(name + ".csv"), OBS_HEADER, obs)
        write_csv(self.path(name + ".ref.csv"), ["name", "lat", "lon", "h", "sigma"],
                  [{"name": "R1", "lat": repr(lat), "lon": repr(moved), "h": repr(h), "sigma": "0.05"}])
        run("new", gpkg)
        run("import", gpkg, self.path(name + ".csv"), "--references", self.path(name + ".ref.csv"), "--session", "c1")
        d = math.dist(ecef(lat, lon, h), ecef(lat, moved, h))
        return gpkg, d

    def test_one_reference_name_in_two_places_is_refused(self):
        far, distance = self.with_reference_r1("unitC.gpkg", 0.30)
        proc = run("merge", self.out, self.a, far, check=False)
        self.assertEqual(proc.returncode, 1, proc.stderr)
        self.assertIn(far, proc.stderr)
        self.assertIn(self.a, proc.stderr)
        self.assertIn("'R1'", proc.stderr)
        self.assertIn(f"{distance:.3f} m", proc.stderr)
        self.assertIn("0.05 m", proc.stderr)
        self.assertFalse(os.path.exists(self.out), "nothing written")
        self.assertEqual([f for f in os.listdir(self.dir) if f.startswith("team")], [])
        # Into an existing OUT: it stays as it was.
        run("merge", self.out, self.a)
        digest = sha256(self.out)
        self.assertEqual(run("merge", self.out, far, check=False).returncode, 1)
        self.assertEqual(sha256(self.out), digest)
        # Within the tolerance it is one point.
        near, distance = self.with_reference_r1("unitD.gpkg", 0.01)
        report = json.loads(run("merge", self.out, near, "--json").stdout)
        self.assertEqual([(m["name"], m["file"], m["other"]) for m in report["matched_references"]],
                         [("R1", near, self.out)])
        self.assertAlmostEqual(report["matched_references"][0]["distance"], distance, delta=1e-6)
        self.assertEqual(report["tolerance"], 0.05)

    def test_a_file_that_is_not_a_geopackage_is_refused_by_name(self):
        notes = self.path("notes.gpkg")
        with open(notes, "w") as f:
            f.write("time,kind,name\n" * 200)
        proc = run("merge", self.out, self.a, notes, check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn(notes, proc.stderr)
        self.assertFalse(os.path.exists(self.out))
        missing = self.path("missing.gpkg")
        proc = run("merge", self.out, missing, check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn(missing, proc.stderr)
        self.assertEqual(sorted(os.listdir(self.dir)), sorted(f for f in os.listdir(self.dir) if "team" not in f))


if __name__ == "__main__":
    unittest.main()
