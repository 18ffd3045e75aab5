"""One truth for every target: every door gives the same figures, and they are the right ones.

A project with two sessions: "field", a simulated device log (its GST sentences report the
observer's position 1-sigma with every shot, its PASHR sentences the INS heading 1-sigma, which
holds for the shots whose laser gave no azimuth) imported with random sensor parts and calibrated, its
moving target renamed from truck to lorry in the survey shell; "second", the example survey of
resources/ under another sensor model, with reference points. For every target, CE90, LE90 and SEP
from `targets --json`, the survey shell's `list --json` and `uncertainty`, and the CSV, GeoJSON and
CoT exports must agree (to the digits each prints) and equal an independent truth: `tnav locate`
of the observation corrected here by the stored calibration (pymap3d for the observer offset),
under the session's calibrated model with the reported sigmas in place of its random parts. For a
set of pairs, the five measure sigmas from `measure --json`, `measure --all --json` and the shell's
`measure --json` must agree and equal a numpy propagation written here from the method
(docs/method.md): shared systematic parts within a session, each shot its own random parts.
The viewer's balloon and measurement and the snapshot's ellipsoids are checked the same way by
tests/viz/consistency_test.cpp."""

import csv
import io
import json
import math
import os
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

import numpy as np
import pymap3d

from tnavcli import TNAV, run, run_json

HERE = os.path.dirname(os.path.abspath(__file__))
RESOURCES = os.path.join(HERE, "..", "..", "resources")
# What the simulated log's GST sentences report: latitude, longitude and altitude 1-sigma.
GST_EAST, GST_NORTH, GST_UP = 0.30, 0.30, 0.60
FIELD_SENSOR = ["--sigma-heading", "0.01", "--sigma-pitch", "0.01", "--sigma-range", "0.02"]
SECOND_SENSOR = ["--sigma-position", "0.03,0.03,0.05", "--sigma-heading", "0.006", "--sigma-pitch", "0.005",
                 "--sigma-range", "0.003"]


def ins_heading(log):
    """The PASHR heading 1-sigma of the log, and the ranges (metres, to 1 cm) of the laser shots that
    gave no azimuth, whose heading (and so its reported sigma) comes from the INS."""
    sigma = None
    ranges = set()
    with open(log, errors="replace") as f:
        for line in f:
            fields = line.strip().split("*")[0].split(",")
            if fields[0] == "$PASHR" and len(fields) > 9 and sigma is None:
                sigma = float(fields[9])
            if fields[0] == "$PLTIT" and len(fields) > 9 and fields[1] == "HV" and fields[4] == "":
                d = float(fields[8]) * (0.3048 if fields[9] == "F" else 1)
                ranges.add(round(d, 2))
    return sigma, ranges


def survey(gpkg, commands, *args):
    env = dict(os.environ, TNAV_HISTORY=os.devnull)
    env.pop("DISPLAY", None)
    proc = subprocess.run([TNAV, "survey", gpkg, "--no-window", *args], input="\n".join(commands) + "\n",
                          capture_output=True, text=True, timeout=120, env=env)
    if proc.returncode != 0 or "error:" in proc.stderr:
        raise AssertionError(f"tnav survey: {proc.returncode}: {proc.stderr}")
    return proc.stdout


def model_options(model, reported=None):
    """tnav locate's sensor options for a model of `sessions --json`, the reported sigmas
    (east, north, up, heading or None) in place of its random parts."""
    pos = model["position_enu_m"]
    sigma_pos = list(pos["sigma"])
    sigma_heading = model["heading_deg"]["sigma"]
    if reported:
        sigma_pos = list(reported[:3])
        if reported[3] is not None:
            sigma_heading = reported[3]
    return ["--sensor", "zero",
            "--bias-position", ",".join(repr(v) for v in pos["bias"]),
            "--sigma-position", ",".join(repr(v) for v in sigma_pos),
            "--bias-heading", repr(model["heading_deg"]["bias"]), "--sigma-heading", repr(sigma_heading),
            "--bias-pitch", repr(model["pitch_deg"]["bias"]), "--sigma-pitch", repr(model["pitch_deg"]["sigma"]),
            "--bias-range", f"{model['range_constant_m']['bias']!r},{model['range_proportional']['bias']!r}",
            "--sigma-range", f"{model['range_constant_m']['sigma']!r},{model['range_proportional']['sigma']!r}"]


