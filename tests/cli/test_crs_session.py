"""The one grid of a session and the coordinate systems of the inputs, against cs2cs (Debian's
proj-bin, PROJ's own tool, run as a separate program): without a project CRS or --crs every
target of a session is in the UTM zone of the session's origin (a survey across 126 E, the
51N/52N boundary, stays in one zone; the demo says which); heights above EGM96 in the GeoJSON and
Cursor-on-Target exports; the survey shell's `reference ... --crs` and `import --observer-crs`,
with their refusals; `merge` keeps the project CRS."""

import csv
import json
import os
import shutil
import sqlite3
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET
import zipfile

from tnavcli import TNAV, run, run_json

from test_crs import RESOURCES, UTM_EGM96 as ZONE52, cs2cs  # the one cs2cs runner of the CRS tests

ZONE51 = "EPSG:32651+5773"


def survey(gpkg, lines, *args):
    return subprocess.run([TNAV, "survey", gpkg, "--no-window", *args], input="\n".join(lines) + "\n",
                          capture_output=True, text=True, timeout=120)


def observations(path, observer, shots):
    """An observation CSV: `shots` (name, heading, pitch, range) from `observer` (lat, lon, h)."""
    lat, lon, h = observer
    with open(path, "w") as f:
        f.write("time,kind,name,lat,lon,h,heading,pitch,range\n")
        for i, (name, heading, pitch, rng) in enumerate(shots):
            f.write(f"2026-12-14T10:00:{i:02d}Z,target,{name},{lat!r},{lon!r},{h!r},{heading},{pitch},{rng}\n")


# From just east of 126 E (zone 52N) to both sides of the boundary: west of it is zone 51N's band.
ACROSS = [("W1", 270, 1, 1500), ("W2", 250, 0.5, 900), ("E1", 90, 1, 1200), ("N1", 0, 2, 800)]


