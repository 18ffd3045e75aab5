"""tnav simulate paper: files, summary.json keys, the paper's expectations, errors."""

import csv
import json
import os
import tempfile
import unittest

from pngcheck import read_png
from tnavcli import run

PLOTS = ("fig3.png", "fig4.png", "fig4_pitch.png", "fig5.png")


class SimulatePaper(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        cls.out = os.path.join(cls.dir.name, "sim")
        cls.summary = json.loads(run("simulate", "paper", "--out", cls.out, "--json", "--trials", "500").stdout)

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    def test_summary_keys(self):
        s = self.summary
        for c in ("cond1", "cond2", "cond3"):
            self.assertIn("error_at_1km_m", s["fig3"][c])
            self.assertIn("error_at_1km_m", s["fig5"][c])
        for c in range(1, 7):
            self.assertIn("heading_residual_rms_deg", s["fig4"][f"cond{c}"])
            self.assertIn("pitch_residual_rms_deg", s["fig4"][f"cond{c}"])
        for b in ("exact_1ref_400m", "full_2ref_400m"):
            self.assertIn("error_at_1km_p95_m", s["beyond"][b])
        with open(os.path.join(self.out, "summary.json")) as f:
            self.assertEqual(json.load(f)["fig3"], s["fig3"])

    def test_paper_expectations(self):
        s = self.summary
        self.assertAlmostEqual(s["fig3"]["cond1"]["error_at_1km_m"], 0.283, delta=0.001)
        self.assertAlmostEqual(s["fig3"]["cond2"]["error_at_1km_m"], 1.7, delta=0.1)
        self.assertLess(s["fig4"]["cond1"]["heading_residual_rms_deg"], 0.02)
        self.assertLess(s["fig4"]["cond3"]["heading_residual_rms_deg"], s["fig4"]["cond2"]["heading_residual_rms_deg"])
        self.assertLess(s["fig5"]["cond3"]["error_at_1km_m"], 2.0)
        self.assertGreater(s["fig5"]["cond3"]["error_at_1km_m"], s["fig5"]["cond2"]["error_at_1km_m"])
        self.assertLess(s["beyond"]["full_2ref_400m"]["error_at_1km_p95_m"], 0.5)

    def test_csv_per_figure(self):
        with open(os.path.join(self.out, "fig3.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 101)
        self.assertEqual(float(rows[-1]["range_m"]), 1000)
        with open(os.path.join(self.out, "fig4.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 200)
        self.assertIn("cond6_pitch_residual_deg", rows[0])
        with open(os.path.join(self.out, "fig5.csv")) as f:
            header = f.readline().strip().split(",")
        self.assertEqual(header[0], "range_m")
        self.assertFalse(any(name.endswith(".tmp") for name in os.listdir(self.out)))

    def test_table(self):
        out = run("simulate", "paper", "--out", self.out, "--trials", "100").stdout
        self.assertIn("paper", out)
        self.assertIn("fig 5 cond 3", out)
        for name in PLOTS:
            self.assertIn(f"plot: {os.path.join(self.out, name)}", out)

    def test_plots(self):
        # One PNG per figure (fig 4 as heading and pitch), at the default size, with curves drawn in
        # the series colours on white: not blank.
        self.assertEqual(self.summary["plots"], [os.path.join(self.out, name) for name in PLOTS])
        for name in PLOTS:
            width, height, pixels = read_png(os.path.join(self.out, name))
            self.assertEqual((width, height), (1000, 650), name)
            rgb = pixels[:, :, :3].astype(int)
            white = (rgb >= 250).all(axis=2).mean()
            self.assertGreater(white, 0.5, f"{name}: the background is not white")
            self.assertLess(white, 0.995, f"{name}: blank")
            # The first series' colour (Okabe-Ito blue, 0 114 178) is drawn.
            blue = (abs(rgb - [0, 114, 178]).max(axis=2) < 30).sum()
            self.assertGreater(blue, 500, name)
        with tempfile.TemporaryDirectory() as d:
            run("simulate", "paper", "--out", d, "--trials", "10", "--plot-size", "640x400")
            self.assertEqual(read_png(os.path.join(d, "fig5.png"))[:2], (640, 400))
            run("simulate", "paper", "--out", os.path.join(d, "b"), "--trials", "10", "--no-plots")
            self.assertFalse(any(n.endswith(".png") for n in os.listdir(os.path.join(d, "b"))))
        self.assertEqual(run("simulate", "paper", "--out", self.out, "--plot-size", "9x9", check=False).returncode, 2)

    def test_errors(self):
        with tempfile.NamedTemporaryFile() as f:
            bad = run("simulate", "paper", "--out", f.name, check=False)
            self.assertEqual(bad.returncode, 1)
            self.assertIn(f.name, bad.stderr)
            self.assertIn("cannot create the output directory", bad.stderr)
        self.assertEqual(run("simulate", "--out", self.out, check=False).returncode, 2)
        self.assertEqual(run("simulate", "moon", "--out", self.out, check=False).returncode, 2)


if __name__ == "__main__":
    unittest.main()