def variances(model, part, reported=None):
    """The seven error variances of a model (radians for the angles), as the method orders them."""
    pos = list(model["position_enu_m"][part])
    heading = model["heading_deg"][part]
    if part == "sigma" and reported:
        pos = list(reported[:3])
        if reported[3] is not None:
            heading = reported[3]
    rad = math.pi / 180
    return np.array([pos[0] ** 2, pos[1] ** 2, pos[2] ** 2, (heading * rad) ** 2,
                     (model["pitch_deg"][part] * rad) ** 2, model["range_constant_m"][part] ** 2,
                     model["range_proportional"][part] ** 2])


def jacobian(heading, pitch, d):
    h, p = math.radians(heading), math.radians(pitch)
    unit = np.array([math.cos(p) * math.sin(h), math.cos(p) * math.cos(h), math.sin(p)])
    j = np.zeros((3, 7))
    j[:, :3] = np.eye(3)
    j[:, 3] = d * np.array([math.cos(p) * math.cos(h), -math.cos(p) * math.sin(h), 0])
    j[:, 4] = d * np.array([-math.sin(p) * math.sin(h), -math.sin(p) * math.cos(h), math.cos(p)])
    j[:, 5] = unit
    j[:, 6] = d * unit
    return j


def enu_to_ecef(lat, lon):
    """The rotation from the ENU frame at (lat, lon) to ECEF (columns: east, north, up)."""
    la, lo = math.radians(lat), math.radians(lon)
    return np.array([[-math.sin(lo), -math.sin(la) * math.cos(lo), math.cos(la) * math.cos(lo)],
                     [math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la) * math.sin(lo)],
                     [0, math.cos(la), math.sin(la)]])


def measure_sigmas(delta, cov):
    e, n, u = delta
    hz = math.hypot(e, n)
    s = math.sqrt(e * e + n * n + u * u)
    deg = 180 / math.pi
    grads = {
        "slant_range": np.array([e, n, u]) / s,
        "horizontal_range": np.array([e, n, 0]) / hz,
        "height_difference": np.array([0, 0, 1.0]),
        "azimuth": np.array([n, -e, 0]) / hz ** 2 * deg,
        "elevation": np.array([-u * e / (hz * s * s), -u * n / (hz * s * s), hz / (s * s)]) * deg,
    }
    return {k: math.sqrt(g @ cov @ g) for k, g in grads.items()}


