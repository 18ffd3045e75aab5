"""Positions, angles and lengths in the forms a surveyor types them: degrees-minutes-seconds with
hemispheres against GeoConvert (GeographicLib's own tool, run as a separate program), feet and US
survey feet and mils against their definitions (0.3048 m, 1200/3937 m, 6400 to the circle), the
zenith distance, --units and --angle-units for the tables; and every new form's refusal."""

import json
import math
import os
import shutil
import subprocess
import tempfile
import unittest

from tnavcli import TNAV, run, UsageErrors

FOOT = 0.3048
US_FOOT = 1200 / 3937
MIL = 360 / 6400


def geoconvert(text):
    """(lat, lon) of GeoConvert for `text` ("LAT LON" in any DMS form it reads)."""
    out = subprocess.run(["GeoConvert", "-p", "9"], input=text + "\n", capture_output=True, text=True,
                         check=True).stdout
    lat, lon = out.split()[:2]
    return float(lat), float(lon)


def survey(gpkg, lines, *args):
    return subprocess.run([TNAV, "survey", gpkg, "--no-window", *args], input="\n".join(lines) + "\n",
                          capture_output=True, text=True, timeout=120)


def locate(observer="45,126,200", heading="30", pitch="2", rng="1000", *extra):
    return json.loads(run("locate", "--observer", observer, "--heading", heading, "--pitch", pitch, "--range", rng,
                          *extra, "--json").stdout)


