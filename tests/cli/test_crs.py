"""Coordinate reference systems and heights above the geoid (--crs, --geoid, --strict-crs) against
cs2cs (Debian's proj-bin, PROJ's own command-line tool, run here as a separate program): locate,
inverse, targets and measure; the refusals (an unknown code, a point outside the area of use) and
the warning for a transformation whose grid is not installed (EPSG:27700+5701 needs OSTN15 and
OSGM15, which proj-data does not ship)."""

import json
import os
import shutil
import subprocess
import tempfile
import unittest

from tnavcli import run

HERE = os.path.dirname(os.path.abspath(__file__))
RESOURCES = os.path.join(HERE, "..", "..", "resources")
UTM_EGM96 = "EPSG:32652+5773"


def cs2cs(points, target, source="EPSG:4979"):
    """[(x, y, z)] of cs2cs for `points` (lat, lon, h in EPSG:4979's order)."""
    text = "".join(f"{a!r} {b!r} {c!r}\n" for a, b, c in points)
    out = subprocess.run(["cs2cs", "-d", "8", source, target], input=text, capture_output=True, text=True,
                         check=True).stdout
    return [tuple(float(v) for v in line.split()[:3]) for line in out.splitlines()]


@unittest.skipIf(shutil.which("cs2cs") is None, "cs2cs (proj-bin) is not installed")
class Crs(unittest.TestCase):
    LOCATE = ("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1000")

    def test_locate_matches_cs2cs_and_the_geoid_height_pro_js_egm96_heights(self):
        j = json.loads(run(*self.LOCATE, "--crs", UTM_EGM96, "--json").stdout)
        (x, y, z), = cs2cs([(j["lat"], j["lon"], j["h"])], UTM_EGM96)
        self.assertEqual(j["crs"]["code"], UTM_EGM96)
        self.assertAlmostEqual(j["crs"]["x"], x, delta=1e-3)
        self.assertAlmostEqual(j["crs"]["y"], y, delta=1e-3)
        self.assertAlmostEqual(j["crs"]["z"], z, delta=1e-3)
        (_, _, height), = cs2cs([(j["lat"], j["lon"], j["h"])], "EPSG:4326+5773")
        self.assertIn("EGM96", j["geoid"]["model"])
        self.assertAlmostEqual(j["geoid"]["height"], height, delta=1e-3)
        self.assertAlmostEqual(j["geoid"]["separation"], j["h"] - height, delta=1e-3)
        # The keys without --crs are there, unchanged.
        plain = json.loads(run(*self.LOCATE, "--json").stdout)
        for key, value in plain.items():
            self.assertEqual(j[key], value, key)
        self.assertNotIn("crs", plain)
        self.assertNotIn("geoid", plain)

    def test_locate_text_names_the_crs_its_axes_and_the_geoid(self):
        out = run(*self.LOCATE, "--crs", UTM_EGM96).stdout
        self.assertIn("WGS 84 / UTM zone 52N + EGM96 height (EPSG:32652+5773)", out)
        self.assertIn("E N H", out)
        self.assertIn("above geoid H", out)
        self.assertIn("EGM96", out)
        # Another geoid grid by name: the same EGM96 grid gives the same height.
        j = json.loads(run(*self.LOCATE, "--geoid", "egm96_15.gtx", "--json").stdout)
        self.assertNotIn("crs", j)
        self.assertIn("egm96_15.gtx", j["geoid"]["model"])

    def test_a_geographic_crs_is_latitude_then_longitude(self):
        j = json.loads(run(*self.LOCATE, "--crs", "EPSG:4326", "--json").stdout)
        self.assertEqual(j["crs"]["axes"], ["Lat", "Lon", "h"])
        self.assertAlmostEqual(j["crs"]["x"], j["lat"], delta=1e-12)
        self.assertAlmostEqual(j["crs"]["y"], j["lon"], delta=1e-12)
        self.assertAlmostEqual(j["crs"]["z"], j["h"], delta=1e-9)  # no vertical part: h

    def test_inverse_gives_both_points(self):
        frm, to = (45.0, 126.0, 200.0), (45.0077875635, 126.0063381712, 234.977857)
        j = json.loads(run("inverse", "--from", "45,126,200", "--to", "45.0077875635,126.0063381712,234.977857",
                           "--crs", UTM_EGM96, "--json").stdout)
        (fx, fy, fz), (tx, ty, tz) = cs2cs([frm, to], UTM_EGM96)
        self.assertAlmostEqual(j["crs"]["from"]["x"], fx, delta=1e-3)
        self.assertAlmostEqual(j["crs"]["from"]["z"], fz, delta=1e-3)
        self.assertAlmostEqual(j["crs"]["to"]["y"], ty, delta=1e-3)
        self.assertAlmostEqual(j["crs"]["x"], tx, delta=1e-3)  # the contract form: the `to` point
        self.assertAlmostEqual(j["crs"]["z"], tz, delta=1e-3)
        self.assertAlmostEqual(j["geoid"]["height_difference"], tz - fz, delta=1e-3)
        self.assertAlmostEqual(j["height_difference"], 34.977857, delta=1e-9)

    def test_targets_and_measure_match_cs2cs(self):
        with tempfile.TemporaryDirectory() as tmp:
            project = os.path.join(tmp, "p.gpkg")
            run("new", project)
            run("import", project, os.path.join(RESOURCES, "example-observations.csv"),
                "--references", os.path.join(RESOURCES, "example-references.csv"))
            targets = json.loads(run("targets", project, "--crs", UTM_EGM96, "--json").stdout)
            self.assertGreater(len(targets), 3)
            truth = cs2cs([(t["lat"], t["lon"], t["h"]) for t in targets], UTM_EGM96)
            heights = cs2cs([(t["lat"], t["lon"], t["h"]) for t in targets], "EPSG:4326+5773")
            for t, (x, y, z), (_, _, height) in zip(targets, truth, heights):
                self.assertAlmostEqual(t["crs"]["x"], x, delta=1e-3, msg=t["name"])
                self.assertAlmostEqual(t["crs"]["y"], y, delta=1e-3, msg=t["name"])
                self.assertAlmostEqual(t["crs"]["z"], z, delta=1e-3, msg=t["name"])
                self.assertAlmostEqual(t["geoid"]["height"], height, delta=1e-3, msg=t["name"])
            shots = json.loads(run("targets", project, "--shots", "--crs", UTM_EGM96, "--json").stdout)
            self.assertTrue(all("crs" in s and "geoid" in s for s in shots))
            a, b = targets[0], targets[1]
            m = json.loads(run("measure", project, a["name"], b["name"], "--crs", UTM_EGM96, "--json").stdout)
            self.assertEqual((m["from"], m["to"]), (a["name"], b["name"]))
            self.assertAlmostEqual(m["crs"]["from"]["x"], a["crs"]["x"], delta=1e-6)
            self.assertAlmostEqual(m["crs"]["to"]["y"], b["crs"]["y"], delta=1e-6)
            self.assertAlmostEqual(m["geoid"]["to"]["height"], b["geoid"]["height"], delta=1e-6)
            text = run("targets", project, "--crs", UTM_EGM96).stdout
            self.assertIn("E (Easting, metre), N (Northing, metre), H (Gravity-related height, metre)", text)
            refused = run("measure", project, "--all", "--crs", UTM_EGM96, check=False)
            self.assertEqual(refused.returncode, 2)
            self.assertIn("for one pair", refused.stderr)

    def test_an_unknown_code_is_refused(self):
        for code in ("EPSG:9999999", "notacrs", ""):
            p = run(*self.LOCATE, "--crs", code, check=False)
            self.assertEqual(p.returncode, 2, code)
            self.assertIn("--crs", p.stderr)
            self.assertIn("expected a code such as EPSG:32652+5773", p.stderr)
        p = run(*self.LOCATE, "--geoid", "no_such_geoid.gtx", check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("no_such_geoid.gtx", p.stderr)

    def test_a_point_outside_the_area_of_use_is_refused_with_the_area(self):
        p = run(*self.LOCATE, "--crs", "EPSG:27700", "--json", check=False)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("outside the area of use", p.stderr)
        self.assertIn("United Kingdom", p.stderr)
        self.assertEqual(p.stdout, "")

    def test_a_missing_grid_is_a_warning_or_strictly_a_refusal(self):
        shot = ("locate", "--observer", "52,-1,200", "--heading", "30", "--pitch", "2", "--range", "1000")
        p = run(*shot, "--crs", "EPSG:27700+5701", "--json")
        self.assertIn("warning", p.stderr)
        self.assertIn("ballpark", p.stderr)
        self.assertIn("uk_os_OSTN15_NTv2_OSGBtoETRS.tif", p.stderr)
        self.assertFalse(json.loads(p.stdout)["crs"]["exact"])
        strict = run(*shot, "--crs", "EPSG:27700+5701", "--strict-crs", check=False)
        self.assertEqual(strict.returncode, 2)
        self.assertIn("--strict-crs", strict.stderr)
        self.assertEqual(strict.stdout, "")
        exact = run(*shot, "--crs", "EPSG:27700", "--strict-crs", "--json")
        self.assertEqual(exact.stderr, "")
        self.assertTrue(json.loads(exact.stdout)["crs"]["exact"])



def close(testcase, a, b, path="", tolerance=1e-6):
    """Every number of `a` within `tolerance` of `b`'s (absolute, or relative for large ones)."""
    if isinstance(a, dict):
        testcase.assertEqual(set(a), set(b), path)
        for k in a:
            close(testcase, a[k], b[k], f"{path}.{k}", tolerance)
    elif isinstance(a, list):
        testcase.assertEqual(len(a), len(b), path)
        for i, (x, y) in enumerate(zip(a, b)):
            close(testcase, x, y, f"{path}[{i}]", tolerance)
    elif isinstance(a, float) and isinstance(b, (int, float)):
        testcase.assertLessEqual(abs(a - b), tolerance * max(1.0, abs(b)), path)
    else:
        testcase.assertEqual(a, b, path)


@unittest.skipIf(shutil.which("cs2cs") is None, "cs2cs (proj-bin) is not installed")
class ReferencesInACrs(unittest.TestCase):
    """The example survey's reference points in UTM 52N with EGM96 heights (converted by cs2cs)
    calibrate the session exactly as the same points in WGS84 do."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.obs = os.path.join(RESOURCES, "example-observations.csv")
        self.wgs84 = os.path.join(RESOURCES, "example-references.csv")
        with open(self.wgs84) as f:
            rows = [line.strip().split(",") for line in f if line.strip()][1:]
        points = cs2cs([(float(r[1]), float(r[2]), float(r[3])) for r in rows], UTM_EGM96)
        self.utm = os.path.join(self.tmp.name, "ref-utm.csv")
        with open(self.utm, "w") as f:
            f.write("name,x,y,z,sigma\n")
            for r, (x, y, z) in zip(rows, points):
                f.write(f"{r[0]},{x!r},{y!r},{z!r},{r[4]}\n")
        self.points = {r[0]: p for r, p in zip(rows, points)}

    def tearDown(self):
        self.tmp.cleanup()

    def project(self, name, *references):
        path = os.path.join(self.tmp.name, name)
        run("new", path)
        run("import", path, self.obs, "--references", *references)
        return path

    def test_a_calibration_from_utm_references_is_the_calibration_from_wgs84_ones(self):
        a = self.project("a.gpkg", self.wgs84)
        b = self.project("b.gpkg", self.utm, "--references-crs", UTM_EGM96)
        ca = json.loads(run("calibrate", a, "--estimate", "scale,offset", "--json").stdout)
        cb = json.loads(run("calibrate", b, "--estimate", "scale,offset", "--json").stdout)
        close(self, cb, ca)
        ta = json.loads(run("targets", a, "--json").stdout)
        tb = json.loads(run("targets", b, "--json").stdout)
        for x, y in zip(ta, tb):
            self.assertAlmostEqual(x["lat"], y["lat"], delta=1e-9)
            self.assertAlmostEqual(x["lon"], y["lon"], delta=1e-9)
            self.assertAlmostEqual(x["h"], y["h"], delta=1e-3)
        # calibrate of an observation CSV takes them too.
        csv_a = json.loads(run("calibrate", self.obs, "--references", self.wgs84, "--json").stdout)
        csv_b = json.loads(run("calibrate", self.obs, "--references", self.utm, "--references-crs", UTM_EGM96,
                               "--json").stdout)
        close(self, csv_b, csv_a)

    def test_swapped_axes_are_refused_with_the_axis_order(self):
        swapped = os.path.join(self.tmp.name, "swapped.csv")
        with open(swapped, "w") as f:
            f.write("name,x,y,z\n")
            for name, (x, y, z) in self.points.items():
                f.write(f"{name},{y!r},{x!r},{z!r}\n")
        path = os.path.join(self.tmp.name, "c.gpkg")
        run("new", path)
        p = run("import", path, self.obs, "--references", swapped, "--references-crs", UTM_EGM96, check=False)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn(f"{swapped}:2: column x, y, z", p.stderr)
        self.assertIn("E (Easting, metre), N (Northing, metre), H (Gravity-related height, metre)", p.stderr)
        self.assertIn("outside the area of use", p.stderr)
        self.assertEqual(run("sessions", path).stdout.count("example-observations"), 0)
        # EPSG:4326 is latitude, longitude: a file in longitude, latitude order is refused.
        lonlat = os.path.join(self.tmp.name, "lonlat.csv")
        with open(lonlat, "w") as f:
            f.write("name,x,y,z\nR1,126.02433786,45.01589013,190.7\n")
        p = run("import", path, self.obs, "--references", lonlat, "--references-crs", "EPSG:4326", check=False)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn(f"{lonlat}:2: column x, y, z", p.stderr)
        self.assertIn("Lat (Geodetic latitude, degree), Lon (Geodetic longitude, degree)", p.stderr)
        # A WGS84 file under --references-crs: its header names the columns expected.
        p = run("import", path, self.obs, "--references", self.wgs84, "--references-crs", UTM_EGM96, check=False)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("missing column 'x'", p.stderr)
        self.assertIn("x, y, z in WGS 84 / UTM zone 52N + EGM96 height", p.stderr)
        p = run("import", path, self.obs, "--references-crs", UTM_EGM96, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("--references-crs", p.stderr)

@unittest.skipIf(shutil.which("cs2cs") is None, "cs2cs (proj-bin) is not installed")
class Export(unittest.TestCase):
    """The CSV export's x, y, z in the CRS against cs2cs; the KML's absolute altitudes, read by
    GDAL, against PROJ's EGM96 heights (EPSG:4326+5773)."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.project = os.path.join(self.tmp.name, "p.gpkg")
        run("new", self.project)
        run("import", self.project, os.path.join(RESOURCES, "example-observations.csv"),
            "--references", os.path.join(RESOURCES, "example-references.csv"))
        self.targets = {t["name"]: t for t in json.loads(run("targets", self.project, "--json").stdout)}

    def tearDown(self):
        self.tmp.cleanup()

    def test_the_csv_has_x_y_z_in_the_crs(self):
        out = os.path.join(self.tmp.name, "t.csv")
        run("export", self.project, "--format", "csv", "-o", out, "--crs", UTM_EGM96)
        import csv
        with open(out, newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), len(self.targets))
        truth = cs2cs([(float(r["lat"]), float(r["lon"]), float(r["h"])) for r in rows], UTM_EGM96)
        for r, (x, y, z) in zip(rows, truth):
            self.assertAlmostEqual(float(r["x"]), x, delta=1e-3, msg=r["name"])
            self.assertAlmostEqual(float(r["y"]), y, delta=1e-3, msg=r["name"])
            self.assertAlmostEqual(float(r["z"]), z, delta=1e-3, msg=r["name"])
        self.assertEqual({r["crs"] for r in rows}, {UTM_EGM96})
        # Without --crs (and no project CRS): the UTM zone of the session's origin, here the same one.
        plain = os.path.join(self.tmp.name, "plain.csv")
        run("export", self.project, "--format", "csv", "-o", plain)
        with open(plain, newline="") as f:
            self.assertEqual([(r["x"], r["y"], r["z"], r["crs"]) for r in csv.DictReader(f)],
                             [(r["x"], r["y"], r["z"], r["crs"]) for r in rows])
        p = run("export", self.project, "--format", "geojson", "-o", os.path.join(self.tmp.name, "t.geojson"),
                "--crs", UTM_EGM96, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("stays in WGS84", p.stderr)

    def test_kml_altitudes_are_absolute_heights_above_egm96(self):
        try:
            from osgeo import ogr
        except ImportError:  # pragma: no cover
            self.skipTest("python3-gdal is not installed")
        out = os.path.join(self.tmp.name, "t.kml")
        run("export", self.project, "--format", "kml", "-o", out)
        with open(out) as f:
            text = f.read()
        self.assertNotIn("clampToGround", text)
        self.assertIn("<altitudeMode>absolute</altitudeMode>", text)
        ds = ogr.Open(out)
        self.assertIsNotNone(ds)
        features = [f for i in range(ds.GetLayerCount()) for f in ds.GetLayer(i)
                    if f.GetGeometryRef() is not None and f.GetGeometryRef().GetGeometryName() == "POINT"]
        self.assertEqual(len(features), len(self.targets))
        named = {f.GetField("Name"): f.GetGeometryRef() for f in features}
        names = sorted(named)
        heights = cs2cs([(self.targets[n]["lat"], self.targets[n]["lon"], self.targets[n]["h"]) for n in names],
                        "EPSG:4326+5773")
        for n, (_, _, height) in zip(names, heights):
            g = named[n]
            self.assertAlmostEqual(g.GetX(), self.targets[n]["lon"], delta=1e-9)
            self.assertAlmostEqual(g.GetY(), self.targets[n]["lat"], delta=1e-9)
            self.assertAlmostEqual(g.GetZ(), height, delta=1e-3, msg=n)


if __name__ == "__main__":
    unittest.main()
