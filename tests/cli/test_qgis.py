"""The project file in a real QGIS (Debian's python3-qgis, 3.22, headless): every feature layer
opens, its default style comes from the file's layer_styles, and the styles are the ones the user
guide describes: named targets coloured by motion and labelled by name, tracks as lines, shots,
stations, reference points and observer positions as markers. Skipped where QGIS's Python API is
not installed (scripts/install-deps.sh installs it)."""

import json
import os
import sqlite3
import subprocess
import tempfile
import unittest

from tnavcli import run

HERE = os.path.dirname(os.path.abspath(__file__))
PYTHON = "/usr/bin/python3"
LAYERS = ["targets", "shots", "tracks", "stations", "reference_points", "observer_positions"]


def has_qgis():
    return os.path.exists(PYTHON) and subprocess.run([PYTHON, "-c", "import qgis.core"], capture_output=True,
                                                     timeout=60).returncode == 0


@unittest.skipUnless(has_qgis(), "QGIS's Python API is not installed (python3-qgis)")
class QgisOpensTheProject(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        run("simulate", "survey", "--out", d)
        cls.gpkg = os.path.join(d, "p.gpkg")
        run("new", cls.gpkg)
        run("import", cls.gpkg, os.path.join(d, "obs.csv"), "--references", os.path.join(d, "ref.csv"),
            "--session", "s")
        env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_RUNTIME_DIR=d)
        proc = subprocess.run([PYTHON, os.path.join(HERE, "qgis_layers.py"), cls.gpkg, *LAYERS],
                              capture_output=True, text=True, timeout=120, env=env)
        if proc.returncode != 0:
            raise AssertionError(f"qgis_layers.py exited {proc.returncode}: {proc.stderr}")
        cls.layers = json.loads(proc.stdout.strip().splitlines()[-1])

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_layer_opens_with_its_default_style_from_the_file(self):
        db = sqlite3.connect(self.gpkg)
        for name in LAYERS:
            layer = self.layers[name]
            self.assertTrue(layer["valid"], name)
            self.assertTrue(layer["style_loaded"], f"{name}: {layer.get('style_message')}")
            self.assertEqual(layer["features"], db.execute(f"SELECT count(*) FROM {name}").fetchone()[0], name)
        db.close()
        self.assertEqual(self.layers["tracks"]["geometry"], "LineStringZ")
        for name in ("targets", "shots", "stations", "reference_points", "observer_positions"):
            self.assertEqual(self.layers[name]["geometry"], "PointZ", name)

    def test_targets_are_coloured_by_motion_and_labelled_by_name(self):
        targets = self.layers["targets"]
        self.assertEqual(targets["renderer"], "categorizedSymbol")
        self.assertEqual(targets["by"], "motion")
        self.assertEqual(set(targets["categories"]), {"static", "moving"})
        self.assertNotEqual(targets["categories"]["static"], targets["categories"]["moving"])
        self.assertTrue(targets["labels"])
        self.assertEqual(targets["label_field"], "name")

    def test_tracks_are_lines_and_the_points_markers(self):
        # QgsSymbol types: 0 marker, 1 line, 2 fill.
        self.assertEqual(self.layers["tracks"]["symbol"], 1)
        for name in ("shots", "stations", "reference_points", "observer_positions"):
            self.assertEqual(self.layers[name]["symbol"], 0, name)
        self.assertTrue(self.layers["reference_points"]["labels"])
        self.assertEqual(self.layers["reference_points"]["label_field"], "name")


if __name__ == "__main__":
    unittest.main()