class InputForms(UsageErrors, unittest.TestCase):
    @unittest.skipIf(shutil.which("GeoConvert") is None, "GeoConvert (geographiclib-tools) is not installed")
    def test_dms_observer_is_the_point_geoconvert_reads(self):
        for lat, lon in (("45°30'12.5\"N", "126°15'30\"E"), ("45:30:12.5N", "126:15:30E"), ("45.5N", "126.25E"),
                         ("33:52:10S", "151:12:30E"), ("S12d30'", "W70d15'")):
            want_lat, want_lon = geoconvert(f"{lat} {lon}")
            j = locate(f"{lat},{lon},200", "0", "0", "1")
            plain = locate(f"{want_lat!r},{want_lon!r},200", "0", "0", "1")
            self.assertAlmostEqual(j["lat"], plain["lat"], delta=1e-12, msg=lat)
            self.assertAlmostEqual(j["lon"], plain["lon"], delta=1e-12, msg=lon)
        proc = run("inverse", "--from", "45:00:00N,126:00:00E,0", "--to", "45:00:36N,126E,0", "--json")
        self.assertAlmostEqual(json.loads(proc.stdout)["azimuth"], 0, delta=1e-9)

    def test_feet_and_us_survey_feet_and_mils(self):
        base = locate()
        feet = locate("45,126,656.168ft", "30", "2", "3280.84ft")
        self.assertAlmostEqual(feet["h"], locate("45,126,%r" % (656.168 * FOOT), "30", "2", "%r" % (3280.84 * FOOT))["h"],
                               delta=1e-9)
        us = locate("45,126,200m", "30", "2", "3280.8333usft")
        self.assertAlmostEqual(us["enu"][1], locate("45,126,200", "30", "2", "%r" % (3280.8333 * US_FOOT))["enu"][1],
                               delta=1e-9)
        # 533.333... mil is 30 degrees; 35.5556 mil about 2 degrees.
        mils = locate("45,126,200", "%rmil" % (30 / MIL), "%rmil" % (2 / MIL), "1000")
        for key in ("lat", "lon", "h"):
            self.assertAlmostEqual(mils[key], base[key], delta=1e-9, msg=key)
        dms = locate("45,126,200", "30:00:00", "2°0'0\"", "1000m")
        self.assertAlmostEqual(dms["h"], base["h"], delta=1e-9)

    def test_the_zenith_distance_is_the_complement_of_the_vertical_angle(self):
        base = locate()
        proc = run("locate", "--observer", "45,126,200", "--heading", "30", "--zenith", "88", "--range", "1000", "--json")
        zenith = json.loads(proc.stdout)
        self.assertAlmostEqual(zenith["h"], base["h"], delta=1e-9)
        self.assert_usage_error(run("locate", "--observer", "45,126,200", "--heading", "30", "--zenith", "190",
                                    "--range", "1000", check=False), "--zenith", "'190'", "[0, 180]")
        self.assert_usage_error(run("locate", "--observer", "45,126,200", "--heading", "30", "--range", "1000",
                                    check=False), "--pitch", "--zenith")
        self.assert_usage_error(run("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2",
                                    "--zenith", "88", "--range", "1000", check=False), "excludes")

    def test_refusals_name_the_option_and_what_was_expected(self):
        def loc(**kw):
            args = {"--observer": "45,126,200", "--heading": "30", "--pitch": "2", "--range": "1000"}
            args.update({"--" + k: v for k, v in kw.items()})
            return run("locate", *[x for kv in args.items() for x in kv], check=False)

        self.assert_usage_error(loc(observer="45°90',126,200"), "--observer", "latitude", "45°90'",
                                "minutes 90 not in range [0, 60)")
        self.assert_usage_error(loc(observer="45:30:75N,126,200"), "--observer", "seconds 75 not in range [0, 60)")
        self.assert_usage_error(loc(observer="126E,45N,200"), "--observer", "latitude '126E'",
                                "hemisphere of a longitude", "latitude first")
        self.assert_usage_error(loc(observer="45N,45N,200"), "--observer", "longitude '45N'",
                                "hemisphere of a latitude")
        self.assert_usage_error(loc(observer="95N,126,200"), "--observer", "'95N'", "[-90, 90]")
        self.assert_usage_error(loc(observer="45,126,200yd"), "--observer", "'200yd'", "not a number or a length",
                                "3280ft")
        self.assert_usage_error(loc(range="3280feet"), "--range", "'3280feet'", "3280usft")
        self.assert_usage_error(loc(heading="30N"), "--heading", "'30N'", "hemisphere")
        self.assert_usage_error(loc(pitch="2:75"), "--pitch", "minutes 75")
        self.assert_usage_error(loc(heading="12.5.3mil"), "--heading", "'12.5.3mil'", "mils")
        self.assert_usage_error(loc(range="0ft"), "--range", "'0ft'", "> 0")
        self.assert_usage_error(run("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2",
                                    "--range", "1000", "--units", "yd", check=False),
                                "--units", "'yd'", "m, ft (0.3048 m) or usft")
        self.assert_usage_error(run("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2",
                                    "--range", "1000", "--angle-units", "grad", check=False),
                                "--angle-units", "'grad'", "deg or mil")

    def test_units_and_angle_units_change_the_tables_only(self):
        proc = run("inverse", "--from", "45,126,0", "--to", "45.001,126.001,10", "--units", "ft", "--angle-units", "mil")
        j = json.loads(run("inverse", "--from", "45,126,0", "--to", "45.001,126.001,10", "--json").stdout)
        rows = {line[:19].strip(): line[19:].split() for line in proc.stdout.splitlines()[1:]}
        self.assertAlmostEqual(float(rows["slant range"][0]), j["slant_range"] / FOOT, delta=1e-5)
        self.assertEqual(rows["slant range"][1], "ft")
        self.assertAlmostEqual(float(rows["height difference"][0]), 10 / FOOT, delta=1e-5)
        self.assertAlmostEqual(float(rows["azimuth"][0]), j["azimuth"] / MIL, delta=1e-7)
        self.assertEqual(rows["azimuth"][1], "mil")
        us = run("inverse", "--from", "45,126,0", "--to", "45,126,100", "--units", "usft").stdout
        self.assertIn("%.6f usft" % (100 / US_FOOT), us)
        # JSON stays in metres and degrees.
        same = json.loads(run("inverse", "--from", "45,126,0", "--to", "45.001,126.001,10", "--units", "ft",
                              "--angle-units", "mil", "--json").stdout)
        self.assertEqual(same, j)

    def test_the_survey_shell_takes_the_same_forms(self):
        with tempfile.TemporaryDirectory() as tmp:
            gpkg = os.path.join(tmp, "p.gpkg")
            run("new", gpkg)
            proc = survey(gpkg, [
                "observer 45:00:00N,126:00:00E,656.168ft 533.3333333333mil 2:00:00",
                "shoot 3280.84ft mast",
                "reference R1 45:00:10N,126:00:05E,200m 5cm",
                "reference R1 45:00:10N,126:00:05E,200m 0.1ft",
                "shoot 30 2 1000 T9",
                "observer 126E,45N,200",
                "shoot 30 95:00 100",
                "observer",
                "measure mast T9 --units ft --angle-units mil",
                "measure mast T9",
            ])
            self.assertEqual(proc.returncode, 0, proc.stderr)
            errors = [line for line in proc.stderr.splitlines() if line.startswith("error:")]
            self.assertEqual(len(errors), 3, proc.stderr)
            self.assertIn("'5cm'", errors[0])
            self.assertIn("hemisphere of a longitude", errors[1])
            self.assertIn("pitch", errors[2])
            targets = {t["name"]: t for t in json.loads(run("targets", gpkg, "--json").stdout)}
            want = locate("45,126,%r" % (656.168 * FOOT), "30", "2", "%r" % (3280.84 * FOOT))
            self.assertAlmostEqual(targets["mast"]["lat"], want["lat"], delta=1e-9)
            self.assertAlmostEqual(targets["mast"]["h"], want["h"], delta=1e-6)
            self.assertIn("pitch (vertical angle)", proc.stdout)
            # The line's --units holds for that line only.
            self.assertEqual(proc.stdout.count(" ft +- "), 3, proc.stdout)
            self.assertEqual(proc.stdout.count(" mil +- "), 2, proc.stdout)
            self.assertGreaterEqual(proc.stdout.count(" m +- "), 3, proc.stdout)


