"""tnav snapshot (and view) of several sessions and projects in one scene.

Project A holds 'morning' (a survey simulated by tnav, imported with its reference points and
calibrated) and 'evening' (a small CSV of this test's); project B holds 'ridge' (another small CSV,
600 m away, with a target named T01 as A's morning has). `snapshot --json` lists what the picture
shows; the truth is each file's own `targets --json`, session by session: the scene of several
sessions must hold the union of their targets, each attributed to its session and file, at the same
position with the same CE90 and LE90, and a name found in two sessions labelled with its session in
both. The pairing rule of --session and its errors (exit code, message naming the file and its
sessions, no picture written) are checked too.
"""

import math
import os
import shutil
import tempfile
import unittest

from projectdata import OBS_HEADER, write_csv
from tnavcli import UsageErrors, run, run_json


def shot(time, name, heading, pitch, rng, lat="45.004", lon="126.006", h="205"):
    return {"time": time, "kind": "target", "name": name, "lat": lat, "lon": lon, "h": h, "heading": heading,
            "pitch": pitch, "roll": "0", "range": rng}


RIDGE = [
    shot("2026-12-14T12:00:00.000Z", "T01", "30", "1.0", "500"),
    shot("2026-12-14T12:00:10.000Z", "B1", "120", "-0.5", "800"),
    shot("2026-12-14T12:00:20.000Z", "B2", "200", "0.8", "650"),
    shot("2026-12-14T12:00:30.000Z", "B2", "200.02", "0.81", "650.3"),
]
EVENING = [
    shot("2026-12-14T18:00:00.000Z", "E1", "300", "2.0", "400", lat="44.999", lon="125.999", h="201"),
]


