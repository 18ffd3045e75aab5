"""tnav calibrate --method self: a survey without reference points from tnav simulate survey
--stations 3 --no-references, imported into a project, self-calibrated; the recovered unit errors
against the simulation's truth, the targets against truth.csv through pymap3d (independent of
tnav), the contract keys, what it cannot see, and the refusal of one station."""

import csv
import json
import os
import tempfile
import unittest

from tnavcli import run

try:
    import pymap3d
except ImportError:  # pragma: no cover
    pymap3d = None

SENSOR = ["--sigma-heading", "0.01", "--sigma-pitch", "0.01", "--sigma-range", "0.02",
          "--sigma-position", "0.02,0.02,0.02"]


def simulate(tmp, *extra):
    out = os.path.join(tmp, "sim")
    return json.loads(run("simulate", "survey", "--out", out, "--seed", "11", "--no-references", *extra,
                          "--json").stdout)


def project(tmp, sim):
    gpkg = os.path.join(tmp, "survey.gpkg")
    run("new", gpkg)
    run("import", gpkg, sim["observations"], "--session", "s", *SENSOR)
    return gpkg


@unittest.skipIf(pymap3d is None, "pymap3d is not installed")
class SelfCalibrationTest(unittest.TestCase):
    def test_recovers_the_unit_errors_and_the_targets(self):
        with tempfile.TemporaryDirectory() as tmp:
            sim = simulate(tmp, "--stations", "3")
            self.assertEqual(sim["stations"], 3)
            self.assertEqual(sim["reference_points"], 0)
            truth_errors = sim["true_errors"]
            gpkg = project(tmp, sim)
            proc = run("calibrate", gpkg, "--session", "s", "--method", "self", "--estimate", "scale", "--json")
            c = json.loads(proc.stdout)
            for key in ("method", "heading_bias_deg", "pitch_bias_deg", "range_scale", "observer_offset_enu_m",
                        "residual_rms_m"):
                self.assertIn(key, c)
            self.assertEqual(c["method"], "self")
            self.assertAlmostEqual(c["heading_bias_deg"], truth_errors["heading_bias_deg"], delta=0.02)
            self.assertAlmostEqual(c["pitch_bias_deg"], truth_errors["pitch_bias_deg"], delta=0.02)
            self.assertAlmostEqual(c["range_scale"], truth_errors["range_scale"], delta=3e-4)
            self.assertEqual(c["observer_offset_enu_m"], [0, 0, 0])
            self.assertEqual(c["stations"], 3)
            self.assertEqual(c["common_targets"], 6)
            self.assertIn("cannot be seen without a known point", c["unobservable"])
            self.assertLess(c["chi_square"], c["chi_square_limit_99"])
            self.assertEqual(len(c["residuals"]), 54)
            # The session's targets were recomputed with it: against the truth, less the GNSS
            # error common to every station (the survey reads 0.2 m east and north).
            truth = {}
            with open(sim["truth"]) as f:
                for row in csv.DictReader(f):
                    truth[row["name"]] = (float(row["lat"]), float(row["lon"]), float(row["h"]))
            targets = json.loads(run("targets", gpkg, "--session", "s", "--json").stdout)
            static = [t for t in targets if t["name"].startswith("T")]
            self.assertEqual(len(static), 6)
            for t in static:
                self.assertTrue(t["calibrated"])
                e, n, u = pymap3d.geodetic2enu(t["lat"], t["lon"], t["h"], *truth[t["name"]])
                error = ((e - 0.2) ** 2 + (n - 0.2) ** 2 + u ** 2) ** 0.5
                self.assertLess(error, 0.15, t["name"])
            raw = {t["name"]: t for t in json.loads(run("targets", gpkg, "--session", "s", "--raw", "--json").stdout)}
            raw_error = max(((lambda enu: (enu[0] ** 2 + enu[1] ** 2 + enu[2] ** 2) ** 0.5)(
                pymap3d.geodetic2enu(raw[k]["lat"], raw[k]["lon"], raw[k]["h"], *truth[k]))) for k in truth if k.startswith("T"))
            self.assertGreater(raw_error, 1.0)  # the raw targets are metres off

            text = run("calibrate", gpkg, "--session", "s", "--method", "self", "--estimate", "scale").stdout
            self.assertIn("self method", text)
            self.assertIn("cannot be seen without a known point", text)

    def test_refuses_one_station_and_an_offset(self):
        with tempfile.TemporaryDirectory() as tmp:
            sim = simulate(tmp)
            gpkg = project(tmp, sim)
            proc = run("calibrate", gpkg, "--session", "s", "--method", "self", check=False)
            self.assertNotEqual(proc.returncode, 0)
            self.assertIn("one station", proc.stderr)
        with tempfile.TemporaryDirectory() as tmp:
            gpkg = project(tmp, simulate(tmp, "--stations", "2"))
            proc = run("calibrate", gpkg, "--session", "s", "--method", "self", "--estimate", "offset", check=False)
            self.assertNotEqual(proc.returncode, 0)
            self.assertIn("cannot estimate offset without a reference point", proc.stderr)


class SelfCalibrationStudyTest(unittest.TestCase):
    def test_simulate_selfcal_and_the_demo(self):
        with tempfile.TemporaryDirectory() as tmp:
            j = json.loads(run("simulate", "selfcal", "--out", tmp, "--seeds", "20", "--json").stdout)
            self.assertEqual(j["seeds"], 20)
            self.assertEqual(j["refused"], 0)
            self.assertEqual(j["self"]["within_fraction"], 1.0)
            # A long baseline beats one reference point good to 5 cm whose station's GNSS is 0.2 m off.
            self.assertLess(j["self"]["heading_error_rms_deg"], j["reference_400m_5cm"]["heading_error_rms_deg"] / 5)
            self.assertLess(j["self"]["target_error_total_rms_m"], j["reference_400m_5cm"]["target_error_total_rms_m"])
            with open(os.path.join(tmp, "selfcal.json")) as f:
                self.assertEqual(json.load(f), j)
            # A baseline of 50 m is weak: heading no better than 0.008 deg. One of 20 m is refused: seen
            # from targets 300 to 700 m away the stations' lines of sight meet at under 5 deg.
            weak = json.loads(run("simulate", "selfcal", "--out", tmp, "--seeds", "5", "--baseline", "50",
                                  "--json").stdout)
            self.assertEqual(weak["refused"], 0)
            self.assertGreater(weak["self"]["heading_sigma_deg"], 0.008)
            short = json.loads(run("simulate", "selfcal", "--out", tmp, "--seeds", "5", "--baseline", "20",
                                   "--json").stdout)
            self.assertEqual(short["refused"], 5)
            self.assertIn("below 5 deg", short["refusal"])
            out = run("demo", "--self-calibration", "--no-pictures", "--out", os.path.join(tmp, "demo")).stdout
            self.assertIn("self method", out)
            self.assertIn("cannot be seen without a known point", out)
            self.assertIn("0 reference points", out)


if __name__ == "__main__":
    unittest.main()
