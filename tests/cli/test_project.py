"""The project file as real clients see it: GDAL's ogrinfo, ogr2ogr and GeoPackage validator on the
files tnav writes (after new, import, a migration and GDAL's own edits), and the exports
(CSV, RFC 7946 GeoJSON, KML, Cursor-on-Target) checked against tnav's targets."""

import csv
import json
import os
import re
import sqlite3
import unittest
import xml.etree.ElementTree as ET

from projectdata import (DEMO_OBS, HAVE_GDAL, OBS_HEADER, ProjectCase, gdal, observation_rows, write_csv)
from tnavcli import run, run_json


FIXTURES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "storage", "fixtures")


def schema_version(gpkg):
    db = sqlite3.connect(gpkg)
    try:
        return db.execute("SELECT value FROM app_meta WHERE key = 'schema_version'").fetchone()[0]
    finally:
        db.close()


class Commands(ProjectCase):
    def test_help_lists_the_project_commands(self):
        out = run("--help").stdout
        for sub in ("new", "import", "sessions", "targets", "measure", "export"):
            self.assertIn(sub, out)
            run(sub, "--help")

    def test_import_sessions_targets(self):
        gpkg = self.demo()
        sessions = run_json("sessions", gpkg)
        self.assertEqual(len(sessions), 1)
        s = sessions[0]
        self.assertEqual((s["name"], s["observations"], s["targets"], s["references"]), ("demo", 4, 3, 1))
        self.assertIsNone(s["calibration"])
        targets = self.targets_json(gpkg)
        self.assertEqual([t["name"] for t in targets], ["T1", "T2", "T3"])
        for t in targets:
            for key in ("name", "lat", "lon", "h", "calibrated"):
                self.assertIn(key, t)
            self.assertIs(t["calibrated"], False)
            self.assertGreater(t["ce90"], 0)
            self.assertGreater(t["le90"], 0)
        # The target of T1 is `tnav locate` of its observation, to the batch kernel's 1e-8 m (1e-12 deg
        # is 0.1 um).
        loc = run_json("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1000")
        self.assertAlmostEqual(targets[0]["lat"], loc["lat"], delta=1e-12)
        self.assertAlmostEqual(targets[0]["lon"], loc["lon"], delta=1e-12)
        self.assertAlmostEqual(targets[0]["h"], loc["h"], delta=1e-8)
        self.assertEqual(self.targets_json(gpkg, "--raw"), targets)
        self.validate(gpkg)

    def test_default_session_is_the_file_stem(self):
        gpkg = self.path("p.gpkg")
        run("new", gpkg, "--name", "Survey 1")
        write_csv(self.path("morning.csv"), OBS_HEADER, DEMO_OBS[:2])
        out = run_json("import", gpkg, self.path("morning.csv"))
        self.assertEqual(out, {"session": "morning", "created_session": True, "observations": 2, "targets": 2,
                               "references": 0})
        self.assertEqual([s["name"] for s in run_json("sessions", gpkg)], ["morning"])

    def test_measure_and_measure_all(self):
        gpkg = self.demo()
        m = run_json("measure", gpkg, "T1", "T2", "--session", "demo")
        targets = {t["name"]: t for t in self.targets_json(gpkg)}
        inv = run_json("inverse", "--from", f"{targets['T1']['lat']!r},{targets['T1']['lon']!r},{targets['T1']['h']!r}",
                       "--to", f"{targets['T2']['lat']!r},{targets['T2']['lon']!r},{targets['T2']['h']!r}")
        self.assertEqual((m["from"], m["to"]), ("T1", "T2"))
        for key, value in inv.items():
            self.assertAlmostEqual(m[key], value, delta=1e-6)
        self.assertGreater(m["sigma"]["slant_range"], 0)
        pairs = run_json("measure", gpkg, "--all")
        self.assertEqual([(p["from"], p["to"]) for p in pairs], [("T1", "T2"), ("T1", "T3"), ("T2", "T3")])
        self.assertIn("slant range", run("measure", gpkg, "T1", "T3").stdout)

    def test_sql_injection_name_is_just_a_name(self):
        gpkg = self.path("p.gpkg")
        run("new", gpkg)
        evil = "x'); DROP TABLE targets;--"
        rows = [dict(DEMO_OBS[0], name='"' + evil.replace('"', '""') + '"')]
        write_csv(self.path("evil.csv"), OBS_HEADER, rows)
        run("import", gpkg, self.path("evil.csv"), "--session", evil)
        targets = self.targets_json(gpkg, "--session", evil)
        self.assertEqual([t["name"] for t in targets], [evil])
        self.assertEqual(targets[0]["session"], evil)
        self.validate(gpkg)