RESOURCES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "resources")


def srs_rows(gpkg):
    """{srs_id: (organization, organization_coordsys_id, definition_12_063)} as GDAL's ogrinfo reads them."""
    out = subprocess.run(["ogrinfo", "-q", "-ro", gpkg, "-sql",
                          "SELECT srs_id, organization, organization_coordsys_id, definition_12_063 "
                          "FROM gpkg_spatial_ref_sys"], capture_output=True, text=True, check=True).stdout
    rows, current = {}, {}
    for line in out.splitlines():
        line = line.strip()
        for key in ("srs_id", "organization", "organization_coordsys_id", "definition_12_063"):
            if line.startswith(key + " ("):
                current[key] = line.split("=", 1)[1].strip()
        if "definition_12_063" in current:
            rows[int(current["srs_id"])] = (current["organization"], int(current["organization_coordsys_id"]),
                                            current["definition_12_063"])
            current = {}
    return rows


@unittest.skipIf(shutil.which("ogrinfo") is None or shutil.which("cs2cs") is None, "GDAL or cs2cs missing")
class ProjectCrs(unittest.TestCase):
    def test_new_with_a_crs_records_it_for_a_gis_and_makes_it_the_default(self):
        from osgeo import osr
        with tempfile.TemporaryDirectory() as tmp:
            gpkg = os.path.join(tmp, "p.gpkg")
            self.assertIn("project CRS EPSG:32652+5773", run("new", gpkg, "--crs", "EPSG:32652+5773").stdout)
            shown = json.loads(run("crs", gpkg, "--json").stdout)
            self.assertEqual((shown["code"], shown["organization"]), ("EPSG:32652+5773", "NONE"))
            self.assertGreaterEqual(shown["srs_id"], 100000)
            rows = srs_rows(gpkg)
            self.assertIn(4979, rows)  # the layers' CRS stays
            organization, _, wkt = rows[shown["srs_id"]]
            recorded = osr.SpatialReference()
            self.assertEqual(recorded.ImportFromWkt(wkt), 0)
            expected = osr.SpatialReference()
            expected.SetFromUserInput("EPSG:32652+5773")
            self.assertTrue(recorded.IsSame(expected), wkt)
            proc = subprocess.run(["/usr/bin/python3", "-m", "osgeo_utils.samples.validate_gpkg", gpkg],
                                  capture_output=True, text=True)
            self.assertEqual(proc.returncode, 0, proc.stdout + proc.stderr)

            run("import", gpkg, os.path.join(RESOURCES, "example-observations.csv"),
                "--references", os.path.join(RESOURCES, "example-references.csv"))
            targets = json.loads(run("targets", gpkg, "--json").stdout)
            self.assertTrue(all(t["crs"]["code"] == "EPSG:32652+5773" for t in targets))
            text = "".join(f"{t['lat']!r} {t['lon']!r} {t['h']!r}\n" for t in targets)
            truth = subprocess.run(["cs2cs", "-d", "8", "EPSG:4979", "EPSG:32652+5773"], input=text,
                                   capture_output=True, text=True, check=True).stdout.splitlines()
            for t, line in zip(targets, truth):
                x, y, z = map(float, line.split()[:3])
                self.assertAlmostEqual(t["crs"]["x"], x, delta=1e-3)
                self.assertAlmostEqual(t["crs"]["y"], y, delta=1e-3)
                self.assertAlmostEqual(t["crs"]["z"], z, delta=1e-3)
            # An explicit --crs overrides it; measure, locate --project and the CSV export take it.
            other = json.loads(run("targets", gpkg, "--crs", "EPSG:32651", "--json").stdout)
            self.assertTrue(all(t["crs"]["code"] == "EPSG:32651" for t in other))
            m = json.loads(run("measure", gpkg, targets[0]["name"], targets[1]["name"], "--json").stdout)
            self.assertEqual(m["crs"]["code"], "EPSG:32652+5773")
            loc = json.loads(run("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range",
                                 "1000", "--project", gpkg, "--json").stdout)
            self.assertEqual(loc["crs"]["code"], "EPSG:32652+5773")
            csv_out = os.path.join(tmp, "t.csv")
            run("export", gpkg, "--format", "csv", "-o", csv_out)
            with open(csv_out, encoding="utf-8") as f:
                self.assertTrue(f.readline().rstrip().endswith("x,y,z,crs"))
            geojson = os.path.join(tmp, "t.geojson")
            run("export", gpkg, "--format", "geojson", "-o", geojson)  # WGS84 by definition: not refused

            # Changed: the old row goes, the new one has its own EPSG code; then removed.
            changed = json.loads(run("crs", gpkg, "EPSG:32651", "--json").stdout)
            self.assertEqual((changed["srs_id"], changed["organization"]), (32651, "EPSG"))
            rows = srs_rows(gpkg)
            self.assertNotIn(shown["srs_id"], rows)
            self.assertEqual(rows[32651][:2], ("EPSG", 32651))
            refused = run("crs", gpkg, "EPSG:999999", check=False)
            self.assertEqual(refused.returncode, 2, refused.stderr)
            self.assertIn("CODE: ", refused.stderr)
            self.assertEqual(json.loads(run("crs", gpkg, "--json").stdout)["code"], "EPSG:32651")
            run("crs", gpkg, "--unset")
            self.assertIsNone(json.loads(run("crs", gpkg, "--json").stdout))
            self.assertNotIn(32651, srs_rows(gpkg))
            # Without it, the session's own grid: the UTM zone of its origin.
            self.assertEqual(json.loads(run("targets", gpkg, "--json").stdout)[0]["crs"]["source"], "session origin")
            bad = run("new", os.path.join(tmp, "q.gpkg"), "--crs", "foo", check=False)
            self.assertEqual(bad.returncode, 2)
            self.assertIn("--crs", bad.stderr)
            self.assertFalse(os.path.exists(os.path.join(tmp, "q.gpkg")))


if __name__ == "__main__":
    unittest.main()