class OneTruth(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="tnav-consistency-")
        d = cls.dir
        cls.gpkg = os.path.join(d, "p.gpkg")
        run("simulate-log", "--out", d)
        run("nmea2csv", os.path.join(d, "survey.nmea"), "-o", os.path.join(d, "field.csv"), "--quiet")
        run("new", cls.gpkg)
        run("import", cls.gpkg, os.path.join(d, "survey.nmea"), "--references", os.path.join(d, "references.csv"),
            "--session", "field", *FIELD_SENSOR)
        run("import", cls.gpkg, os.path.join(RESOURCES, "example-observations.csv"), "--references",
            os.path.join(RESOURCES, "example-references.csv"), "--session", "second", *SECOND_SENSOR)
        cls.calibration = run_json("calibrate", cls.gpkg, "--session", "field")
        # The raw observations of each session, by (name, time), the truck under its new name.
        cls.raw = {}
        for session, path in (("field", os.path.join(d, "field.csv")),
                              ("second", os.path.join(RESOURCES, "example-observations.csv"))):
            with open(path, newline="") as f:
                for row in csv.DictReader(f):
                    if row["kind"] == "target":
                        name = "lorry" if session == "field" and row["name"] == "truck" else row["name"]
                        cls.raw[(session, name, row["time"])] = row
        cls.shell_field = survey(cls.gpkg, ["rename truck lorry", "list --json"]
                                 + [f"uncertainty {n}" for n in ("mast", "gate", "lorry", "T1")]
                                 + ["measure mast gate --json", "measure T1 lorry --json", "quit"],
                                 "--session", "field")
        cls.sessions = {s["name"]: s for s in run_json("sessions", cls.gpkg)}
        cls.ins_sigma, cls.ins_ranges = ins_heading(os.path.join(d, "survey.nmea"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def targets(self, session, *args):
        return run_json("targets", self.gpkg, "--session", session, *args)

    def latest(self, session):
        out = {}
        for t in self.targets(session):
            out[t["name"]] = t
        return out

    def corrected(self, session, raw):
        """The raw observation with the stored calibration applied (docs/method.md): heading and pitch
        minus their biases, range divided by the scale, the observer moved by the offset."""
        lat, lon, h = float(raw["lat"]), float(raw["lon"]), float(raw["h"])
        heading, pitch, rng = float(raw["heading"]), float(raw["pitch"]), float(raw["range"])
        if session == "field":
            c = self.calibration
            heading -= c["heading_bias_deg"]
            pitch -= c["pitch_bias_deg"]
            rng /= c["range_scale"]
            e, n, u = c["observer_offset_enu_m"]
            lat, lon, h = pymap3d.enu2geodetic(e, n, u, lat, lon, h)
        return (lat, lon, h), heading, pitch, rng

    def model(self, session):
        s = self.sessions[session]
        return s["calibrated_sensor_model"] if session == "field" else s["sensor_model"]

    def reported(self, session, raw):
        """What the device reported for the shot: east, north, up and heading 1-sigma (None: nothing)."""
        if session != "field":
            return None
        ins = round(float(raw["range"]), 2) in self.ins_ranges
        return (GST_EAST, GST_NORTH, GST_UP, self.ins_sigma if ins else None)

    def test_the_field_session_is_what_the_test_sets_up(self):
        self.assertIsNotNone(self.sessions["field"]["calibrated_sensor_model"])
        self.assertIsNone(self.sessions["second"]["calibrated_sensor_model"])
        names = {t["name"] for t in self.targets("field")}
        self.assertIn("lorry", names)
        self.assertNotIn("truck", names)
        track = run_json("targets", self.gpkg, "--session", "field", "--track", "lorry")
        self.assertGreater(len(track["smoothed"]), 10)

    def test_every_target_against_locate(self):
        for session in ("field", "second"):
            rows = self.targets(session, "--shots")
            self.assertGreater(len(rows), 5)
            for t in rows:
                raw = self.raw[(session, t["name"], t["time"])]
                observer, heading, pitch, rng = self.corrected(session, raw)
                truth = run_json("locate", "--observer", ",".join(repr(v) for v in observer), "--heading",
                                 repr(heading), "--pitch", repr(pitch), "--range", repr(rng),
                                 *model_options(self.model(session), self.reported(session, raw)))
                where = f"{session} {t['name']} {t['time']}"
                self.assertAlmostEqual(t["lat"], truth["lat"], delta=1e-9, msg=where)
                self.assertAlmostEqual(t["lon"], truth["lon"], delta=1e-9, msg=where)
                self.assertAlmostEqual(t["h"], truth["h"], delta=1e-4, msg=where)
                u = truth["uncertainty"]
                for key, want in (("ce90", u["ce90_m"]), ("le90", u["le90_m"]), ("sep", u["sep50_m"])):
                    self.assertAlmostEqual(t[key], want, delta=1e-7 * (1 + want), msg=f"{where} {key}")

    def test_every_door_gives_the_stored_figures(self):
        rows = self.targets("field")
        key = lambda t: (t["name"], t["time"])
        stored = {key(t): t for t in rows}
        # The shell's list --json: the same array.
        listed = [json.loads(line) for line in self.shell_field.splitlines() if line.startswith("[")]
        self.assertEqual(len(listed), 1)
        self.assertEqual(listed[0], rows)
        # The shell's uncertainty: each named target's estimate, to the 3 digits it prints.
        latest = self.latest("field")
        blocks = self.shell_field.split("uncertainty of ")[1:]
        self.assertEqual(len(blocks), 4)
        for block in blocks:
            name = block.split()[0]
            t = latest[name]
            ce = next(line for line in block.splitlines() if "CEP50 / CE90" in line)
            le = next(line for line in block.splitlines() if "LE90" in line and "CE90" not in line)
            sep = next(line for line in block.splitlines() if "SEP50 / SEP90" in line)
            self.assertEqual(ce.split("/")[2].split()[0], f"{t['ce90']:.3f}", name)
            self.assertEqual(le.split()[1], f"{t['le90']:.3f}", name)
            self.assertEqual(sep.split("/")[1].split()[-1], f"{t['sep']:.3f}", name)
        # The exports, every row.
        out = os.path.join(self.dir, "field")
        for fmt in ("csv", "geojson", "cot"):
            run("export", self.gpkg, "--session", "field", "--format", fmt, "-o", f"{out}.{fmt}")
        with open(f"{out}.csv", newline="") as f:
            exported = list(csv.DictReader(f))
        self.assertEqual(len(exported), len(rows))
        for e in exported:
            t = stored[(e["name"], e["time"])]
            for k in ("ce90", "le90", "sep"):
                self.assertEqual(float(e[k]), t[k], f"csv {e['name']} {k}")
        # The rename is seen by the export's tracks: every lorry shot is on the lorry's track.
        run("export", self.gpkg, "--session", "field", "--format", "csv", "--shots", "-o", f"{out}-shots.csv")
        with open(f"{out}-shots.csv", newline="") as f:
            lorry = [e for e in csv.DictReader(f) if e["name"] == "lorry"]
        self.assertGreater(len(lorry), 10)
        self.assertEqual({e["track"] for e in lorry}, {"lorry"})
        with open(f"{out}.geojson") as f:
            collection = json.load(f)
        tracks = [x["properties"]["name"] for x in collection["features"] if x["geometry"]["type"] == "LineString"]
        self.assertEqual(tracks, ["lorry"])
        features = [x["properties"] for x in collection["features"] if x["geometry"]["type"] == "Point"]
        self.assertEqual(len(features), len(rows))
        for p in features:
            t = stored[(p["name"], p["time"])]
            for k in ("ce90", "le90", "sep"):
                self.assertEqual(p[k], t[k], f"geojson {p['name']} {k}")
        events = [ET.parse(os.path.join(f"{out}.cot", n)).getroot() for n in os.listdir(f"{out}.cot")]
        count = 0
        for ev in events:
            count += 1
            name = ev.find("detail/contact").get("callsign")
            t = stored[(name, ev.get("time"))]
            self.assertEqual(float(ev.find("point").get("ce")), t["ce90"], name)
            self.assertEqual(float(ev.find("point").get("le")), t["le90"], name)
        self.assertEqual(count, len(rows))

    def pair_truth(self, session, a, b, b_random=True):
        """The measure sigmas from a to b by the method: systematic parts shared within the session,
        each shot its own random parts, the observer's random error shared from one fix. Without
        `b_random`, b's random parts are left out (what remains of a moving b, whose track holds
        them with less than its latest shot's)."""
        model = self.model(session)
        shots = []
        for t in (a, b):
            raw = self.raw[(session, t["name"], t["time"])]
            observer, heading, pitch, rng = self.corrected(session, raw)
            shots.append((observer, jacobian(heading, pitch, rng), variances(model, "sigma", self.reported(session, raw))))
        sys = variances(model, "bias")
        (oa, ja, rnd_a), (ob, jb, rnd_b) = shots
        if not b_random:
            rnd_b = np.zeros(7)
        # Each Jacobian from its observer's ENU frame into the one at target a, where the measure is.
        at = enu_to_ecef(a["lat"], a["lon"]).T
        ja = at @ enu_to_ecef(oa[0], oa[1]) @ ja
        jb = at @ enu_to_ecef(ob[0], ob[1]) @ jb
        dj = jb - ja
        same_fix = np.linalg.norm(np.array(pymap3d.geodetic2ecef(*oa)) - np.array(pymap3d.geodetic2ecef(*ob))) < 1e-3
        if same_fix:
            shared = sys.copy()
            shared[:3] += rnd_a[:3]
            own_a, own_b = rnd_a.copy(), rnd_b.copy()
            own_a[:3] = 0
            own_b[:3] = 0
            cov = dj @ np.diag(shared) @ dj.T + ja @ np.diag(own_a) @ ja.T + jb @ np.diag(own_b) @ jb.T
        else:
            cov = dj @ np.diag(sys) @ dj.T + ja @ np.diag(rnd_a) @ ja.T + jb @ np.diag(rnd_b) @ jb.T
        delta = pymap3d.geodetic2enu(b["lat"], b["lon"], b["h"], a["lat"], a["lon"], a["h"])
        return measure_sigmas(delta, cov)

    def test_every_door_gives_the_same_pair_sigmas(self):
        shell = {(m["from"], m["to"]): m for m in
                 (json.loads(line) for line in self.shell_field.splitlines() if line.startswith("{"))}
        self.assertEqual(len(shell), 2)
        for session, pairs in (("field", [("mast", "gate"), ("T1", "lorry")]),
                               ("second", [("mast", "silo"), ("bridge", "truck")])):
            latest = self.latest(session)
            table = {(m["from"], m["to"]): m for m in
                     run_json("measure", self.gpkg, "--session", session, "--all")}
            for a, b in pairs:
                one = run_json("measure", self.gpkg, a, b, "--session", session)
                self.assertEqual(set(one["sigma"]), {"slant_range", "horizontal_range", "height_difference",
                                                     "azimuth", "elevation"})
                both = table.get((a, b))
                self.assertIsNotNone(both, (a, b))
                for k, v in one["sigma"].items():
                    self.assertAlmostEqual(both["sigma"][k], v, delta=1e-12 * (1 + v), msg=f"--all {a} {b} {k}")
                if session == "field":
                    self.assertEqual(shell[(a, b)], one)
                truth = self.pair_truth(session, latest[a], latest[b])
                if b in ("lorry", "truck"):
                    # A moving b is its smoothed track (its error independent of a's) plus its latest
                    # shot's systematic errors (shared with a): at least what b without its random
                    # parts gives (the track's own error comes on top; its size is the tracker's).
                    low = self.pair_truth(session, latest[a], latest[b], b_random=False)
                    for k, v in low.items():
                        self.assertGreater(one["sigma"][k], v * (1 - 1e-9), msg=f"{session} {a} {b} {k}")
                    continue
                for k, v in truth.items():
                    self.assertAlmostEqual(one["sigma"][k], v, delta=1e-6 * v + 1e-9, msg=f"{session} {a} {b} {k}")

    def test_two_sessions_need_a_choice(self):
        for args in (["targets", self.gpkg], ["measure", self.gpkg, "mast", "gate"], ["calibrate", self.gpkg],
                     ["snapshot", self.gpkg, "-o", os.path.join(self.dir, "x.png")]):
            proc = run(*args, check=False)
            self.assertEqual(proc.returncode, 2, args)
            self.assertIn("'field', 'second'", proc.stderr, args)
            self.assertIn("--session", proc.stderr, args)


if __name__ == "__main__":
    unittest.main()
