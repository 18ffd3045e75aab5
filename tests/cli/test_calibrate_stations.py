"""calibrate --per-station on a project: a unit re-aligned between two set-ups (its heading and
pitch bias differ at each), sightings generated with pymap3d (independent of tnav) from a known
truth. Each set-up's own calibration is recovered from its reference sightings, corrects its
shots (also shots imported after it), and a set-up without reference sightings keeps the
session's; every door (targets, measure, the survey shell's list) gives the same positions."""

import json
import os
import subprocess
import tempfile
import unittest

from tnavcli import TNAV, run, run_json

try:
    import pymap3d
except ImportError:  # pragma: no cover
    pymap3d = None

# Set-ups: where the unit stood, its heading and pitch bias there (measured - true).
STATIONS = {
    "S1": ((45.0, 126.0, 200.0), 0.20, 0.10),
    "S2": ((45.0, 126.0077, 204.0), -0.30, 0.05),   # ~600 m east; the unit re-aligned after the move
    "S3": ((44.9960, 126.0040, 198.0), 0.20, 0.10),  # no reference sightings from here
}
REFERENCES = {
    "R1": (45.0034, 125.9990, 206.0),
    "R2": (45.0008, 126.0051, 210.0),
    "R3": (44.9955, 126.0030, 190.0),
    "R4": (45.0040, 126.0110, 215.0),
}
TARGETS = {  # name: (station, truth)
    "T1": ("S1", (45.0050, 126.0020, 230.0)),
    "T2": ("S2", (45.0060, 126.0100, 240.0)),
    "T3": ("S3", (44.9930, 126.0080, 195.0)),
}


def row(t, kind, name, station, point, gnss=(0.0, 0.0)):
    """An observation from `station` whose GNSS reads `gnss` (east, north metres) off the truth."""
    (lat0, lon0, h0), dh, dp = STATIONS[station]
    az, el, rng = pymap3d.geodetic2aer(*point, lat0, lon0, h0)
    mlat, mlon, mh = pymap3d.enu2geodetic(gnss[0], gnss[1], 0.0, lat0, lon0, h0)
    return f"{t},{kind},{name},{mlat!r},{mlon!r},{mh!r},{(az + dh) % 360!r},{el + dp!r},0,{rng!r},{station}\n"


def error_m(fix, truth):
    e, n, u = pymap3d.geodetic2enu(fix["lat"], fix["lon"], fix["h"], *truth)
    return (e * e + n * n + u * u) ** 0.5


