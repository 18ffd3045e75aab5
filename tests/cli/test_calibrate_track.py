"""tnav calibrate --method track on a stored session whose heading bias drifts: sightings and
targets generated with pymap3d (independent of tnav) from a known truth; the targets corrected at
their own time against truth, compared with a constant bias (--method exact); the refusal; the
contract keys and the bias-against-time table."""

import json
import math
import os
import random
import tempfile
import unittest

from tnavcli import run

try:
    import pymap3d
except ImportError:  # pragma: no cover
    pymap3d = None

OBSERVER = (45.0, 126.0, 200.0)
REFERENCES = {  # name: (lat, lon, h)
    "R1": (45.0034, 125.9990, 206.0),
    "R2": (45.0008, 126.0051, 210.0),
    "R3": (44.9955, 126.0030, 190.0),
}
T0 = 1_700_000_000.0  # session start (UTC seconds)
DURATION = 1200.0     # 20 min
PITCH_BIAS = 0.05


def heading_bias(t):
    """The drifting heading bias: 0.1 deg at the start to 0.4 deg after 20 min, linearly."""
    return 0.1 + 0.3 * (t - T0) / DURATION


def write_session(tmp, reference_times):
    """Observation and reference CSVs; reference sightings at `reference_times` (cycling through the
    reference points), targets every minute in between, and the targets' true positions."""
    rng = random.Random(7)
    lat0, lon0, h0 = OBSERVER
    rows = []
    names = list(REFERENCES)
    for i, t in enumerate(reference_times):
        name = names[i % len(names)]
        az, el, rng_m = pymap3d.geodetic2aer(*REFERENCES[name], lat0, lon0, h0)
        noise = rng.gauss(0, 0.005)
        rows.append((t, "reference", name, az + heading_bias(t) + noise, el + PITCH_BIAS + rng.gauss(0, 0.005), rng_m))
    truth = {}
    for k in range(20):
        t = T0 + 30 + 60 * k
        name = f"T{k}"
        az, el, dist = (17.0 * k + 5) % 360, 1.0 + 0.1 * k, 700.0 + 15 * k
        truth[name] = pymap3d.aer2geodetic(az, el, dist, lat0, lon0, h0)
        rows.append((t, "target", name, az + heading_bias(t), el + PITCH_BIAS, dist))
    rows.sort(key=lambda r: r[0])
    obs = os.path.join(tmp, "obs.csv")
    ref = os.path.join(tmp, "ref.csv")
    with open(obs, "w") as f:
        f.write("time,kind,name,lat,lon,h,heading,pitch,roll,range\n")
        for t, kind, name, az, el, r in rows:
            f.write(f"{t!r},{kind},{name},{lat0!r},{lon0!r},{h0!r},{az % 360!r},{el!r},0,{r!r}\n")
    with open(ref, "w") as f:
        f.write("name,lat,lon,h,sigma\n")
        for name, (lat, lon, h) in REFERENCES.items():
            f.write(f"{name},{lat!r},{lon!r},{h!r},0.02\n")
    return obs, ref, truth


def errors(targets, truth):
    """Horizontal error (metres) of each target against its true position."""
    out = {}
    for t in targets:
        e, n, _ = pymap3d.geodetic2enu(t["lat"], t["lon"], t["h"], *truth[t["name"]])
        out[t["name"]] = math.hypot(e, n)
    return out


