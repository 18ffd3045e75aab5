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


def truth_of(sim):
    """truth.csv: each target's true lat, lon, h by name."""
    truth = {}
    with open(sim["truth"]) as f:
        for row in csv.DictReader(f):
            truth[row["name"]] = (float(row["lat"]), float(row["lon"]), float(row["h"]))
    return truth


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
            truth = truth_of(sim)
            targets = json.loads(run("targets", gpkg, "--session", "s", "--json").stdout)
            static = [t for t in targets if t["name"].startswith("T")]
            self.assertEqual(len(static), 6)
            for t in static:
                self.assertTrue(t["calibrated"])
                e, n, u = pymap3d.geodetic2enu(t["lat"], t["lon"], t["h"], *truth[t["name"]])
                error = ((e - 0.2) ** 2 + (n - 0.2) ** 2 + u ** 2) ** 0.5
                self.assertLess(error, 0.15, t["name"])
            # One truth: the calibration's own list of the targets is what `targets` prints after
            # it, the same objects (position, CE90, LE90, shots), with the stations each was shot from.
            self.assertEqual([t["name"] for t in c["targets"]], [t["name"] for t in targets])
            for mine, theirs in zip(c["targets"], targets):
                self.assertEqual(mine.pop("stations"), 3 if mine["name"].startswith("T") else 0, mine["name"])
                self.assertEqual(mine, theirs)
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


@unittest.skipIf(pymap3d is None, "pymap3d is not installed")
class StationHeightsTest(unittest.TestCase):
    """Each station's GNSS height off by its own amount (S2 reads 0.3 m high, S3 0.25 m low): the
    static adjustment holds the shots together only with a height systematic per set-up in the
    sensor model; the self-calibration without offset-up fails its test, with it finds each
    station's height against the first's and puts the targets back within 0.15 m of the truth."""

    HEIGHTS = (0.0, 0.3, -0.25)

    def test_offset_up_finds_each_stations_height(self):
        with tempfile.TemporaryDirectory() as tmp:
            sim = simulate(tmp, "--stations", "3", "--station-height-errors", ",".join(map(str, self.HEIGHTS)))
            self.assertEqual(sim["true_errors"]["station_height_errors_m"], list(self.HEIGHTS))
            gpkg = os.path.join(tmp, "survey.gpkg")
            run("new", gpkg)
            run("import", gpkg, sim["observations"], "--session", "s", *SENSOR, "--bias-position", "0.2,0.2,0.3")
            without = json.loads(run("calibrate", gpkg, "--session", "s", "--method", "self", "--estimate", "scale",
                                     "--json").stdout)
            self.assertGreater(without["chi_square"], without["chi_square_limit_99"])
            self.assertNotIn("station_calibrations", without)
            c = json.loads(run("calibrate", gpkg, "--session", "s", "--method", "self", "--estimate",
                               "scale,offset-up", "--json").stdout)
            self.assertLess(c["chi_square"], c["chi_square_limit_99"])
            self.assertEqual(c["verdict"], "ok")
            self.assertAlmostEqual(c["heading_bias_deg"], sim["true_errors"]["heading_bias_deg"], delta=0.02)
            self.assertAlmostEqual(c["pitch_bias_deg"], sim["true_errors"]["pitch_bias_deg"], delta=0.02)
            self.assertNotIn("offset_up_m", c["parameters"])  # the common height is not seen
            stations = {s["station"]: s for s in c["station_calibrations"]}
            self.assertEqual(sorted(stations), [1, 2, 3])
            self.assertEqual(stations[1]["observer_offset_enu_m"][2], 0)
            for k, height in ((2, self.HEIGHTS[1]), (3, self.HEIGHTS[2])):
                own = stations[k]["observer_offset_enu_m"][2]
                sigma = c["sigma"]["offset_up_m_station_%d" % k]
                # The correction is true - measured, against the first station's.
                self.assertAlmostEqual(own, -(height - self.HEIGHTS[0]), delta=max(0.06, 3 * sigma))
                self.assertLess(sigma, 0.05)
                # Its figures keep the GNSS height error common to every station (0.3 m).
                self.assertGreater(stations[k]["sigmas"]["offset_up_m"], 0.3)
            truth = truth_of(sim)
            targets = json.loads(run("targets", gpkg, "--session", "s", "--json").stdout)
            static = [t for t in targets if t["name"].startswith("T")]
            self.assertEqual(len(static), 6)
            for t in static:
                self.assertEqual(t["motion"], "static")
                e, n, u = pymap3d.geodetic2enu(t["lat"], t["lon"], t["h"], *truth[t["name"]])
                self.assertLess(((e - 0.2) ** 2 + (n - 0.2) ** 2 + u ** 2) ** 0.5, 0.15, t["name"])
            text = run("calibrate", gpkg, "--session", "s", "--method", "self", "--estimate", "scale,offset-up").stdout
            self.assertIn("station 2 own U", text)
            self.assertIn("each station's own height offset", text)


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
