"""tnav calibrate on CSV files: sightings generated with pymap3d (independent of tnav) from a
known truth, then the biases recovered; contract keys; refusals and their messages."""

import json
import os
import tempfile
import unittest

from tnavcli import run

try:
    import pymap3d
except ImportError:  # pragma: no cover
    pymap3d = None

OBSERVER = (45.0, 126.0, 200.0)
REFERENCES = {  # name: (lat, lon, h) of known points around the observer
    "R1": (45.0034, 125.9990, 206.0),   # ~380 m north-north-west
    "R2": (45.0008, 126.0051, 210.0),   # ~410 m east-north-east
    "R3": (44.9955, 126.0030, 190.0),   # ~560 m south-south-east
}
HEADING_BIAS, PITCH_BIAS, SCALE = 0.2, 0.1, 1.0015


def write_files(tmp, references=REFERENCES, offset=(0.0, 0.0), extra_rows=()):
    """Observation and reference CSVs for a unit with the biases above, whose GNSS position is off
    by `offset` (east, north metres) from the true one."""
    lat0, lon0, h0 = OBSERVER
    mlat, mlon, mh = pymap3d.enu2geodetic(-offset[0], -offset[1], 0.0, lat0, lon0, h0)
    obs = os.path.join(tmp, "obs.csv")
    ref = os.path.join(tmp, "ref.csv")
    with open(obs, "w") as f:
        f.write("time,kind,name,lat,lon,h,heading,pitch,roll,range\n")
        for i, (name, (lat, lon, h)) in enumerate(references.items()):
            az, el, rng = pymap3d.geodetic2aer(lat, lon, h, lat0, lon0, h0)
            f.write(f"{i},reference,{name},{mlat!r},{mlon!r},{mh!r},{az + HEADING_BIAS!r},{el + PITCH_BIAS!r},0,"
                    f"{rng * SCALE!r}\n")
        f.write(f"10,target,T1,{mlat!r},{mlon!r},{mh!r},30,2,0,812.5\n")
        for row in extra_rows:
            f.write(row + "\n")
    with open(ref, "w") as f:
        f.write("name,lat,lon,h,sigma\n")
        for name, (lat, lon, h) in REFERENCES.items():
            f.write(f"{name},{lat!r},{lon!r},{h!r},0.05\n")
    return obs, ref