@unittest.skipIf(pymap3d is None, "python3-pymap3d is not installed")
class CalibrateTrack(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.gpkg = os.path.join(self.tmp.name, "p.gpkg")
        run("new", self.gpkg)

    def tearDown(self):
        self.tmp.cleanup()

    def session(self, reference_times):
        obs, ref, truth = write_session(self.tmp.name, reference_times)
        run("import", self.gpkg, obs, "--references", ref, "--session", "s")
        return truth

    def targets(self):
        return json.loads(run("targets", self.gpkg, "--session", "s", "--json").stdout)

    def test_track_beats_a_constant_bias(self):
        truth = self.session([T0 + 120 * k for k in range(11)])  # every 2 min over 20 min
        exact = json.loads(run("calibrate", self.gpkg, "--session", "s", "--method", "exact", "--json").stdout)
        err_exact = errors(self.targets(), truth)
        j = json.loads(run("calibrate", self.gpkg, "--session", "s", "--method", "track", "--json").stdout)
        tracked = self.targets()
        err_track = errors(tracked, truth)
        self.assertTrue(all(t["calibrated"] for t in tracked))
        rms = lambda e: math.sqrt(sum(v * v for v in e.values()) / len(e))  # noqa: E731
        worst = lambda e: max(e.values())  # noqa: E731
        # A constant bias is off by up to 0.15 deg at the session's ends: about 2 m at 800 m.
        self.assertGreater(worst(err_exact), 1.0)
        self.assertLess(worst(err_track), 0.4)
        self.assertLess(rms(err_track), rms(err_exact) / 4)
        # The mean smoothed bias and a track that follows the drift.
        self.assertAlmostEqual(j["heading_bias_deg"], 0.25, delta=0.02)
        self.assertAlmostEqual(exact["heading_bias_deg"], 0.25, delta=0.02)
        self.assertEqual(len(j["track"]), 11)
        self.assertAlmostEqual(j["track"][0]["heading_bias_deg"], 0.1, delta=0.03)
        self.assertAlmostEqual(j["track"][-1]["heading_bias_deg"], 0.4, delta=0.03)
        self.assertAlmostEqual(j["track"][5]["pitch_bias_deg"], PITCH_BIAS, delta=0.02)
        # Each target's figures carry the bias's uncertainty at its time: the tracked (small)
        # 1-sigma, far below the 0.2 deg the imported paper model gives the unknown bias.
        raw = json.loads(run("targets", self.gpkg, "--session", "s", "--raw", "--json").stdout)
        for a, b in zip(sorted(tracked, key=lambda t: t["name"]), sorted(raw, key=lambda t: t["name"])):
            self.assertLess(a["ce90"], b["ce90"], a["name"])

    def test_json_keys_and_stored_method(self):
        self.session([T0 + 120 * k for k in range(11)])
        j = json.loads(run("calibrate", self.gpkg, "--session", "s", "--method", "track", "--json").stdout)
        for key in ("method", "heading_bias_deg", "pitch_bias_deg", "range_scale", "observer_offset_enu_m",
                    "residual_rms_m", "track"):
            self.assertIn(key, j)
        self.assertEqual(j["method"], "track")
        self.assertEqual(j["range_scale"], 1)
        self.assertEqual(j["observer_offset_enu_m"], [0, 0, 0])
        epoch = j["track"][0]
        for key in ("time", "heading_bias_deg", "pitch_bias_deg", "heading_sigma_deg", "pitch_sigma_deg"):
            self.assertIn(key, epoch)
        self.assertEqual([e["time"] for e in j["track"]], sorted(e["time"] for e in j["track"]))
        self.assertGreater(epoch["heading_sigma_deg"], 0)
        out = run("calibrate", self.gpkg, "--session", "s", "--method", "track").stdout
        self.assertIn("bias against time", out)
        self.assertIn("track method", out)
        self.assertEqual(out.count("+-"), 2 * 11 + 2)  # two per epoch, and the mean heading, pitch

    def test_refuses_a_single_time(self):
        self.session([T0 + 600])
        proc = run("calibrate", self.gpkg, "--session", "s", "--method", "track", check=False)
        self.assertEqual(proc.returncode, 1, proc.stderr)
        self.assertIn("2 distinct times", proc.stderr)
        # Nothing stored: the targets stay uncalibrated.
        self.assertFalse(any(t["calibrated"] for t in self.targets()))


if __name__ == "__main__":
    unittest.main()
