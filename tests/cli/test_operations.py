"""The operations both front-ends share, through the subcommands: tnav rename and tnav delete /
tnav restore (each one operation that every later query, track and export sees) and writing an output file safely (never over the
project or an input, nor over what is not a regular file; nothing half-written left behind)."""

import csv
import glob
import json
import os
import subprocess
import unittest

from projectdata import ProjectCase
from tnavcli import TNAV, run, run_json

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE_LOG = os.path.join(HERE, "..", "..", "resources", "sample-survey.nmea")


class Rename(ProjectCase):
    def test_a_renamed_moving_target_keeps_its_track_everywhere(self):
        gpkg = self.path("p.gpkg")
        run("new", gpkg)
        run("import", gpkg, SAMPLE_LOG, "--session", "s")
        before = run_json("targets", gpkg, "--track", "truck")
        proc = run("rename", gpkg, "truck", "lorry")
        self.assertIn("target truck is now lorry", proc.stdout)
        after = run_json("targets", gpkg, "--track", "lorry")
        self.assertEqual(after["smoothed"], before["smoothed"])
        self.assertNotIn("truck", [t["name"] for t in run_json("targets", gpkg)])
        out = self.path("t.csv")
        run("export", gpkg, "--format", "csv", "--shots", "-o", out)
        with open(out, encoding="utf-8", newline="") as f:
            rows = [r for r in csv.DictReader(f) if r["name"] == "lorry"]
        self.assertEqual(len(rows), before["shots"])
        self.assertEqual({r["track"] for r in rows}, {"lorry"})
        # Unknown names and taken names are usage errors; nothing changes.
        proc = run("rename", gpkg, "truck", "van", check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("tnav: error: no target named 'truck' in session 's'", proc.stderr)
        other = next(t["name"] for t in run_json("targets", gpkg) if t["name"] != "lorry")
        proc = run("rename", gpkg, "lorry", other, check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn(f"already has a target named '{other}'", proc.stderr)


class DeleteAndRestore(ProjectCase):
    def test_a_deleted_shot_is_left_out_everywhere_and_a_restore_brings_it_back(self):
        gpkg = self.demo()
        before = run_json("targets", gpkg)
        measured = run_json("measure", gpkg, "T1", "T3")
        proc = run("delete", gpkg, "T2", "--note", "beam on the fence")
        self.assertRegex(proc.stdout, r"^deleted the shot of T2 \(observation (\d+), 2026-12-14T10:00:05")
        t2 = next(s for s in run_json("targets", gpkg, "--shots") if s["name"] == "T2")
        self.assertEqual(t2["flag"], "deleted")
        self.assertIsNone(t2["residual_m"])
        self.assertIn("deleted", run("targets", gpkg, "--shots").stdout)
        self.assertEqual([t["name"] for t in run_json("targets", gpkg)], ["T1", "T3"])
        proc = run("measure", gpkg, "T1", "T2", check=False)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("T2", proc.stderr)
        for shots in ((), ("--shots",)):
            out = self.path("t.geojson")
            run("export", gpkg, "--format", "geojson", *shots, "-o", out)
            with open(out, encoding="utf-8") as f:
                names = [feature["properties"]["name"] for feature in json.load(f)["features"]]
            self.assertEqual(sorted(names), ["T1", "T3"])
            out = self.path("t.csv")
            run("export", gpkg, "--format", "csv", *shots, "-o", out)
            with open(out, encoding="utf-8", newline="") as f:
                self.assertEqual(sorted(r["name"] for r in csv.DictReader(f)), ["T1", "T3"])
        # Twice, neither a name nor an id, an unknown one, an id of no sighting: usage errors.
        for args, words in ((["T2"], "deleted already"), ([], "NAME or --observation ID"),
                            (["nobody"], "no target or reference point named 'nobody'"),
                            (["--observation", "999"], "observation 999 is not a shot or sighting")):
            proc = run("delete", gpkg, *args, check=False)
            self.assertEqual(proc.returncode, 2, proc.stderr)
            self.assertTrue(proc.stderr.startswith("tnav: error: "), proc.stderr)
            self.assertIn(words, proc.stderr)
        proc = run("restore", gpkg, "--observation", str(t2["observation_id"]))
        self.assertIn("restored the shot of T2", proc.stdout)
        self.assertEqual(run_json("targets", gpkg), before)
        self.assertEqual(run_json("measure", gpkg, "T1", "T3"), measured)
        proc = run("restore", gpkg, "T2", check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("nothing to restore", proc.stderr)

    def test_a_deleted_reference_sighting_is_left_out_of_calibrate(self):
        gpkg = self.demo()
        self.assertIn("deleted the sighting of R1", run("delete", gpkg, "R1").stdout)
        proc = run("calibrate", gpkg, "--method", "exact", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("no sightings of a reference point", proc.stderr)
        run("restore", gpkg, "R1")
        self.assertEqual(run_json("calibrate", gpkg, "--method", "exact")["method"], "exact")

    def test_help(self):
        for command in ("delete", "restore"):
            proc = run(command, "--help")
            for option in ("NAME", "--observation", "--note", "--session"):
                self.assertIn(option, proc.stdout)


class SafeOutput(ProjectCase):
    def setUp(self):
        super().setUp()
        self.gpkg = self.demo()
        with open(self.gpkg, "rb") as f:
            self.original = f.read()

    def refused(self, args, what, code=1):
        proc = run(*args, check=False)
        self.assertEqual(proc.returncode, code, proc.stderr)
        self.assertTrue(proc.stderr.startswith("tnav: error: "), proc.stderr)
        self.assertIn(what, proc.stderr)
        self.assertEqual(proc.stderr.count("\n"), 1, proc.stderr)
        return proc

    def test_no_writer_writes_over_the_project_or_an_input(self):
        alias = self.path("alias.gpkg")
        os.symlink(self.gpkg, alias)
        for out in (self.gpkg, alias):
            self.refused(["export", self.gpkg, "--format", "geojson", "-o", out], "is the project file itself")
            self.refused(["snapshot", self.gpkg, "-o", out], "is the source file itself")
        log = self.path("log.nmea")
        with open(SAMPLE_LOG, "rb") as src, open(log, "wb") as dst:
            dst.write(src.read())
        self.refused(["nmea2csv", log, "-o", log, "-q"], "is the stream being read itself")
        with open(self.gpkg, "rb") as f:
            self.assertEqual(f.read(), self.original)
        with open(log, "rb") as f, open(SAMPLE_LOG, "rb") as g:
            self.assertEqual(f.read(), g.read())
        # The shell refuses the same, as its own error line, and goes on.
        env = dict(os.environ, TNAV_HISTORY=os.devnull)
        env.pop("DISPLAY", None)
        proc = subprocess.run([TNAV, "survey", self.gpkg, "--no-window"], capture_output=True, text=True, timeout=60,
                              env=env, input=f"export geojson {self.gpkg}\nsnapshot {alias}\nstatus\n")
        self.assertEqual(proc.returncode, 0)
        self.assertEqual(proc.stderr.count("is the project file itself"), 2, proc.stderr)
        self.assertIn("session: demo", proc.stdout)

    def test_what_is_not_a_regular_file_is_refused(self):
        fifo = self.path("fifo")
        os.mkfifo(fifo)
        for out, what in ((self.dir, "is a directory"), (fifo, "is a FIFO"), ("/dev/null", "is a character device")):
            self.refused(["export", self.gpkg, "--format", "csv", "-o", out], what)
        self.refused(["export", self.gpkg, "--format", "csv", "-o", self.path("no/such/out.csv")], "does not exist")

    def test_an_output_is_replaced_whole_and_nothing_is_left_beside_it(self):
        out = self.path("t.geojson")
        with open(out, "w", encoding="utf-8") as f:
            f.write("old")
        os.chmod(out, 0o640)
        run("export", self.gpkg, "--format", "geojson", "-o", out)
        with open(out, encoding="utf-8") as f:
            self.assertEqual(json.load(f)["type"], "FeatureCollection")
        self.assertEqual(os.stat(out).st_mode & 0o777, 0o640)
        run("nmea2csv", SAMPLE_LOG, "-o", self.path("obs.csv"), "-q")
        run("snapshot", self.gpkg, "-o", self.path("p.png"))
        self.assertEqual(glob.glob(self.path("*.tmp*")), [])


if __name__ == "__main__":
    unittest.main()