class SessionsScene(UsageErrors, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="tnav-sessions-")
        d = cls.dir
        run("simulate", "survey", "--out", os.path.join(d, "sim"))
        cls.a = os.path.join(d, "A.gpkg")
        cls.b = os.path.join(d, "B.gpkg")
        run("new", cls.a)
        run("import", cls.a, os.path.join(d, "sim", "obs.csv"), "--references", os.path.join(d, "sim", "ref.csv"),
            "--session", "morning")
        run("calibrate", cls.a, "--session", "morning", "--estimate", "scale,offset")
        write_csv(os.path.join(d, "evening.csv"), OBS_HEADER, EVENING)
        run("import", cls.a, os.path.join(d, "evening.csv"), "--session", "evening")
        write_csv(os.path.join(d, "ridge.csv"), OBS_HEADER, RIDGE)
        run("new", cls.b)
        run("import", cls.b, os.path.join(d, "ridge.csv"), "--session", "ridge")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def png(self, name):
        return os.path.join(self.dir, name)

    def snapshot_json(self, *args):
        out = self.png("scene.png")
        j = run_json("snapshot", *args, "-o", out, "--size", "320x200", "--ellipsoids")
        self.assertTrue(os.path.getsize(out) > 0)
        os.remove(out)
        return j

    def truth(self, file, session):
        return run_json("targets", file, "--session", session)

    def assert_union(self, scene, parts):
        """parts: (file, session) in the order drawn; the scene's targets must be their union."""
        own = {(os.path.basename(f), s): self.truth(f, s) for f, s in parts}
        counts = {}
        for targets in own.values():
            for name in {t["name"] for t in targets}:
                counts[name] = counts.get(name, 0) + 1
        self.assertEqual([(s["name"], s["file"]) for s in scene["sessions"]],
                         [(s, os.path.basename(f)) for f, s in parts])
        self.assertEqual([s["targets"] for s in scene["sessions"]], [len(t) for t in own.values()])
        expected = []
        for (file, session), targets in own.items():
            for t in targets:
                label = f"{t['name']} ({session})" if counts[t["name"]] > 1 else t["name"]
                expected.append((label, session, file, t))
        self.assertEqual(len(scene["targets"]), len(expected))
        for got, (label, session, file, t) in zip(scene["targets"], expected):
            self.assertEqual((got["name"], got["session"], got["file"]), (label, session, file))
            self.assertEqual(got["calibrated"], t["calibrated"], label)
            self.assertAlmostEqual(got["lat"], t["lat"], delta=1e-10, msg=label)
            self.assertAlmostEqual(got["lon"], t["lon"], delta=1e-10, msg=label)
            self.assertAlmostEqual(got["h"], t["h"], delta=1e-6, msg=label)
            for key in ("ce90", "le90"):
                self.assertTrue(math.isclose(got[key], t[key], rel_tol=1e-9, abs_tol=1e-9), f"{label} {key}")

    def test_two_projects_give_the_union_of_their_targets(self):
        scene = self.snapshot_json(self.a, self.b, "--session", "morning", "--session", "ridge")
        self.assert_union(scene, [(self.a, "morning"), (self.b, "ridge")])
        names = [t["name"] for t in scene["targets"]]
        self.assertIn("T01 (morning)", names)
        self.assertIn("T01 (ridge)", names)
        self.assertNotIn("T01", names)
        self.assertEqual(scene["sessions"][0]["references"], 2)
        self.assertEqual(scene["sessions"][0]["tracks"], 1)
        self.assertEqual(scene["sessions"][1]["stations"], 1)

    def test_names_are_looked_up_in_every_project_in_the_order_of_the_files(self):
        # ridge is only in B, morning and evening only in A: A's come first, in the order given.
        scene = self.snapshot_json(self.b, self.a, "--session", "evening", "--session", "ridge", "--session", "morning")
        self.assert_union(scene, [(self.b, "ridge"), (self.a, "evening"), (self.a, "morning")])

    def test_two_sessions_of_one_project(self):
        scene = self.snapshot_json(self.a, "--session", "morning", "--session", "evening")
        self.assert_union(scene, [(self.a, "morning"), (self.a, "evening")])

    def test_each_project_shows_its_only_session_without_session(self):
        scene = self.snapshot_json(self.b, os.path.join(self.dir, "evening.csv"))
        self.assertEqual([(s["name"], s["file"]) for s in scene["sessions"]],
                         [("ridge", "B.gpkg"), ("evening", "evening.csv")])
        self.assertEqual([t["name"] for t in scene["targets"]], ["T01", "B1", "B2", "E1"])
        self.assertEqual(scene["targets"][3]["session"], "evening")

    def test_one_source_is_one_session(self):
        scene = self.snapshot_json(self.b)
        self.assertEqual([(s["name"], s["file"]) for s in scene["sessions"]], [("ridge", "B.gpkg")])
        self.assert_union(scene, [(self.b, "ridge")])

    def assert_failed(self, proc, code, *fragments):
        self.assertEqual(proc.returncode, code, proc.stderr)
        for f in fragments:
            self.assertIn(f, proc.stderr)
        self.assertFalse(os.path.exists(self.png("x.png")), "a failed snapshot wrote its picture")

    def test_errors_name_the_file_and_write_nothing(self):
        x = self.png("x.png")
        missing = os.path.join(self.dir, "missing.gpkg")
        self.assert_failed(run("snapshot", self.b, missing, "-o", x, check=False), 1, "missing.gpkg")
        # A session that no project holds: every project named with its sessions.
        self.assert_failed(run("snapshot", self.a, self.b, "--session", "ridge", "--session", "noon", "-o", x,
                               check=False), 1, "no session named 'noon'", "A.gpkg (its sessions: 'morning', 'evening')",
                           "B.gpkg (its sessions: 'ridge')")
        # A project that holds none of the names.
        self.assert_failed(run("snapshot", self.a, self.b, "--session", "morning", "-o", x, check=False), 1,
                           "B.gpkg: none of the sessions named by --session ('morning')", "'ridge'")
        # Without --session a project of two sessions is refused, naming them.
        proc = run("snapshot", self.a, self.b, "-o", x, check=False)
        self.assert_usage_error(proc, "A.gpkg", "'morning', 'evening'", "--session")
        self.assert_failed(proc, 2)
        proc = run("snapshot", self.b, self.b, "-o", x, check=False)
        self.assert_usage_error(proc, "B.gpkg: given twice")
        self.assert_failed(proc, 2)
        proc = run("snapshot", os.path.join(self.dir, "evening.csv"), os.path.join(self.dir, "ridge.csv"),
                   "--session", "ridge", "-o", x, check=False)
        self.assert_usage_error(proc, "--session")
        self.assert_failed(proc, 2)
        proc = run("view", self.b, missing, check=False)
        self.assert_failed(proc, 1, "missing.gpkg")


if __name__ == "__main__":
    unittest.main()
