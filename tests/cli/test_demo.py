"""`tnav demo`: the README's main command. Its table is checked against the simulated truth it
writes (demo-truth.csv), its project file with GDAL, its pictures by their PNG headers."""

import csv
import math
import os
import re
import struct
import unittest

from projectdata import HAVE_GDAL, ProjectCase, gdal
from tnavcli import run


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        raise AssertionError(f"{path} is not a PNG")
    return struct.unpack(">II", head[16:24])


def error_3d(lat, lon, h, truth):
    """Distance between two nearby points (metres): local flat-earth approximation, good to well
    under a millimetre at 1 km for what is compared here (errors of a few metres)."""
    phi = math.radians(truth["lat"])
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    w = math.sqrt(1 - e2 * math.sin(phi) ** 2)
    m_radius = a * (1 - e2) / w ** 3
    n_radius = a / w
    dn = math.radians(lat - truth["lat"]) * (m_radius + truth["h"])
    de = math.radians(lon - truth["lon"]) * (n_radius + truth["h"]) * math.cos(phi)
    return math.sqrt(de * de + dn * dn + (h - truth["h"]) ** 2)


class Demo(ProjectCase):
    @classmethod
    def setUpClass(cls):
        import tempfile
        cls.out_dir = tempfile.mkdtemp(prefix="tnav_demo_")
        cls.proc = run("demo", "--out", cls.out_dir)

    @classmethod
    def tearDownClass(cls):
        import shutil
        shutil.rmtree(cls.out_dir, True)

    def file(self, name):
        return os.path.join(self.out_dir, name)

    def table(self):
        rows = {}
        for line in self.proc.stdout.splitlines():
            m = re.match(r"^(T\d\d|M1|RMS)\s+(?:(\d+)\s+([\d.]+)\s+)?([\d.]+) m\s+([\d.]+) m\s+([\d.]+) m"
                         r"(?:\s+([\d.]+))?$", line)
            if m:
                rows[m.group(1)] = (float(m.group(4)), float(m.group(5)), float(m.group(6)),
                                    float(m.group(7)) if m.group(7) else None)
        return rows

    def test_prints_the_before_after_table_and_the_report(self):
        out = self.proc.stdout
        self.assertIn("calibration (full method", out)
        self.assertIn("verdict            ok", out)
        rows = self.table()
        self.assertEqual(sorted(rows), sorted([f"T{i:02}" for i in range(1, 13)] + ["M1", "RMS"]))
        before, after, _, _ = rows["RMS"]
        # The paper's unit errors put targets metres off at up to 1 km; the calibration takes most
        # of that away.
        self.assertGreater(before, 1.5)
        self.assertLess(after, before / 5)
        for name, (b, a, horizontal, _) in rows.items():
            self.assertLess(a, b, name)
            self.assertLessEqual(horizontal, a + 1e-3, name)
        # CE90 under the calibrated model holds about 90 % of the horizontal errors: of 13, at most
        # a few may lie outside (a model far too optimistic or pessimistic would fail this).
        inside = [h <= ce90 for name, (_, _, h, ce90) in rows.items() if name != "RMS"]
        self.assertGreaterEqual(sum(inside), 10)
        self.assertLess(max(ce90 for name, (_, _, _, ce90) in rows.items() if name != "RMS"), 1.0)
        for name in ("demo.gpkg", "demo.png", "demo-errors.png", "demo-track.png"):
            self.assertIn(self.file(name), out)

    def test_table_agrees_with_the_truth_it_wrote(self):
        with open(self.file("demo-truth.csv"), newline="") as f:
            truth = [dict(r, lat=float(r["lat"]), lon=float(r["lon"]), h=float(r["h"]))
                     for r in csv.DictReader(f) if r["kind"] == "target"]
        # Every shot against the truth of each, row by row.
        targets = self.targets_json(self.file("demo.gpkg"), "--session", "demo", "--shots")
        raw = self.targets_json(self.file("demo.gpkg"), "--session", "demo", "--raw", "--shots")
        self.assertEqual(len(targets), len(truth))
        self.assertEqual([t["name"] for t in targets], [t["name"] for t in truth])
        self.assertTrue(all(t["calibrated"] for t in targets))
        rows = self.table()
        for name in ("T01", "T05", "T12"):
            k = next(i for i, t in enumerate(truth) if t["name"] == name)
            after = error_3d(targets[k]["lat"], targets[k]["lon"], targets[k]["h"], truth[k])
            before = error_3d(raw[k]["lat"], raw[k]["lon"], raw[k]["h"], truth[k])
            self.assertAlmostEqual(rows[name][0], before, delta=0.002, msg=name)
            self.assertAlmostEqual(rows[name][1], after, delta=0.002, msg=name)

    def test_writes_a_valid_project_and_pictures(self):
        gpkg = self.file("demo.gpkg")
        self.validate(gpkg)
        if HAVE_GDAL:
            # One feature per named target (12 static, M1 moving), one per shot.
            info = gdal("ogrinfo", "-ro", "-so", gpkg, "targets").stdout
            self.assertIn("Feature Count: 13", info)
            self.assertIn("Feature Count: 72", gdal("ogrinfo", "-ro", "-so", gpkg, "shots").stdout)
            tracks = gdal("ogrinfo", "-ro", "-so", gpkg, "tracks").stdout
            self.assertIn("Feature Count: 1", tracks)
            self.assertIn("Geometry: 3D Line String", tracks)
            self.assertIn("Geometry: 3D Point", info)
            self.assertIn("ID[\"EPSG\",4979]", info)
        for name, size in (("demo.png", (1280, 800)), ("demo-errors.png", (1000, 650)), ("demo-track.png", (1000, 650))):
            self.assertEqual(png_size(self.file(name)), size, name)
            self.assertGreater(os.path.getsize(self.file(name)), 20_000, name)
        self.assertFalse(os.path.exists(gpkg + ".partial"))

    def test_runs_again_over_its_own_output(self):
        run("demo", "--out", self.path("again"), "--no-pictures")
        again = run("demo", "--out", self.path("again"), "--no-pictures", "--seed", "2")
        self.assertNotIn("demo.png", again.stdout)
        self.assertEqual(len(self.targets_json(self.path("again/demo.gpkg"), "--shots")), 72)
        named = self.targets_json(self.path("again/demo.gpkg"))
        self.assertEqual(len(named), 13)
        self.assertEqual([t["name"] for t in named if t["motion"] == "moving"], ["M1"])
        self.assertFalse(os.path.exists(self.path("again/demo.png")))

    def test_refuses_an_output_path_that_is_a_file(self):
        blocker = self.path("file")
        with open(blocker, "w") as f:
            f.write("x")
        proc = run("demo", "--out", blocker, check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn(blocker, proc.stderr)
        self.assertIn("cannot create the output directory", proc.stderr)


if __name__ == "__main__":
    unittest.main()
