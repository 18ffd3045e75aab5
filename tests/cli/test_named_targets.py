"""Named targets from all their shots, through the command line, against truth that pymap3d computes:
a mast shot five times from each of two stations 90 deg apart (static, adjusted), the same with a
blunder (flagged and left out), a target given as moving, and an aircraft at 150 m/s through a 2 g
turn (moving, tracked with no shot gated)."""

import csv
import math
import os
import random
import sqlite3
import tempfile
import unittest

import pymap3d

from tnavcli import run, run_json

HEADER = ["time", "kind", "name", "lat", "lon", "h", "heading", "pitch", "roll", "range", "motion"]
TRUTH = (36.0, 127.0, 80.0)
# The paper's systematic errors (1-sigma) with a random part of 0.01 deg and 2 cm.
SENSOR = ["--sigma-position", "0.02,0.02,0", "--sigma-heading", "0.01", "--sigma-pitch", "0.01",
          "--sigma-range", "0.02,0"]
BIAS = {"east": 0.2, "north": 0.2, "heading": 0.2, "pitch": 0.1, "scale": 0.0015}


def iso(t):
    whole = int(math.floor(t))
    ms = int(round((t - whole) * 1000))
    return f"2026-12-14T10:{whole // 60:02d}:{whole % 60:02d}.{ms:03d}Z"


class Station:
    def __init__(self, rng, east, north, up):
        self.lat, self.lon, self.h = pymap3d.enu2geodetic(east, north, up, *TRUTH)
        self.bias = {k: v * rng.gauss(0, 1) for k, v in BIAS.items()}

    def shoot(self, rng, target, t, name, heading_blunder=0.0, motion=""):
        """One row: the observation as the unit measures it (the set-up's systematic errors, the shot's
        random ones)."""
        az, el, srange = pymap3d.geodetic2aer(*target, self.lat, self.lon, self.h)
        lat, lon, h = pymap3d.enu2geodetic(self.bias["east"] + 0.02 * rng.gauss(0, 1),
                                           self.bias["north"] + 0.02 * rng.gauss(0, 1), 0,
                                           self.lat, self.lon, self.h)
        return {"time": iso(t), "kind": "target", "name": name, "lat": repr(lat), "lon": repr(lon), "h": repr(h),
                "heading": repr((az + self.bias["heading"] + 0.01 * rng.gauss(0, 1) + heading_blunder) % 360),
                "pitch": repr(el + self.bias["pitch"] + 0.01 * rng.gauss(0, 1)), "roll": "0",
                "range": repr(srange * (1 + self.bias["scale"]) + 0.02 * rng.gauss(0, 1)), "motion": motion}


def horizontal_error(t, truth):
    e, n, _ = pymap3d.geodetic2enu(t["lat"], t["lon"], t["h"], *truth)
    return math.hypot(e, n)


