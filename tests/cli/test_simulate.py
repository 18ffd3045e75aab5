"""tnav simulate paper: files, summary.json keys, the paper's expectations, errors."""

import csv
import json
import os
import tempfile
import unittest

from tnavcli import run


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