@unittest.skipIf(pymap3d is None, "python3-pymap3d is not installed")
class PerStation(unittest.TestCase):
    GNSS = {}  # station: its GNSS error (east, north metres)

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        d = self.tmp.name
        self.gpkg = os.path.join(d, "s.gpkg")
        self.obs = os.path.join(d, "obs.csv")
        self.ref = os.path.join(d, "ref.csv")
        with open(self.ref, "w") as f:
            f.write("name,lat,lon,h,sigma\n")
            for name, (lat, lon, h) in REFERENCES.items():
                f.write(f"{name},{lat!r},{lon!r},{h!r},0.01\n")
        with open(self.obs, "w") as f:
            f.write("time,kind,name,lat,lon,h,heading,pitch,roll,range,station\n")
            t = 0
            for station in ("S1", "S2", "S3"):
                if station != "S3":
                    for name, point in REFERENCES.items():
                        f.write(row(t, "reference", name, station, point, self.GNSS.get(station, (0.0, 0.0))))
                        t += 5
                for name, (at, point) in TARGETS.items():
                    if at == station:
                        f.write(row(t, "target", name, station, point, self.GNSS.get(station, (0.0, 0.0))))
                        t += 5
                t += 1000
        run("new", self.gpkg)
        run("import", self.gpkg, self.obs, "--references", self.ref, "--session", "S")

    def tearDown(self):
        self.tmp.cleanup()

    def targets(self):
        return {t["name"]: t for t in run_json("targets", self.gpkg, "--session", "S")}

    def test_each_set_up_gets_its_own_calibration(self):
        c = run_json("calibrate", self.gpkg, "--session", "S", "--per-station")
        own = {s["station"]: s for s in c["station_calibrations"]}
        self.assertEqual(sorted(own), [1, 2])
        self.assertAlmostEqual(own[1]["heading_bias_deg"], 0.20, delta=1e-6)
        self.assertAlmostEqual(own[1]["pitch_bias_deg"], 0.10, delta=1e-6)
        self.assertAlmostEqual(own[2]["heading_bias_deg"], -0.30, delta=1e-6)
        self.assertAlmostEqual(own[2]["pitch_bias_deg"], 0.05, delta=1e-6)
        self.assertEqual(own[1]["sightings"], 4)
        self.assertGreater(own[2]["sigmas"]["heading_bias_deg"], 0)
        # The session's, from both set-ups' sightings, lies between them.
        self.assertLess(c["heading_bias_deg"], 0.2)
        self.assertGreater(c["heading_bias_deg"], -0.3)
        none = c["stations_not_calibrated"]
        self.assertEqual([n["station"] for n in none], [3])
        self.assertIn("no reference sightings", none[0]["reason"])

        t = self.targets()
        self.assertLess(error_m(t["T1"], TARGETS["T1"][1]), 1e-3)
        self.assertLess(error_m(t["T2"], TARGETS["T2"][1]), 1e-3)
        # S3 has the session's calibration: its heading is off by what the mix leaves.
        self.assertGreater(error_m(t["T3"], TARGETS["T3"][1]), 0.05)
        self.assertTrue(all(x["calibrated"] for x in t.values()))

        # measure uses the same positions.
        m = run_json("measure", self.gpkg, "T1", "T2", "--session", "S")
        ref = pymap3d.geodetic2aer(*TARGETS["T2"][1], *TARGETS["T1"][1])
        self.assertAlmostEqual(m["slant_range"], ref[2], delta=2e-3)

        # A shot imported afterwards from S2 is corrected by S2's calibration.
        later = os.path.join(self.tmp.name, "later.csv")
        with open(later, "w") as f:
            f.write("time,kind,name,lat,lon,h,heading,pitch,roll,range,station\n")
            f.write(row(5000, "target", "T4", "S2", (45.0070, 126.0040, 220.0)))
        run("import", self.gpkg, later, "--session", "S")
        t = self.targets()
        self.assertLess(error_m(t["T4"], (45.0070, 126.0040, 220.0)), 1e-3)
        self.assertLess(error_m(t["T2"], TARGETS["T2"][1]), 1e-3)

        # The survey shell's list: the same numbers.
        shell = subprocess.run([TNAV, "survey", self.gpkg, "--no-window", "--session", "S"], input="list --json\nquit\n",
                               capture_output=True, text=True, timeout=120)
        self.assertEqual(shell.returncode, 0, shell.stderr)
        listed = next(json.loads(line) for line in shell.stdout.splitlines() if line.startswith("["))
        for x in listed:
            self.assertAlmostEqual(x["lat"], t[x["name"]]["lat"], delta=1e-10)
            self.assertAlmostEqual(x["h"], t[x["name"]]["h"], delta=1e-6)

    def test_without_per_station_the_second_set_up_is_off(self):
        c = run_json("calibrate", self.gpkg, "--session", "S")
        self.assertNotIn("station_calibrations", c)
        t = self.targets()
        # A quarter of a degree of heading mismatch at about 700 m.
        self.assertGreater(error_m(t["T2"], TARGETS["T2"][1]), 1.0)

    def test_refused_with_a_whole_session_method(self):
        r = run("calibrate", self.gpkg, "--session", "S", "--per-station", "--method", "track", check=False)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--per-station goes with --method paper, exact or full", r.stderr)

    def test_calibrating_again_without_it_drops_the_set_ups(self):
        run("calibrate", self.gpkg, "--session", "S", "--per-station")
        run("calibrate", self.gpkg, "--session", "S")
        self.assertGreater(error_m(self.targets()["T2"], TARGETS["T2"][1]), 1.0)


@unittest.skipIf(pymap3d is None, "python3-pymap3d is not installed")
class PerStationOffsets(PerStation):
    """The GNSS at S2 reads 2 m east of the truth: S2's own offset removes it, and the scene's
    observer at S2 is where S2's shots start (each set-up's own offset)."""
    GNSS = {"S2": (2.0, 0.0)}

    def test_each_set_up_gets_its_own_offset(self):
        c = run_json("calibrate", self.gpkg, "--session", "S", "--per-station", "--estimate", "offset")
        own = {s["station"]: s for s in c["station_calibrations"]}
        self.assertAlmostEqual(own[2]["observer_offset_enu_m"][0], -2.0, delta=1e-3)
        self.assertAlmostEqual(own[2]["observer_offset_enu_m"][1], 0.0, delta=1e-3)
        self.assertAlmostEqual(own[1]["observer_offset_enu_m"][0], 0.0, delta=1e-3)
        self.assertAlmostEqual(own[2]["heading_bias_deg"], -0.30, delta=1e-5)
        t = self.targets()
        self.assertLess(error_m(t["T1"], TARGETS["T1"][1]), 1e-3)
        self.assertLess(error_m(t["T2"], TARGETS["T2"][1]), 1e-3)
        png = os.path.join(self.tmp.name, "top.png")
        run("snapshot", self.gpkg, "--session", "S", "--view", "top", "-o", png)
        self.assertTrue(os.path.getsize(png) > 0)

    # The cases of the parent class hold with the offset too; one is enough here.
    test_each_set_up_gets_its_own_calibration = None
    test_without_per_station_the_second_set_up_is_off = None
    test_calibrating_again_without_it_drops_the_set_ups = None


if __name__ == "__main__":
    unittest.main()