@unittest.skipUnless(HAVE_GDAL, "GDAL (gdal-bin, python3-gdal) is not installed: run scripts/install-deps.sh")
class Gdal(ProjectCase):
    def test_ogrinfo_lists_every_layer(self):
        gpkg = self.demo()
        out = gdal("ogrinfo", "-ro", "-al", "-so", gpkg).stdout
        layers = {}
        for block in out.split("Layer name: ")[1:]:
            name = block.splitlines()[0].strip()
            layers[name] = block
        self.assertEqual(set(layers), {"targets", "shots", "tracks", "stations", "reference_points",
                                       "observer_positions", "sessions", "observations", "calibrations", "app_meta",
                                       "layer_styles", "deletions"})
        self.assertIn("Geometry: 3D Line String", layers["tracks"])
        for name, count in (("targets", 3), ("shots", 3), ("stations", 2), ("reference_points", 1),
                            ("observer_positions", 4)):
            self.assertIn("Geometry: 3D Point", layers[name])
            self.assertIn(f"Feature Count: {count}", layers[name])
            self.assertIn('ID["EPSG",4979]', layers[name])
        for name, count in (("sessions", 1), ("observations", 4), ("calibrations", 0)):
            self.assertIn("Geometry: None", layers[name])
            self.assertIn(f"Feature Count: {count}", layers[name])
        # Z values and the extent that gpkg_contents keeps.
        full = gdal("ogrinfo", "-ro", "-al", gpkg, "targets").stdout
        points = re.findall(r"POINT Z \(([-\d.e]+) ([-\d.e]+) ([-\d.e]+)\)", full)
        self.assertEqual(len(points), 3)
        targets = self.targets_json(gpkg)
        for (x, y, z), t in zip(points, targets):
            self.assertAlmostEqual(float(x), t["lon"], delta=1e-9)
            self.assertAlmostEqual(float(y), t["lat"], delta=1e-9)
            self.assertAlmostEqual(float(z), t["h"], delta=1e-3)
        extent = re.search(r"Extent: \(([-\d.]+), ([-\d.]+)\) - \(([-\d.]+), ([-\d.]+)\)", layers["targets"])
        self.assertAlmostEqual(float(extent.group(1)), min(t["lon"] for t in targets), delta=1e-6)
        self.assertAlmostEqual(float(extent.group(4)), max(t["lat"] for t in targets), delta=1e-6)
        self.validate(gpkg)

    def test_ogr2ogr_geojson_and_csv_match_tnav(self):
        gpkg = self.demo()
        targets = self.targets_json(gpkg)
        gj = self.path("t.geojson")
        gdal("ogr2ogr", "-f", "GeoJSON", gj, gpkg, "targets")
        with open(gj, encoding="utf-8") as f:
            features = json.load(f)["features"]
        self.assertEqual(len(features), len(targets))
        for feature, t in zip(features, targets):
            lon, lat, h = feature["geometry"]["coordinates"]
            self.assertEqual(feature["properties"]["name"], t["name"])
            self.assertAlmostEqual(lon, t["lon"], delta=1e-9)
            self.assertAlmostEqual(lat, t["lat"], delta=1e-9)
            self.assertAlmostEqual(h, t["h"], delta=1e-3)
        out = self.path("t.csv")
        gdal("ogr2ogr", "-f", "CSV", out, gpkg, "targets", "-lco", "GEOMETRY=AS_XYZ")
        with open(out, encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        for row, t in zip(rows, targets):
            self.assertAlmostEqual(float(row["X"]), t["lon"], delta=1e-9)
            self.assertAlmostEqual(float(row["Y"]), t["lat"], delta=1e-9)
            self.assertAlmostEqual(float(row["Z"]), t["h"], delta=1e-3)

    def schema_file(self, version, name="old.gpkg"):
        """A project file of an older schema, loaded from its SQL (tests/storage/fixtures/schema-N.sql:
        session 's1' with targets T1 and T2, reference point R1 and an active calibration)."""
        gpkg = self.path(name)
        with open(os.path.join(FIXTURES, f"schema-{version}.sql"), encoding="utf-8") as f:
            sql = f.read()
        db = sqlite3.connect(gpkg)
        db.executescript(sql)
        db.close()
        return gpkg

    @staticmethod
    def shot_figures(shots):
        """What a shot has whatever schema it is read at (schema 6 adds its station and residual)."""
        keys = ("name", "session", "time", "lat", "lon", "h", "enu", "ce90", "le90", "sep", "calibrated",
                "calibration_id")
        return [{k: t[k] for k in keys} for t in shots]

    def import_more_and_check_migrated(self, gpkg):
        """A write migrates the file: it then holds the schema `tnav new` writes, every target has
        figures, and it stays valid."""
        write_csv(self.path("more.csv"), OBS_HEADER, observation_rows(5))
        run("import", gpkg, self.path("more.csv"), "--session", "s1")
        run("new", self.path("new.gpkg"))
        self.assertEqual(schema_version(gpkg), schema_version(self.path("new.gpkg")))
        targets = self.targets_json(gpkg, "--shots")
        self.assertEqual(len(targets), 7)
        # The layers schema 6 derives: one named target per name, a station.
        self.assertEqual(len(self.targets_json(gpkg)), len({t["name"] for t in targets}))
        db = sqlite3.connect(gpkg)
        self.assertEqual(db.execute("SELECT count(*) FROM targets").fetchone()[0], len({t["name"] for t in targets}))
        self.assertGreaterEqual(db.execute("SELECT count(*) FROM stations").fetchone()[0], 1)
        db.close()
        self.assertTrue(all(t["ce90"] > 0 for t in targets))
        self.assertFalse([f for f in os.listdir(self.dir) if f.endswith(".bak")])
        self.validate(gpkg)
        gdal("ogrinfo", "-ro", "-al", "-so", gpkg)
        return targets

    def test_a_first_schema_file_opens_and_migrates(self):
        gpkg = self.schema_file(1)
        self.assertEqual(schema_version(gpkg), "1")
        self.validate(gpkg)
        # Read-only commands read it as it is; a write migrates it first.
        self.assertIsNone(self.targets_json(gpkg)[0]["ce90"])
        self.import_more_and_check_migrated(gpkg)

    def test_a_second_schema_file_opens_and_migrates(self):
        gpkg = self.schema_file(2)
        self.validate(gpkg)
        # Read-only: as it is, the paper's model (every shot: the import adds shots to the names).
        before = self.targets_json(gpkg, "--shots")
        self.assertTrue(all(t["ce90"] > 0 for t in before))
        session = run_json("sessions", gpkg)[0]
        self.assertEqual(session["sensor_model"]["heading_deg"]["bias"], 0.2)
        # A write migrates it, the sessions under the paper's model.
        after = self.import_more_and_check_migrated(gpkg)
        db = sqlite3.connect(gpkg)
        self.assertEqual(db.execute("SELECT sensor_heading_bias_deg, sensor_range_bias_fraction FROM sessions").fetchone(),
                         (0.2, 0.0015))
        db.close()
        for a, b in zip(before, after):
            self.assertAlmostEqual(a["ce90"], b["ce90"], delta=1e-9)

    def test_a_third_schema_file_opens_and_migrates(self):
        gpkg = self.schema_file(3)
        self.validate(gpkg)
        before = self.shot_figures(self.targets_json(gpkg, "--shots"))
        after = self.shot_figures(self.import_more_and_check_migrated(gpkg))
        self.assertEqual(after[:len(before)], before)
        # Observations from before schema 4 (and from CSVs) have no reported sigma.
        db = sqlite3.connect(gpkg)
        self.assertEqual(db.execute("SELECT count(*) FROM observations WHERE reported_sigma_east_m IS NOT NULL")
                         .fetchone()[0], 0)
        db.close()

    def test_a_fourth_schema_file_opens_and_migrates(self):
        gpkg = self.schema_file(4)
        self.validate(gpkg)
        before = self.shot_figures(self.targets_json(gpkg, "--shots"))
        after = self.shot_figures(self.import_more_and_check_migrated(gpkg))
        self.assertEqual(after[:len(before)], before)
        db = sqlite3.connect(gpkg)
        self.assertEqual(db.execute("SELECT count(*) FROM observations WHERE reported_sigma_up_m = 0.9").fetchone()[0], 1)
        db.close()

    def test_a_sixth_schema_file_opens_and_migrates(self):
        gpkg = self.schema_file(6)
        self.validate(gpkg)
        before = self.shot_figures(self.targets_json(gpkg, "--shots"))
        after = self.import_more_and_check_migrated(gpkg)
        self.assertEqual(self.shot_figures(after)[:len(before)], before)
        # Schema 7's deletions: the migrated file takes one, stays valid, and gives it back.
        named = self.targets_json(gpkg)
        run("delete", gpkg, "--session", "s1", "--observation", str(after[0]["observation_id"]))
        self.assertEqual(self.targets_json(gpkg, "--shots")[0]["flag"], "deleted")
        self.validate(gpkg)
        run("restore", gpkg, "--session", "s1", "--observation", str(after[0]["observation_id"]))
        self.assertEqual(self.targets_json(gpkg), named)

    def test_stays_valid_after_gdal_edits_it(self):
        gpkg = self.demo()
        # Every feature layer has its R-tree, as GDAL makes them; GDAL edits a shot through its
        # triggers (which call ST_IsEmpty, ST_MinX, ...), and adds a layer of its own.
        db = sqlite3.connect(gpkg)
        for table in ("targets", "shots", "tracks", "stations", "reference_points", "observer_positions"):
            self.assertEqual(db.execute("SELECT count(*) FROM gpkg_extensions WHERE table_name = ? AND "
                                        "extension_name = 'gpkg_rtree_index'", (table,)).fetchone()[0], 1, table)
        db.close()
        gdal("ogrinfo", "-update", gpkg, "-sql", "UPDATE shots SET name = name || '-gdal' WHERE name = 'T3'")
        write_csv(self.path("notes.csv"), ["id", "text"], [{"id": "1", "text": "a note"}])
        gdal("ogr2ogr", "-update", "-append", gpkg, self.path("notes.csv"), "-nln", "notes")
        self.validate(gpkg)
        # tnav derives its targets from the shots: it reads GDAL's edit, imports into the file
        # (through the triggers) and it stays valid.
        self.assertIn("T3-gdal", [t["name"] for t in self.targets_json(gpkg)])
        write_csv(self.path("more.csv"), OBS_HEADER, observation_rows(20))
        run("import", gpkg, self.path("more.csv"), "--session", "demo")
        self.assertEqual(len(self.targets_json(gpkg, "--shots")), 23)
        db = sqlite3.connect(gpkg)
        self.assertEqual(db.execute("SELECT count(*) FROM rtree_shots_geom").fetchone()[0], 23)
        self.assertEqual(db.execute("SELECT count(*) FROM rtree_targets_geom").fetchone()[0],
                         db.execute("SELECT count(*) FROM targets").fetchone()[0])
        db.close()
        out = gdal("ogrinfo", "-ro", "-al", "-so", gpkg, "shots").stdout
        self.assertIn("Feature Count: 23", out)
        self.validate(gpkg)


class Export(ProjectCase):
    def export(self, gpkg, fmt, *args):
        out = self.path("out." + fmt)
        proc = run("export", gpkg, "--format", fmt, "-o", out, *args)
        self.assertIn("wrote", proc.stdout)
        with open(out, encoding="utf-8") as f:
            return f.read()

    def test_csv(self):
        gpkg = self.demo()
        targets = self.targets_json(gpkg)
        rows = list(csv.DictReader(self.export(gpkg, "csv").splitlines()))
        self.assertEqual([r["name"] for r in rows], [t["name"] for t in targets])
        for r, t in zip(rows, targets):
            self.assertEqual((float(r["lat"]), float(r["lon"]), float(r["h"])), (t["lat"], t["lon"], t["h"]))
            self.assertEqual(float(r["ce90"]), t["ce90"])
            self.assertEqual(r["calibrated"], "false")

    def test_geojson_is_rfc7946(self):
        gpkg = self.demo()
        targets = self.targets_json(gpkg)
        doc = json.loads(self.export(gpkg, "geojson"))
        self.assertEqual(doc["type"], "FeatureCollection")
        self.assertNotIn("crs", doc)
        self.assertEqual(len(doc["features"]), len(targets))
        for feature, t in zip(doc["features"], targets):
            self.assertEqual(feature["type"], "Feature")
            self.assertNotIn("crs", feature)
            geometry = feature["geometry"]
            self.assertEqual(geometry["type"], "Point")
            lon, lat, h = geometry["coordinates"]  # RFC 7946: lon, lat, then height
            self.assertTrue(-180 <= lon <= 180 and -90 <= lat <= 90)
            self.assertEqual((lon, lat, h), (t["lon"], t["lat"], t["h"]))
            self.assertIsInstance(feature["properties"], dict)
            self.assertEqual(feature["properties"]["name"], t["name"])
        if HAVE_GDAL:
            self.assertIn("Feature Count: 3", gdal("ogrinfo", "-ro", "-al", "-so", self.path("out.geojson")).stdout)

    def test_kml_parses(self):
        gpkg = self.demo()
        targets = self.targets_json(gpkg)
        root = ET.fromstring(self.export(gpkg, "kml").encode("utf-8"))
        ns = {"k": "http://www.opengis.net/kml/2.2"}
        self.assertEqual(root.tag, "{http://www.opengis.net/kml/2.2}kml")
        placemarks = root.findall("./k:Document/k:Folder/k:Placemark", ns)
        self.assertEqual(len(placemarks), len(targets))
        for p, t in zip(placemarks, targets):
            self.assertEqual(p.find("k:name", ns).text, t["name"])
            lon, lat, alt = map(float, p.find("k:Point/k:coordinates", ns).text.split(","))
            self.assertEqual((lon, lat), (t["lon"], t["lat"]))
            self.assertEqual(p.find("k:Point/k:altitudeMode", ns).text, "absolute")
            h = [d for d in p.findall("k:ExtendedData/k:Data", ns) if d.get("name") == "h"][0]
            self.assertEqual(float(h.find("k:value", ns).text), t["h"])

    def test_cot_events(self):
        gpkg = self.demo()
        targets = self.targets_json(gpkg)
        out = self.path("cot")
        run("export", gpkg, "--format", "cot", "-o", out)
        events = [ET.parse(os.path.join(out, n)).getroot() for n in os.listdir(out)]
        events.sort(key=lambda e: [t["name"] for t in targets].index(e.find("detail/contact").get("callsign")))
        self.assertEqual(len(events), len(targets))
        for e, t in zip(events, targets):
            self.assertEqual(e.get("version"), "2.0")
            self.assertTrue(e.get("type").startswith("a-"))
            point = e.find("point")
            self.assertEqual(float(point.get("lat")), t["lat"])
            self.assertEqual(float(point.get("hae")), t["h"])
            self.assertEqual(float(point.get("ce")), t["ce90"])
            self.assertEqual(float(point.get("le")), t["le90"])
            self.assertEqual(e.find("detail/contact").get("callsign"), t["name"])

    def test_session_filter_and_bad_format(self):
        gpkg = self.demo()
        write_csv(self.path("b.csv"), OBS_HEADER, observation_rows(4))
        run("import", gpkg, self.path("b.csv"), "--session", "b")
        rows = list(csv.DictReader(self.export(gpkg, "csv", "--session", "b").splitlines()))
        self.assertEqual(len(rows), 4)
        proc = run("export", gpkg, "--format", "shp", "-o", self.path("x"), check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("'shp'", proc.stderr)


if __name__ == "__main__":
    unittest.main()


class SensorModelPerSession(ProjectCase):
    """The sensor model kept with each session (schema 3): given at import, shown by sessions, replaced
    by the calibrated model after `tnav calibrate`; GDAL's validator after each write."""

    SENSOR = ["--sensor", "zero", "--sigma-position", "0.02,0.02,0.05", "--bias-heading", "0.3",
              "--bias-pitch", "0.15", "--sigma-heading", "0.01", "--sigma-pitch", "0.01",
              "--sigma-range", "0.02,0.0005"]

    def simulated(self):
        out = self.path("sim")
        run("simulate", "survey", "--out", out)
        return os.path.join(out, "obs.csv"), os.path.join(out, "ref.csv")

    def test_import_keeps_the_model_and_calibrate_uses_the_calibrated_one(self):
        obs, ref = self.simulated()
        gpkg = self.path("p.gpkg")
        run("new", gpkg)
        run("import", gpkg, obs, "--references", ref, "--session", "s", *self.SENSOR)
        self.validate(gpkg)
        session = run_json("sessions", gpkg)[0]
        model = session["sensor_model"]
        self.assertEqual(model["heading_deg"], {"bias": 0.3, "sigma": 0.01})
        self.assertEqual(model["pitch_deg"], {"bias": 0.15, "sigma": 0.01})
        self.assertIsNone(session["calibrated_sensor_model"])
        # The figures are the session model's: not the paper's.
        paper = self.path("paper.gpkg")
        run("new", paper)
        run("import", paper, obs, "--references", ref, "--session", "s")
        under_model = self.targets_json(gpkg)
        under_paper = self.targets_json(paper)
        self.assertNotAlmostEqual(under_model[0]["ce90"], under_paper[0]["ce90"], delta=1e-3)
        # Another model for the session is refused; the same one, or none, is accepted.
        write_csv(self.path("more.csv"), OBS_HEADER, observation_rows(3, prefix="M"))
        proc = run("import", gpkg, self.path("more.csv"), "--session", "s", "--sensor", "paper", "--bias-heading",
                   "1", check=False)
        self.assertEqual(proc.returncode, 2, proc.stderr)
        self.assertIn("another sensor model", proc.stderr)
        run("import", gpkg, self.path("more.csv"), "--session", "s")
        # Calibrate: the heading and pitch biases are estimated, so the calibrated model keeps only
        # their uncertainty and every target's CE90 shrinks.
        before = {t["name"]: t for t in self.targets_json(gpkg)}
        run("calibrate", gpkg, "--session", "s", "--json")
        self.validate(gpkg)
        session = run_json("sessions", gpkg)[0]
        calibrated = session["calibrated_sensor_model"]
        self.assertIsNotNone(calibrated)
        self.assertLess(calibrated["heading_deg"]["bias"], 0.05)
        self.assertEqual(session["sensor_model"]["heading_deg"]["bias"], 0.3)
        after = self.targets_json(gpkg)
        self.assertTrue(all(t["calibrated"] for t in after))
        for t in after:
            self.assertLess(t["ce90"], before[t["name"]]["ce90"], t["name"])
        # Imports after the calibration get the calibrated figures too, and the file stays valid.
        write_csv(self.path("late.csv"), OBS_HEADER, observation_rows(3, prefix="L"))
        run("import", gpkg, self.path("late.csv"), "--session", "s")
        self.validate(gpkg)

    def test_measure_sigmas_follow_the_sessions_model(self):
        obs, ref = self.simulated()
        zero, paper = self.path("zero.gpkg"), self.path("paper.gpkg")
        for gpkg, sensor in ((zero, ["--sensor", "zero"]), (paper, [])):
            run("new", gpkg)
            run("import", gpkg, obs, "--references", ref, "--session", "s", *sensor)
        m_zero = run_json("measure", zero, "T01", "T02")
        m_paper = run_json("measure", paper, "T01", "T02")
        self.assertEqual(m_zero["slant_range"], m_paper["slant_range"])
        # Without any error source the measure is exact; the paper's model gives metres at 1 km.
        self.assertEqual(m_zero["sigma"]["slant_range"], 0)
        self.assertGreater(m_paper["sigma"]["slant_range"], 0.1)
        all_zero = json.loads(run("measure", zero, "--all", "--json").stdout)
        # Zero but for the tracker's floor under a moving target's noise (M1): below a nanometre.
        self.assertTrue(all(p["sigma"]["slant_range"] < 1e-9 for p in all_zero))

    def test_calibrate_without_options_starts_from_the_sessions_model(self):
        obs, ref = self.simulated()
        gpkg = self.path("p.gpkg")
        run("new", gpkg)
        run("import", gpkg, obs, "--references", ref, "--session", "s", *self.SENSOR)
        j = run_json("calibrate", gpkg, "--session", "s")
        self.assertIn("calibration_id", j)
        db = sqlite3.connect(gpkg)
        report = json.loads(db.execute("SELECT report_json FROM calibrations").fetchone()[0])
        db.close()
        self.assertEqual(report["sensor_model"]["heading_deg"]["sigma"], 0.01)
        self.assertIn("calibrated_sensor_model", report)
        self.validate(gpkg)