@unittest.skipIf(shutil.which("cs2cs") is None, "cs2cs (proj-bin) is not installed")
class SessionZone(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.project = os.path.join(self.tmp.name, "p.gpkg")
        run("new", self.project)
        east = os.path.join(self.tmp.name, "east.csv")
        west = os.path.join(self.tmp.name, "west.csv")
        observations(east, (45.0, 126.002, 200.0), ACROSS)
        observations(west, (45.0, 125.998, 200.0), ACROSS)
        run("import", self.project, east)
        run("import", self.project, west)

    def tearDown(self):
        self.tmp.cleanup()

    def test_every_target_is_in_the_zone_of_the_origin_and_agrees_with_cs2cs(self):
        for session, zone, name in (("east", ZONE52, "52N"), ("west", ZONE51, "51N")):
            targets = run_json("targets", self.project, "--session", session)
            self.assertEqual(len(targets), len(ACROSS))
            # Both sides of 126 E among the targets, one zone for all of them.
            self.assertTrue(any(t["lon"] < 126 for t in targets) and any(t["lon"] > 126 for t in targets))
            self.assertEqual({t["crs"]["code"] for t in targets}, {zone})
            self.assertEqual({t["crs"]["source"] for t in targets}, {"session origin"})
            truth = cs2cs([(t["lat"], t["lon"], t["h"]) for t in targets], zone)
            heights = cs2cs([(t["lat"], t["lon"], t["h"]) for t in targets], "EPSG:4326+5773")
            for t, (x, y, z), (_, _, height) in zip(targets, truth, heights):
                self.assertAlmostEqual(t["crs"]["x"], x, delta=1e-3, msg=t["name"])
                self.assertAlmostEqual(t["crs"]["y"], y, delta=1e-3, msg=t["name"])
                self.assertAlmostEqual(t["crs"]["z"], z, delta=1e-3, msg=t["name"])
                self.assertAlmostEqual(t["geoid"]["height"], height, delta=1e-3, msg=t["name"])
            text = run("targets", self.project, "--session", session).stdout
            self.assertIn(f"UTM zone {name} + EGM96 height", text)
            self.assertIn("the UTM zone of the session's origin, for the whole session", text)
            other = "51N" if name == "52N" else "52N"
            self.assertNotIn(f"zone {other}", text)
            # The shell's list and uncertainty show the same zone.
            shell = survey(self.project, ["list", "uncertainty W1", "list --json"], "--session", session)
            self.assertEqual(shell.returncode, 0, shell.stderr)
            self.assertIn(f"UTM zone {name}", shell.stdout)
            self.assertNotIn(f"zone {other}", shell.stdout)
            listed = json.loads(shell.stdout.strip().splitlines()[-1])
            self.assertEqual([t["crs"] for t in listed], [t["crs"] for t in targets])
            # measure gives both ends in it.
            m = run_json("measure", self.project, "W1", "E1", "--session", session)
            self.assertEqual(m["crs"]["code"], zone)
        # The CSV export: each session in its own zone, named on every row.
        out = os.path.join(self.tmp.name, "t.csv")
        run("export", self.project, "--format", "csv", "-o", out)
        with open(out, newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual({(r["session"], r["crs"]) for r in rows}, {("east", ZONE52), ("west", ZONE51)})
        for r in rows:
            (x, y, z), = cs2cs([(float(r["lat"]), float(r["lon"]), float(r["h"]))], r["crs"])
            self.assertAlmostEqual(float(r["x"]), x, delta=1e-3, msg=r["name"])
            self.assertAlmostEqual(float(r["y"]), y, delta=1e-3, msg=r["name"])
            self.assertAlmostEqual(float(r["z"]), z, delta=1e-3, msg=r["name"])
        # A project CRS is the grid of every session instead.
        run("crs", self.project, ZONE52)
        west = run_json("targets", self.project, "--session", "west")
        self.assertEqual({(t["crs"]["code"], t["crs"]["source"]) for t in west}, {(ZONE52, "project")})

    def test_the_demo_says_its_one_zone(self):
        out = run("demo", "--out", os.path.join(self.tmp.name, "demo"), "--no-pictures").stdout
        self.assertIn("grid: UTM zone 52N for every target of the session", out)
        self.assertNotIn("51N for", out)
        targets = run_json("targets", os.path.join(self.tmp.name, "demo", "demo.gpkg"))
        self.assertEqual({t["crs"]["code"] for t in targets}, {ZONE52})


@unittest.skipIf(shutil.which("cs2cs") is None, "cs2cs (proj-bin) is not installed")
class GeoidInExports(unittest.TestCase):
    """GeoJSON properties and the CoT detail: H = h - N, against PROJ's EPSG:4979 -> EPSG:4326+5773."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.project = os.path.join(self.tmp.name, "p.gpkg")
        run("new", self.project)
        run("import", self.project, os.path.join(RESOURCES, "example-observations.csv"))

    def tearDown(self):
        self.tmp.cleanup()

    def test_geojson_and_cot_have_the_height_above_egm96(self):
        gj = os.path.join(self.tmp.name, "t.geojson")
        run("export", self.project, "--format", "geojson", "-o", gj)
        with open(gj) as f:
            features = [f for f in json.load(f)["features"] if f["geometry"]["type"] == "Point"]
        self.assertGreater(len(features), 3)
        points = [(p["lat"], p["lon"], p["h"]) for p in (f["properties"] for f in features)]
        heights = cs2cs(points, "EPSG:4326+5773")
        for feature, (_, _, height) in zip(features, heights):
            p = feature["properties"]
            self.assertAlmostEqual(p["H"], height, delta=1e-3, msg=p["name"])
            self.assertAlmostEqual(p["h"] - p["geoid_separation"], p["H"], delta=1e-9)
            self.assertIn("EGM96", p["geoid"])
            self.assertEqual(feature["geometry"]["coordinates"][2], p["h"])  # RFC 7946: ellipsoidal
            self.assertNotIn("crs", feature)
        package = os.path.join(self.tmp.name, "t.zip")
        run("export", self.project, "--format", "cot", "-o", package)
        with zipfile.ZipFile(package) as z:
            events = [ET.fromstring(z.read(n)) for n in z.namelist() if n.endswith(".cot")]
        self.assertEqual(len(events), len(features))
        points = [(float(e.find("point").get("lat")), float(e.find("point").get("lon")),
                   float(e.find("point").get("hae"))) for e in events]
        heights = cs2cs(points, "EPSG:4326+5773")
        for e, (lat, lon, hae), (_, _, height) in zip(events, points, heights):
            t = e.find("detail/tnav")
            self.assertAlmostEqual(float(t.get("height_above_geoid")), height, delta=1e-3)
            self.assertAlmostEqual(hae - float(t.get("geoid_separation")), float(t.get("height_above_geoid")),
                                   delta=1e-9)
            self.assertIn("EGM96", t.get("geoid"))
            self.assertIn(f"height above the geoid {height:.3f} m", e.find("detail/remarks").text)
        # GeoJSON takes --geoid but no --crs.
        p = run("export", self.project, "--format", "geojson", "-o", gj, "--crs", ZONE52, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("stays in WGS84", p.stderr)


@unittest.skipIf(shutil.which("cs2cs") is None, "cs2cs (proj-bin) is not installed")
class InputsInACrs(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def references(self, stdout):
        out = {}
        for line in stdout.splitlines():
            words = line.split()
            if line.startswith("  reference ") and len(words) >= 5:
                out[words[1]] = tuple(float(v) for v in words[2:5])
        return out

    def test_a_shell_reference_in_a_crs_is_the_same_point_as_in_wgs84(self):
        point = (45.01589013, 126.02433786, 190.7)
        (x, y, z), = cs2cs([point], ZONE52)
        gpkg = self.path("s.gpkg")
        run("new", gpkg)
        proc = survey(gpkg, [
            f"reference R1 {point[0]!r},{point[1]!r},{point[2]!r}",
            f"reference R2 {x!r},{y!r},{z!r} --crs {ZONE52}",
            "list",
        ])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("E (Easting, metre), N (Northing, metre), H (Gravity-related height, metre)", proc.stdout)
        stored = self.references(proc.stdout)
        a, b = stored["R1"], stored["R2"]
        self.assertAlmostEqual(a[0], b[0], delta=1e-8)  # 1e-8 deg: 1 mm
        self.assertAlmostEqual(a[1], b[1], delta=1e-8)
        self.assertAlmostEqual(a[2], b[2], delta=1e-3)
        # Refusals: an unknown code, the axes swapped (outside the area of use, with the axis order).
        bad = survey(gpkg, [
            f"reference R3 {x!r},{y!r},{z!r} --crs EPSG:9999999",
            f"reference R4 {y!r},{x!r},{z!r} --crs {ZONE52}",
            f"reference R5 {x!r},{y!r} --crs {ZONE52}",
            "list",
        ])
        self.assertIn("expected a code such as EPSG:32652+5773", bad.stderr)
        self.assertIn("outside the area of use", bad.stderr)
        self.assertIn("are the coordinates in the CRS's axis order?", bad.stderr)
        self.assertIn("has 2 values", bad.stderr)
        self.assertEqual(set(self.references(bad.stdout)), {"R1", "R2"})

    def test_observer_positions_in_a_crs_give_the_targets_of_wgs84_ones(self):
        source = os.path.join(RESOURCES, "example-observations.csv")
        with open(source, newline="") as f:
            rows = list(csv.DictReader(f))
        xyz = cs2cs([(float(r["lat"]), float(r["lon"]), float(r["h"])) for r in rows], ZONE52)
        utm = self.path("obs-utm.csv")
        swapped = self.path("obs-swapped.csv")
        for path, order in ((utm, (0, 1, 2)), (swapped, (1, 0, 2))):
            with open(path, "w", newline="") as f:
                fields = [k for k in rows[0] if k not in ("lat", "lon", "h")] + ["x", "y", "z"]
                w = csv.DictWriter(f, fieldnames=fields)
                w.writeheader()
                for r, p in zip(rows, xyz):
                    out = {k: v for k, v in r.items() if k in fields}
                    out.update({"x": repr(p[order[0]]), "y": repr(p[order[1]]), "z": repr(p[order[2]])})
                    w.writerow(out)
        a, b = self.path("a.gpkg"), self.path("b.gpkg")
        run("new", a)
        run("new", b)
        run("import", a, source, "--session", "s")
        run("import", b, utm, "--session", "s", "--observer-crs", ZONE52)
        ta, tb = run_json("targets", a), run_json("targets", b)
        self.assertEqual([t["name"] for t in ta], [t["name"] for t in tb])
        for x, y in zip(ta, tb):
            self.assertAlmostEqual(x["lat"], y["lat"], delta=1e-8, msg=x["name"])
            self.assertAlmostEqual(x["lon"], y["lon"], delta=1e-8, msg=x["name"])
            self.assertAlmostEqual(x["h"], y["h"], delta=1e-3, msg=x["name"])
        # Refusals, nothing imported: swapped axes, a WGS84 file, an unknown code, a device log.
        c = self.path("c.gpkg")
        run("new", c)
        p = run("import", c, swapped, "--observer-crs", ZONE52, check=False)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn(f"{swapped}:2: column x, y, z", p.stderr)
        self.assertIn("outside the area of use", p.stderr)
        self.assertIn("E (Easting, metre), N (Northing, metre)", p.stderr)
        p = run("import", c, source, "--observer-crs", ZONE52, check=False)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("missing column 'x'", p.stderr)
        self.assertIn("observer x, y, z in WGS 84 / UTM zone 52N + EGM96 height", p.stderr)
        p = run("import", c, utm, "--observer-crs", "EPSG:9999999", check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("--observer-crs", p.stderr)
        p = run("import", c, os.path.join(RESOURCES, "sample-survey.nmea"), "--observer-crs", ZONE52, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("device log", p.stderr)
        self.assertNotIn("obs", run("sessions", c).stdout)


class MergeKeepsTheCrs(unittest.TestCase):
    def test_the_first_inputs_crs_is_recorded_and_a_different_one_said(self):
        with tempfile.TemporaryDirectory() as tmp:
            obs = os.path.join(RESOURCES, "example-observations.csv")
            a, b, out = (os.path.join(tmp, n) for n in ("a.gpkg", "b.gpkg", "out.gpkg"))
            run("new", a, "--crs", "EPSG:32652")
            run("new", b, "--crs", ZONE51)
            run("import", a, obs, "--session", "one")
            other = os.path.join(tmp, "other.csv")
            observations(other, (45.0, 125.998, 200.0), ACROSS)
            run("import", b, other, "--session", "two")
            p = run("merge", out, a, b)
            self.assertIn(f"{b}: its project CRS {ZONE51} is not EPSG:32652", p.stderr)
            with sqlite3.connect(out) as db:
                self.assertEqual(db.execute("SELECT value FROM app_meta WHERE key = 'crs'").fetchone(),
                                 ("EPSG:32652",))
                srs_id, = db.execute("SELECT value FROM app_meta WHERE key = 'crs_srs_id'").fetchone()
                row = db.execute("SELECT organization, organization_coordsys_id, srs_name FROM gpkg_spatial_ref_sys "
                                 "WHERE srs_id = ?", (int(srs_id),)).fetchone()
            self.assertEqual(row[:2], ("EPSG", 32652))
            self.assertIn("UTM zone 52N", row[2])
            self.assertIn("EPSG:32652", run("crs", out).stdout)
            # Both sessions are shown in it.
            self.assertEqual({t["crs"]["code"] for t in run_json("targets", out, "--session", "two")}, {"EPSG:32652"})
            # Merged again into OUT, nothing changes and OUT's own CRS stays.
            again = run_json("merge", out, b)
            self.assertFalse(again["changed"])
            self.assertEqual(again["crs_disagreements"][0]["kept"], "EPSG:32652")


if __name__ == "__main__":
    unittest.main()