class NamedTargets(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.gpkg = os.path.join(self.dir, "p.gpkg")
        run("new", self.gpkg)

    def tearDown(self):
        self.tmp.cleanup()

    def import_rows(self, session, rows):
        path = os.path.join(self.dir, f"{session}.csv")
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=HEADER)
            w.writeheader()
            w.writerows(rows)
        run("import", self.gpkg, path, "--session", session, *SENSOR)

    def two_stations(self, seed, blunder=False):
        rng = random.Random(seed)
        a = Station(rng, 0, -300, -20)
        b = Station(rng, -300, 0, -10)
        rows = []
        for k in range(5):
            rows.append(a.shoot(rng, TRUTH, 10 * k, "mast"))
        for k in range(5):
            rows.append(b.shoot(rng, TRUTH, 120 + 10 * k, "mast", 5.0 if blunder and k == 2 else 0.0))
        return rows

    def test_a_static_target_from_two_stations(self):
        seeds = 40
        within = 0
        for seed in range(seeds):
            session = f"s{seed}"
            self.import_rows(session, self.two_stations(seed))
            targets = run_json("targets", self.gpkg, "--session", session)
            self.assertEqual(len(targets), 1)
            t = targets[0]
            self.assertEqual((t["name"], t["motion"], t["shots"], t["used"]), ("mast", "static", 10, 10))
            self.assertFalse(t["motion_given"])
            self.assertEqual(t["first_time"], iso(0))
            self.assertEqual(t["last_time"], iso(160))
            self.assertLessEqual(t["chi_square"], t["chi_square_limit"])
            self.assertEqual(t["dof"], 27)
            shots = run_json("targets", self.gpkg, "--session", session, "--shots")
            self.assertEqual(len(shots), 10)
            self.assertEqual({s["station"] for s in shots}, {1, 2})
            self.assertLess(t["ce90"], min(s["ce90"] for s in shots))
            within += horizontal_error(t, TRUTH) <= t["ce90"]
        print(f"\nmast from two stations, {seeds} seeds: error within CE90 in {within}", flush=True)
        # 90 % expected; 40 seeds give a binomial standard deviation of 4.7 %.
        self.assertGreaterEqual(within, 0.8 * seeds, within)
        # The GIS layers: one target feature per name, every shot, the stations.
        db = sqlite3.connect(self.gpkg)
        self.assertEqual(db.execute("SELECT count(*) FROM targets").fetchone()[0], seeds)
        self.assertEqual(db.execute("SELECT count(*) FROM shots").fetchone()[0], 10 * seeds)
        self.assertEqual(db.execute("SELECT count(*) FROM stations").fetchone()[0], 2 * seeds)
        self.assertEqual(db.execute("SELECT count(*) FROM tracks").fetchone()[0], 0)
        db.close()

    def test_a_blunder_is_flagged_and_left_out(self):
        self.import_rows("b", self.two_stations(7, blunder=True))
        t = run_json("targets", self.gpkg)[0]
        self.assertEqual((t["motion"], t["shots"], t["used"]), ("static", 10, 9))
        shots = run_json("targets", self.gpkg, "--shots")
        self.assertEqual([s["flag"] for s in shots].count("blunder"), 1)
        self.assertEqual(shots[7]["flag"], "blunder")
        self.assertGreater(shots[7]["residual_m"], 20)
        self.assertLess(horizontal_error(t, TRUTH), 2 * t["ce90"])
        # The stored shots layer holds the same flags.
        db = sqlite3.connect(self.gpkg)
        self.assertEqual(db.execute("SELECT count(*) FROM shots WHERE flag = 'blunder'").fetchone()[0], 1)
        db.close()

    def test_the_motion_column_decides(self):
        rng = random.Random(3)
        a = Station(rng, 0, -300, -20)
        rows = [a.shoot(rng, TRUTH, 10 * k, "mast", motion="moving" if k == 4 else "") for k in range(5)]
        self.import_rows("m", rows)
        t = run_json("targets", self.gpkg)[0]
        self.assertEqual((t["motion"], t["motion_given"]), ("moving", True))
        db = sqlite3.connect(self.gpkg)
        self.assertEqual(db.execute("SELECT motion, motion_given FROM targets").fetchone(), ("moving", 1))
        self.assertEqual(db.execute("SELECT count(*) FROM tracks").fetchone()[0], 1)
        db.close()
        # A bad value names the file, line and column.
        rows[1]["motion"] = "parked"
        path = os.path.join(self.dir, "bad.csv")
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=HEADER)
            w.writeheader()
            w.writerows(rows)
        proc = run("import", self.gpkg, path, "--session", "bad", check=False)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("bad.csv:3", proc.stderr)
        self.assertIn("motion", proc.stderr)
        self.assertIn("parked", proc.stderr)

    def test_a_station_column_names_the_setups(self):
        """Two set-ups 2 m apart a few seconds apart (re-levelled on one spot: position and time alone
        would call them one) are two stations when the rows say so; a later import continues a
        station by its label; a row without one follows the station before it."""
        rng = random.Random(7)
        a = Station(rng, 0, -300, -20)
        b = Station(rng, 2, -300, -20)
        rows = [dict(a.shoot(rng, TRUTH, k, "mast"), station="S1") for k in range(4)]
        rows += [dict(b.shoot(rng, TRUTH, 5 + k, "mast"), station="S2") for k in range(4)]
        rows.append(dict(b.shoot(rng, TRUTH, 10, "mast"), station=""))
        header = HEADER + ["station"]

        def write(name, rows):
            path = os.path.join(self.dir, name)
            with open(path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=header)
                w.writeheader()
                w.writerows(rows)
            return path

        run("import", self.gpkg, write("s.csv", rows), "--session", "s", *SENSOR)
        run("import", self.gpkg, write("more.csv", [dict(a.shoot(rng, TRUTH, 30, "mast"), station="S1")]),
            "--session", "s", *SENSOR)
        db = sqlite3.connect(self.gpkg)
        stations = db.execute("SELECT station, label, observations FROM stations ORDER BY station").fetchall()
        self.assertEqual(stations, [(1, "S1", 5), (2, "S2", 5)])
        shots = [r[0] for r in db.execute("SELECT station FROM shots ORDER BY observation_id")]
        self.assertEqual(shots, [1, 1, 1, 1, 2, 2, 2, 2, 2, 1])
        given = [r[0] for r in db.execute("SELECT station FROM observations ORDER BY id")]
        self.assertEqual(given, ["S1"] * 4 + ["S2"] * 4 + [None, "S1"])
        db.close()
        # Without the column the same rows are one station: the labels are what split them.
        run("import", self.gpkg, write("auto.csv", [dict(r, station="") for r in rows]), "--session", "auto",
            *SENSOR)
        db = sqlite3.connect(self.gpkg)
        self.assertEqual(db.execute("SELECT count(*) FROM stations s JOIN sessions n ON n.id = s.session_id "
                                    "WHERE n.name = 'auto'").fetchone()[0], 1)
        db.close()
        bad = write("bad.csv", [dict(rows[0], station="S\x01")])
        r = run("import", self.gpkg, bad, "--session", "bad", check=False)
        self.assertEqual(r.returncode, 1)
        self.assertIn("bad.csv:2: column station", r.stderr)

    def test_an_aircraft_at_150_metres_a_second_through_a_2g_turn(self):
        rng = random.Random(11)
        station = Station(rng, -2000, -1500, 0)
        # 30 s straight east at 150 m/s, then a 2 g turn to the north (radius v^2 / a), 1 Hz shots.
        v, a = 150.0, 2 * 9.80665
        radius = v * v / a
        rows, truth = [], []
        for k in range(60):
            t = float(k)
            if t <= 30:
                e, n, course = v * t, 0.0, 90.0
            else:
                phi = v * (t - 30) / radius
                e, n = v * 30 + radius * math.sin(phi), radius * (1 - math.cos(phi))
                course = 90 - math.degrees(phi)
            point = pymap3d.enu2geodetic(e, n, 300.0, *TRUTH)
            truth.append((point, course))
            rows.append(station.shoot(rng, point, t, "jet"))
        self.import_rows("air", rows)
        t = run_json("targets", self.gpkg)[0]
        self.assertEqual((t["motion"], t["shots"]), ("moving", 60))
        track = run_json("targets", self.gpkg, "--track", "jet")
        smoothed = track["smoothed"]
        self.assertEqual(len(smoothed), 60)
        self.assertFalse([e for e in smoothed if e["gated"]])
        for e in smoothed[5:]:
            self.assertLess(abs(e["speed"] - v), 0.05 * v, e["time"])
        # The target's current position is the latest smoothed fix.
        self.assertAlmostEqual(t["lat"], smoothed[-1]["lat"], delta=1e-9)
        self.assertAlmostEqual(t["lon"], smoothed[-1]["lon"], delta=1e-9)
        self.assertLess(horizontal_error(t, truth[-1][0]), 3 * t["ce90"])


if __name__ == "__main__":
    unittest.main()
