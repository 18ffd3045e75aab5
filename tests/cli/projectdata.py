"""Shared by the project-file CLI tests: temporary directories, CSV writers, GDAL helpers."""

import csv
import json
import math
import os
import random
import shutil
import subprocess
import tempfile
import unittest

from tnavcli import run

PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else "python3"
HAVE_GDAL = shutil.which("ogrinfo") is not None and shutil.which("ogr2ogr") is not None

OBS_HEADER = ["time", "kind", "name", "lat", "lon", "h", "heading", "pitch", "roll", "range"]


def observation_rows(n, seed=1, prefix="T", start=1.8e9):
    """n target observations around 45 N 126 E from a few observer positions."""
    rng = random.Random(seed)
    rows = []
    for i in range(n):
        station = i // 50
        rows.append({
            "time": f"{start + i * 0.5:.3f}", "kind": "target", "name": f"{prefix}{i}",
            "lat": repr(45 + 0.001 * (station % 7)), "lon": repr(126 + 0.001 * (station % 5)), "h": "200",
            "heading": repr(rng.uniform(0, 360)), "pitch": repr(rng.uniform(-5, 5)), "roll": "0",
            "range": repr(rng.uniform(50, 2000)),
        })
    return rows


def write_csv(path, header, rows, newline="\n", bom=False):
    with open(path, "w", encoding="utf-8", newline="") as f:
        if bom:
            f.write("\ufeff")
        f.write(",".join(header) + newline)
        for row in rows:
            f.write(",".join(row[c] if isinstance(row, dict) else row[i] for i, c in enumerate(header)) + newline)


DEMO_OBS = [
    {"time": "2026-12-14T10:00:00.000Z", "kind": "target", "name": "T1", "lat": "45", "lon": "126", "h": "200",
     "heading": "30", "pitch": "2", "roll": "0", "range": "1000"},
    {"time": "2026-12-14T10:00:05.000Z", "kind": "target", "name": "T2", "lat": "45", "lon": "126", "h": "200",
     "heading": "120", "pitch": "-1", "roll": "0", "range": "850"},
    {"time": "2026-12-14T10:00:10.000Z", "kind": "reference", "name": "R1", "lat": "45", "lon": "126", "h": "200",
     "heading": "200", "pitch": "0.5", "roll": "0", "range": "400"},
    {"time": "2026-12-14T10:01:00.000Z", "kind": "target", "name": "T3", "lat": "45.001", "lon": "126.002",
     "h": "210", "heading": "300", "pitch": "4", "roll": "1", "range": "600"},
]
DEMO_REF = [{"name": "R1", "lat": "44.9966", "lon": "125.9984", "h": "203.5", "sigma": "0.05"}]


class ProjectCase(unittest.TestCase):
    """A test with its own temporary directory and a demo project in it."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="tnav_cli_")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def path(self, name):
        return os.path.join(self.dir, name)

    def demo(self, name="p.gpkg", session="demo"):
        gpkg = self.path(name)
        write_csv(self.path("obs.csv"), OBS_HEADER, DEMO_OBS)
        write_csv(self.path("ref.csv"), ["name", "lat", "lon", "h", "sigma"], DEMO_REF)
        run("new", gpkg)
        run("import", gpkg, self.path("obs.csv"), "--references", self.path("ref.csv"), "--session", session)
        return gpkg

    def validate(self, gpkg):
        if not HAVE_GDAL:
            return
        proc = subprocess.run([PYTHON, "-m", "osgeo_utils.samples.validate_gpkg", gpkg], capture_output=True,
                              text=True, timeout=120)
        self.assertEqual(proc.returncode, 0, f"validate_gpkg {gpkg}: {proc.stdout}{proc.stderr}")
        self.assertNotIn("Req", proc.stdout + proc.stderr)

    def targets_json(self, gpkg, *args):
        return json.loads(run("targets", gpkg, *args, "--json").stdout)


def gdal(*args):
    proc = subprocess.run(list(args), capture_output=True, text=True, timeout=120)
    if proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} exited {proc.returncode}: {proc.stderr}")
    return proc


def metres_between(lat1, lon1, lat2, lon2):
    """Small-distance approximation, enough for millimetre checks."""
    dy = (lat2 - lat1) * 111_320.0
    dx = (lon2 - lon1) * 111_320.0 * math.cos(math.radians(lat1))
    return math.hypot(dx, dy)
