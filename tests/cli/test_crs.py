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


if __name__ == "__main__":
    unittest.main()