@unittest.skipIf(pymap3d is None, "python3-pymap3d is not installed")
class Calibrate(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def calibrate(self, *args, **kwargs):
        obs, ref = write_files(self.tmp.name, **kwargs)
        return json.loads(run("calibrate", obs, "--references", ref, "--json", *args).stdout)

    def test_contract_keys(self):
        j = self.calibrate("--method", "exact")
        for key in ("method", "heading_bias_deg", "pitch_bias_deg", "range_scale", "observer_offset_enu_m",
                    "residual_rms_m"):
            self.assertIn(key, j)
        self.assertEqual(j["method"], "exact")
        self.assertEqual(len(j["observer_offset_enu_m"]), 3)

    def test_exact_recovers_biases_and_scale(self):
        j = self.calibrate("--method", "exact")
        self.assertAlmostEqual(j["heading_bias_deg"], HEADING_BIAS, delta=1e-7)
        self.assertAlmostEqual(j["pitch_bias_deg"], PITCH_BIAS, delta=1e-7)
        self.assertAlmostEqual(j["range_scale"], SCALE, delta=1e-9)
        self.assertLess(j["residual_rms_m"], 1e-4)

    def test_paper_method_heading_and_pitch(self):
        j = self.calibrate("--method", "paper")
        self.assertAlmostEqual(j["heading_bias_deg"], HEADING_BIAS, delta=2e-3)
        self.assertEqual(j["range_scale"], 1)

    def test_full_recovers_the_observer_offset(self):
        j = self.calibrate("--method", "full", "--estimate", "scale,offset", offset=(0.3, -0.25))
        self.assertAlmostEqual(j["heading_bias_deg"], HEADING_BIAS, delta=1e-6)
        self.assertAlmostEqual(j["range_scale"], SCALE, delta=1e-8)
        self.assertAlmostEqual(j["observer_offset_enu_m"][0], 0.3, delta=1e-4)
        self.assertAlmostEqual(j["observer_offset_enu_m"][1], -0.25, delta=1e-4)
        self.assertEqual(j["verdict"], "ok")
        self.assertEqual(j["degrees_of_freedom"], 4)
        self.assertEqual(len(j["residuals"]), 3)

    def test_refuses_an_offset_from_one_reference(self):
        obs, ref = write_files(self.tmp.name, references={"R1": REFERENCES["R1"]})
        proc = run("calibrate", obs, "--references", ref, "--estimate", "offset", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("cannot estimate offset", proc.stderr)

    def test_unknown_reference_names_the_line(self):
        obs, ref = write_files(self.tmp.name, extra_rows=["11,reference,R9,45,126,200,10,1,0,300"])
        proc = run("calibrate", obs, "--references", ref, check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn(f"{obs}:6: column name: reference point 'R9' is not among the known reference points", proc.stderr)

    def test_usage_errors(self):
        obs, ref = write_files(self.tmp.name)
        for args, fragment in ((["--method", "magic"], "--method: 'magic'"),
                               (["--estimate", "tilt"], "--estimate: 'tilt'"),
                               ([], None)):
            full = ["calibrate", obs] + (["--references", ref] if fragment else []) + args
            proc = run(*full, check=False)
            self.assertEqual(proc.returncode, 2, proc.stderr)
            self.assertIn(fragment or "--references is required", proc.stderr)

    def test_table(self):
        obs, ref = write_files(self.tmp.name)
        out = run("calibrate", obs, "--references", ref).stdout
        self.assertIn("heading bias", out)
        self.assertIn("R2", out)


if __name__ == "__main__":
    unittest.main()


@unittest.skipIf(pymap3d is None, "python3-pymap3d is not installed")
class CalibrateProject(unittest.TestCase):
    """The project-file form: stored, targets recomputed from the raw observations."""

    def test_store_and_recompute(self):
        with tempfile.TemporaryDirectory() as tmp:
            obs, ref = write_files(tmp, offset=(0.3, -0.25))
            gpkg = os.path.join(tmp, "p.gpkg")
            run("new", gpkg)
            run("import", gpkg, obs, "--references", ref, "--session", "s")
            raw = json.loads(run("targets", gpkg, "--session", "s", "--json").stdout)
            self.assertFalse(raw[0]["calibrated"])
            j = json.loads(run("calibrate", gpkg, "--session", "s", "--estimate", "scale,offset", "--json").stdout)
            self.assertAlmostEqual(j["heading_bias_deg"], HEADING_BIAS, delta=1e-6)
            self.assertEqual(j["session"], "s")
            cal = json.loads(run("targets", gpkg, "--session", "s", "--json").stdout)
            self.assertTrue(cal[0]["calibrated"])
            # The calibrated target is the raw observation with the corrections applied: heading
            # 30 - 0.2, pitch 2 - 0.1, range / 1.0015, from the observer moved by the offset.
            lat0, lon0, h0 = OBSERVER
            lat, lon, h = pymap3d.aer2geodetic(30 - HEADING_BIAS, 2 - PITCH_BIAS, 812.5 / SCALE, lat0, lon0, h0)
            self.assertAlmostEqual(cal[0]["lat"], lat, delta=1e-8)
            self.assertAlmostEqual(cal[0]["lon"], lon, delta=1e-8)
            self.assertAlmostEqual(cal[0]["h"], h, delta=1e-3)
            # --raw still gives the uncalibrated position: raw data is never altered.
            again = json.loads(run("targets", gpkg, "--session", "s", "--raw", "--json").stdout)
            self.assertAlmostEqual(again[0]["lat"], raw[0]["lat"], delta=1e-12)

    def test_needs_a_session(self):
        with tempfile.TemporaryDirectory() as tmp:
            gpkg = os.path.join(tmp, "p.gpkg")
            run("new", gpkg)
            proc = run("calibrate", gpkg, check=False)
            self.assertEqual(proc.returncode, 1)
            self.assertIn("the project has no session yet", proc.stderr)
