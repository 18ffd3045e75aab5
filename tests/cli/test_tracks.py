"""Tracks of moving targets in tnav export: GeoJSON LineStrings (RFC 7946), KML gx:Track, CSV
track columns, against `tnav targets --track NAME --json`, on a survey simulated by tnav."""

import csv
import json
import os
import re
import tempfile
import unittest
import xml.etree.ElementTree as ET

from projectdata import HAVE_GDAL, gdal
from tnavcli import run, run_json

KML = "{http://www.opengis.net/kml/2.2}"
GX = "{http://www.google.com/kml/ext/2.2}"
ISO = re.compile(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?Z$")


class TrackExport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        cls.gpkg = os.path.join(d, "survey.gpkg")
        run("simulate", "survey", "--out", os.path.join(d, "sim"))
        run("new", cls.gpkg)
        run("import", cls.gpkg, os.path.join(d, "sim", "obs.csv"), "--references", os.path.join(d, "sim", "ref.csv"),
            "--session", "morning")
        run("calibrate", cls.gpkg, "--session", "morning")
        cls.targets = run_json("targets", cls.gpkg)
        names = [t["name"] for t in cls.targets]
        assert len(set(names)) == len(names), names  # one object per named target
        moving = [t["name"] for t in cls.targets if t["motion"] == "moving"]
        assert len(moving) == 1, moving
        cls.moving = moving[0]
        cls.track = run_json("targets", cls.gpkg, "--track", cls.moving)
        cls.static = len(names) - 1
        cls.shots = run_json("targets", cls.gpkg, "--shots")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def export(self, fmt, *args):
        out = os.path.join(self.tmp.name, "out." + fmt)
        proc = run("export", self.gpkg, "--format", fmt, "-o", out, *args)
        if "--shots" in args:
            self.assertIn(f"wrote {len(self.shots)} shots", proc.stdout)
        else:
            self.assertIn(f"wrote {len(self.targets)} targets", proc.stdout)
        if fmt != "cot":
            self.assertIn("and 1 track to", proc.stdout)
        with open(out, encoding="utf-8") as f:
            return f.read()

    def test_geojson_linestring_per_track(self):
        text = self.export("geojson")
        doc = json.loads(text)
        self.assertEqual(doc["type"], "FeatureCollection")
        self.assertNotIn("crs", doc)
        points = [f for f in doc["features"] if f["geometry"]["type"] == "Point"]
        lines = [f for f in doc["features"] if f["geometry"]["type"] == "LineString"]
        self.assertEqual(len(points), len(self.targets))
        self.assertEqual(len(lines), 1)
        feature = lines[0]
        # RFC 7946: a Feature has type, geometry and properties; an id is a string or a number.
        self.assertEqual(set(feature) - {"id"}, {"type", "geometry", "properties"})
        self.assertIsInstance(feature["id"], str)
        coordinates = feature["geometry"]["coordinates"]
        smoothed = self.track["smoothed"]
        self.assertEqual(len(coordinates), len(smoothed))
        self.assertGreaterEqual(len(coordinates), 2)  # section 3.1.4: two or more positions
        for position, epoch in zip(coordinates, smoothed):
            self.assertEqual(len(position), 3)  # lon, lat, h (section 3.1.1)
            lon, lat, h = position
            self.assertTrue(-180 <= lon <= 180 and -90 <= lat <= 90)
            self.assertAlmostEqual(lon, epoch["lon"], delta=1e-12)
            self.assertAlmostEqual(lat, epoch["lat"], delta=1e-12)
            self.assertAlmostEqual(h, epoch["h"], delta=1e-6)
        p = feature["properties"]
        self.assertEqual((p["kind"], p["name"], p["session"], p["calibrated"]), ("track", self.moving, "morning", True))
        for key in ("times", "speed", "speed_sigma", "course", "course_sigma", "gated"):
            self.assertEqual(len(p[key]), len(coordinates), key)
        self.assertTrue(all(ISO.match(t) for t in p["times"]))
        self.assertEqual(p["times"], [e["time"] for e in smoothed])
        self.assertEqual((p["start"], p["end"]), (p["times"][0], p["times"][-1]))
        for speed, epoch in zip(p["speed"], smoothed):
            self.assertAlmostEqual(speed, epoch["speed"], delta=1e-9)
        if HAVE_GDAL:
            out = os.path.join(self.tmp.name, "out.geojson")
            info = gdal("ogrinfo", "-ro", "-al", "-so", out).stdout
            self.assertIn(f"Feature Count: {len(self.targets) + 1}", info)

    def test_kml_gx_track(self):
        root = ET.fromstring(self.export("kml").encode("utf-8"))
        self.assertEqual(root.tag, KML + "kml")
        folders = root.findall(f"./{KML}Document/{KML}Folder")
        self.assertEqual([f.find(KML + "name").text for f in folders], ["morning"])
        # The points stay where they were (one Placemark per target in the session's Folder).
        self.assertEqual(len(folders[0].findall(KML + "Placemark")), len(self.targets))
        tracks = folders[0].findall(f"./{KML}Folder/{KML}Placemark")
        self.assertEqual(len(tracks), 1)
        self.assertEqual(tracks[0].find(KML + "name").text, self.moving)
        track = tracks[0].find(GX + "Track")
        self.assertEqual(track.find(KML + "altitudeMode").text, "absolute")
        when = [w.text for w in track.findall(KML + "when")]
        coords = [c.text.split() for c in track.findall(GX + "coord")]
        smoothed = self.track["smoothed"]
        self.assertEqual(when, [e["time"] for e in smoothed])
        self.assertEqual(len(coords), len(when))
        for (lon, lat, alt), epoch in zip(coords, smoothed):
            self.assertAlmostEqual(float(lon), epoch["lon"], delta=1e-12)
            self.assertAlmostEqual(float(lat), epoch["lat"], delta=1e-12)
            # Above EGM96: its separation near 45 N 126 E is 13.55 m (test_crs checks it against cs2cs).
            self.assertAlmostEqual(epoch["h"] - float(alt), 13.55, delta=0.1)
        arrays = {a.get("name"): [v.text for v in a.findall(GX + "value")]
                  for a in track.findall(f"./{KML}ExtendedData/{KML}SchemaData/{GX}SimpleArrayData")}
        self.assertEqual(set(arrays), {"h", "speed", "course", "gated"})
        for h, epoch in zip(arrays["h"], smoothed):
            self.assertAlmostEqual(float(h), epoch["h"], delta=1e-6)
        schema = root.find(f"./{KML}Document/{KML}Schema")
        self.assertEqual(schema.get("id"), "tnav_track")

    def test_csv_track_columns(self):
        # One row per named target: the moving one's is its latest smoothed epoch.
        rows = list(csv.DictReader(self.export("csv").splitlines()))
        self.assertEqual(len(rows), len(self.targets))
        latest = [r for r in rows if r["track"]]
        self.assertEqual(len(latest), 1)
        self.assertEqual(latest[0]["time"], self.track["smoothed"][-1]["time"])
        self.assertAlmostEqual(float(latest[0]["lat"]), self.track["smoothed"][-1]["lat"], delta=1e-9)
        # Every shot: each of the moving target's with its epoch.
        rows = list(csv.DictReader(self.export("csv", "--shots").splitlines()))
        self.assertEqual(len(rows), len(self.shots))
        mine = [r for r in rows if r["track"]]
        self.assertTrue(all(r["name"] == self.moving and r["track"] == self.moving for r in mine))
        smoothed = self.track["smoothed"]
        self.assertEqual(len(mine), len(smoothed))
        self.assertTrue(all(r["track_lat"] == "" for r in rows if not r["track"]))
        by_time = {e["time"]: e for e in smoothed}
        for r in mine:
            e = by_time[r["time"]]
            self.assertAlmostEqual(float(r["track_lat"]), e["lat"], delta=1e-12)
            self.assertAlmostEqual(float(r["track_h"]), e["h"], delta=1e-6)
            self.assertAlmostEqual(float(r["speed"]), e["speed"], delta=1e-9)
            self.assertEqual(r["gated"], "true" if e["gated"] else "false")

    def test_cot_a_track_per_moving_target_and_unknown_session(self):
        out = os.path.join(self.tmp.name, "cot-events")
        proc = run("export", self.gpkg, "--format", "cot", "-o", out)
        self.assertNotIn("track", proc.stdout)
        events = [ET.parse(os.path.join(out, n)).getroot() for n in os.listdir(out)]
        self.assertEqual(len(events), len(self.targets))
        # The moving target's event carries its latest course and speed; the static ones none.
        tracked = [e.find("detail/contact").get("callsign") for e in events if e.find("detail/track") is not None]
        self.assertEqual(tracked, [self.moving])
        out = os.path.join(self.tmp.name, "out.geojson")
        bad = run("export", self.gpkg, "--format", "geojson", "-o", out, "--session", "evening", check=False)
        self.assertEqual(bad.returncode, 1)
        self.assertIn("no session named 'evening'", bad.stderr)


if __name__ == "__main__":
    unittest.main()
