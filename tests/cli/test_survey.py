"""tnav survey driven through a pipe (commands in, answers out), and what it leaves in the file.

The shell runs with --no-window; every answer is checked against the stored result (tnav targets,
tnav measure, ogrinfo, validate_gpkg). A SIGKILL after N shots leaves exactly those N. --input
replays resources/sample-survey.nmea as a live stream. Progress bars never reach a pipe."""

import json
import os
import signal
import sqlite3
import subprocess
import unittest

from projectdata import HAVE_GDAL, ProjectCase, gdal
from tnavcli import TNAV, run, run_json

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE_LOG = os.path.join(HERE, "..", "..", "resources", "sample-survey.nmea")
GGA_ONLY_LOG = os.path.join(HERE, "..", "data", "nmea", "gga_only_without_date.nmea")
OBSERVER = "45,126,200"


def survey(gpkg, commands, *args, timeout=120):
    """Runs tnav survey --no-window with `commands` (lines) on stdin; returns the CompletedProcess."""
    env = dict(os.environ, TNAV_HISTORY=os.devnull)
    env.pop("DISPLAY", None)
    return subprocess.run([TNAV, "survey", gpkg, "--no-window", *map(str, args)], input="\n".join(commands) + "\n",
                          capture_output=True, text=True, timeout=timeout, env=env)


def json_lines(stdout):
    return [json.loads(line) for line in stdout.splitlines() if line.startswith(("{", "["))]


class SurveyPipe(ProjectCase):
    def new(self, name="s.gpkg"):
        gpkg = self.path(name)
        run("new", gpkg)
        return gpkg

    def test_commands_in_answers_out_and_the_stored_result(self):
        gpkg = self.new()
        # A reference point 400 m away, sighted with a heading bias of +0.25 deg and a pitch bias of 0.1 deg.
        ref = run_json("locate", "--observer", OBSERVER, "--heading", "200", "--pitch", "2", "--range", "400")
        ref_pos = f"{ref['lat']!r},{ref['lon']!r},{ref['h']!r}"
        proc = survey(gpkg, [
            "# a comment, then a blank line",
            "",
            "help",
            f"observer {OBSERVER} 30 2",
            "observer",
            "shoot 1000",                 # T1, along the observer's attitude
            "shoot 120 -1.5 850 house",   # typed heading, pitch, range
            "shoot 250 0.5 600",          # T2
            "name well",                  # T2 -> well
            "rename house barn",
            "frobnicate 1 2",             # bad command: a message, the shell goes on
            "shoot 10 2",                 # bad arguments
            "shoot 10 2 -5",              # bad range
            "measure T1 nobody",          # unknown target
            "measure T1 barn --json",
            f"reference REF1 {ref_pos} 0.02",
            "sight REF1 200.25 2.1 400",
            "calibrate exact --json",
            "uncertainty barn",
            "shoot 45 1 300 oops",
            "undo",                       # removes oops
            "list --json",
            "status",
            f"export geojson {self.path('t.geojson')}",
            "quit",
            "shoot 1 1 1 after-quit",     # never read
        ])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        out, err = proc.stdout, proc.stderr
        self.assertIn("commands (angles in degrees", out)
        for command in ("observer", "reference", "sight", "shoot", "shoot next", "name", "rename", "measure", "list",
                        "undo", "uncertainty", "calibrate", "snapshot", "export", "status", "help", "quit"):
            self.assertRegex(out, rf"\n  {command}\b", f"help lists {command}")
        self.assertIn("shot T1 stored", out)
        self.assertIn("shot house stored", out)
        self.assertIn("shot T2 stored", out)
        self.assertIn("target T2 is now well", out)
        self.assertIn("target house is now barn", out)
        self.assertIn("error: 'frobnicate' is not a survey command", err)
        self.assertIn("error: 'shoot' takes a range, or a heading, a pitch and a range", err)
        self.assertIn("range", err.split("error:")[3])
        self.assertIn("no target named 'nobody'", err)
        self.assertEqual(err.count("error:"), 4, err)
        self.assertIn("removed the shot of oops", out)
        self.assertIn("CE90", out)
        self.assertIn("window: none", out)
        self.assertNotIn("after-quit", out)

        measure, calibration, listed = json_lines(out)
        # The same numbers as tnav measure (before the calibration changed the targets).
        self.assertEqual(measure["from"], "T1")
        self.assertEqual(measure["to"], "barn")
        self.assertAlmostEqual(calibration["heading_bias_deg"], 0.25, places=6)
        self.assertAlmostEqual(calibration["pitch_bias_deg"], 0.1, places=6)
        self.assertEqual(calibration["method"], "exact")

        stored = run_json("targets", gpkg, "--session", "survey")
        self.assertEqual([t["name"] for t in stored], ["T1", "barn", "well"])
        self.assertTrue(all(t["calibrated"] for t in stored))
        self.assertEqual(listed, stored)
        raw = run_json("targets", gpkg, "--session", "survey", "--raw")
        t1 = run_json("locate", "--observer", OBSERVER, "--heading", "30", "--pitch", "2", "--range", "1000")
        self.assertAlmostEqual(raw[0]["lat"], t1["lat"], places=10)
        self.assertAlmostEqual(raw[0]["lon"], t1["lon"], places=10)
        self.assertAlmostEqual(raw[0]["h"], t1["h"], places=6)
        # Raw measure from the shell (taken before calibrating) equals tnav locate + tnav inverse.
        barn = run_json("locate", "--observer", OBSERVER, "--heading", "120", "--pitch", "-1.5", "--range", "850")
        inv = run_json("inverse", "--from", f"{t1['lat']!r},{t1['lon']!r},{t1['h']!r}",
                       "--to", f"{barn['lat']!r},{barn['lon']!r},{barn['h']!r}")
        for key in ("slant_range", "horizontal_range", "height_difference", "azimuth", "elevation"):
            self.assertAlmostEqual(measure[key], inv[key], places=6, msg=key)
        # ... and the shell's measure of the calibrated targets equals tnav measure's, to the digit.
        proc = survey(gpkg, ["measure T1 barn --json"])
        self.assertEqual(json_lines(proc.stdout)[0], run_json("measure", gpkg, "T1", "barn", "--session", "survey"))

        with open(self.path("t.geojson"), encoding="utf-8") as f:
            self.assertEqual(len(json.load(f)["features"]), 3)
        db = sqlite3.connect(gpkg)
        try:
            self.assertEqual(db.execute("PRAGMA integrity_check").fetchone()[0], "ok")
            self.assertEqual(db.execute("SELECT count(*) FROM observations").fetchone()[0], 4)
            self.assertEqual(db.execute("SELECT count(*) FROM observer_positions").fetchone()[0], 4)
        finally:
            db.close()
        if HAVE_GDAL:
            info = gdal("ogrinfo", "-so", "-al", gpkg).stdout
            self.assertRegex(info, r"Layer name: targets[\s\S]*?Feature Count: 3")
            self.assertRegex(info, r"Layer name: reference_points[\s\S]*?Feature Count: 1")
            self.validate(gpkg)

    def test_sigkill_after_n_shots_keeps_exactly_n(self):
        gpkg = self.new()
        env = dict(os.environ, TNAV_HISTORY=os.devnull)
        env.pop("DISPLAY", None)
        child = subprocess.Popen([TNAV, "survey", gpkg, "--no-window", "--session", "k"], stdin=subprocess.PIPE,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, bufsize=1)
        try:
            child.stdin.write(f"observer {OBSERVER} 0 1\n")
            child.stdin.flush()
            self.assertIn("observer at", child.stdout.readline())
            n = 7
            for i in range(n):
                child.stdin.write(f"shoot {i * 40} 1 {200 + i} K{i}\n")
                child.stdin.flush()
                answer = child.stdout.readline()
                self.assertIn(f"shot K{i} stored", answer)
            # One more in flight: written, not answered, then the kill.
            child.stdin.write("shoot 300 1 999 inflight\n")
            child.stdin.flush()
            child.send_signal(signal.SIGKILL)
            child.wait(timeout=30)
        finally:
            if child.poll() is None:
                child.kill()
            child.stdin.close()
            child.stdout.close()
            child.stderr.close()
        names = [t["name"] for t in run_json("targets", gpkg, "--session", "k")]
        self.assertIn(names, ([f"K{i}" for i in range(n)], [f"K{i}" for i in range(n)] + ["inflight"]))
        db = sqlite3.connect(gpkg)
        try:
            self.assertEqual(db.execute("PRAGMA integrity_check").fetchone()[0], "ok")
            self.assertEqual(db.execute("PRAGMA foreign_key_check").fetchall(), [])
            self.assertEqual(db.execute("SELECT count(*) FROM observations").fetchone()[0], len(names))
        finally:
            db.close()
        self.validate(gpkg)

    def test_input_stream_shots_flow_in(self):
        gpkg = self.new()
        proc = survey(gpkg, ["stream wait", "status", "list --json", "quit"], "--input", SAMPLE_LOG,
                      "--session", "live")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("stream: ", proc.stdout)
        self.assertIn("ended", proc.stdout)
        self.assertIn("stream: warning:", proc.stderr)  # the sample's corrupt lines, reported, not fatal
        listed = json_lines(proc.stdout)[0]
        # The same targets as a batch import of the same log.
        other = self.path("batch.gpkg")
        run("new", other)
        run("import", other, SAMPLE_LOG, "--session", "live")
        batch = run_json("targets", other, "--session", "live")
        stored = run_json("targets", gpkg, "--session", "live")
        self.assertEqual(listed, stored)
        self.assertEqual(len(stored), len(batch))
        self.assertGreater(len(stored), 5)
        self.assertGreater(len(run_json("targets", gpkg, "--session", "live", "--shots")), 10)
        for a, b in zip(stored, batch):
            self.assertEqual(a["name"], b["name"])
            self.assertAlmostEqual(a["lat"], b["lat"], places=10)
            self.assertAlmostEqual(a["lon"], b["lon"], places=10)
            self.assertAlmostEqual(a["h"], b["h"], places=6)
        self.assertEqual(run_json("sessions", gpkg)[0]["observations"], run_json("sessions", other)[0]["observations"])
        self.validate(gpkg)

    def test_shoot_next_names_the_next_stream_shot(self):
        gpkg = self.new()
        fifo = self.path("stream.fifo")
        os.mkfifo(fifo)
        env = dict(os.environ, TNAV_HISTORY=os.devnull)
        env.pop("DISPLAY", None)
        child = subprocess.Popen([TNAV, "survey", gpkg, "--no-window", "--input", fifo, "--session", "f"],
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 env=env, bufsize=1)
        try:
            child.stdin.write("shoot next chimney\n")
            child.stdin.flush()
            self.assertIn("the next shot from the stream will be target chimney", child.stdout.readline())
            with open(fifo, "w", encoding="ascii") as writer, open(SAMPLE_LOG, encoding="ascii") as log:
                writer.write(log.read())
            out, err = child.communicate("stream wait\nlist --json\nquit\n", timeout=120)
        finally:
            if child.poll() is None:
                child.kill()
        self.assertEqual(child.returncode, 0, err)
        names = [t["name"] for t in json_lines(out)[0]]
        self.assertEqual(names[0], "chimney")

    def test_date_command_lets_a_gga_only_log_give_shots(self):
        # A log without RMC: without a date every shot is refused; `date` typed before the stream
        # comes (through a FIFO) dates it, and `status` then shows the stream's health.
        gpkg = self.new()
        fifo = self.path("gga.fifo")
        os.mkfifo(fifo)
        env = dict(os.environ, TNAV_HISTORY=os.devnull)
        env.pop("DISPLAY", None)
        child = subprocess.Popen([TNAV, "survey", gpkg, "--no-window", "--input", fifo, "--session", "d"],
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 env=env, bufsize=1)
        try:
            child.stdin.write("date 2026-12-14\n")
            child.stdin.flush()
            self.assertIn("stream date: 2026-12-14", child.stdout.readline())
            with open(fifo, "w", encoding="ascii") as writer, open(GGA_ONLY_LOG, encoding="ascii") as log:
                writer.write(log.read())
            out, err = child.communicate("stream wait\nstatus\nlist --json\nquit\n", timeout=120)
        finally:
            if child.poll() is None:
                child.kill()
        self.assertEqual(child.returncode, 0, err)
        self.assertNotIn("no date yet", err)
        listed = json_lines(out)[0]
        self.assertEqual([t["name"] for t in listed], ["T1", "T2", "T3"])
        self.assertEqual(run_json("targets", gpkg, "--session", "d", "--shots")[0]["time"], "2026-12-14T10:00:00.000Z")
        self.assertIn("  date: 2026-12-14 (given)", out)
        self.assertIn("  shots: 0 waiting, 3 stored", out)

        # The same log without a date: every shot refused, saying how to give one; --date does it too.
        proc = survey(gpkg, ["stream wait", "status"], "--input", GGA_ONLY_LOG, "--session", "undated")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(proc.stderr.count("no date yet"), 3, proc.stderr)
        self.assertIn("with the survey shell's 'date YYYY-MM-DD' command", proc.stderr)
        self.assertIn("  date: none yet (for a log without RMC: 'date YYYY-MM-DD')", proc.stdout)
        self.assertIn("  shots: 0 waiting, 0 stored", proc.stdout)
        self.assertIn("3 rejected shots", proc.stdout)
        proc = survey(gpkg, ["stream wait", "list --json"], "--input", GGA_ONLY_LOG, "--session", "opt",
                      "--date", "2026-12-14")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(len(json_lines(proc.stdout)[0]), 3)

    def test_status_shows_the_streams_health(self):
        gpkg = self.new()
        proc = survey(gpkg, ["stream wait", "status"], "--input", GGA_ONLY_LOG, "--date", "2026-12-14")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        out = proc.stdout
        # The log's last GGA: quality 4 (RTK fixed), 14 satellites, HDOP 0.8.
        self.assertIn("  fix: quality 4 (RTK fixed), 14 satellites, HDOP 0.8\n", out)
        self.assertRegex(out, r"  last fix: \d+\.\d s ago \(0\.00 s behind the stream clock\)\n"
                              r"  last attitude: \d+\.\d s ago \(0\.00 s behind the stream clock\)\n")
        self.assertIn("  shots: 0 waiting, 3 stored\n", out)
        self.assertIn("  lines: 9 read, 0 sentences not used\n"
                      "  bad: 0 checksum, 0 malformed, 0 rejected shots, 0 with noise\n", out)
        # The sample log: its corrupt lines counted, its last fix and the shots stored.
        proc = survey(gpkg, ["stream wait", "status"], "--input", SAMPLE_LOG, "--session", "sample")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        sessions = {s["name"]: s for s in run_json("sessions", gpkg)}
        stored = sessions["sample"]["observations"]  # its shots and its reference sighting
        self.assertGreater(stored, 10)
        self.assertIn(f"  shots: 0 waiting, {stored} stored\n", proc.stdout)
        self.assertRegex(proc.stdout, r"  fix: quality \d \([A-Za-z ]+\), \d+ satellites, HDOP \d+\.\d\n")
        self.assertRegex(proc.stdout, r"bad: [1-9]\d* checksum")
        self.assertIn("  date: from RMC\n", proc.stdout)
        # Before any line has come: nothing yet.
        fifo = self.path("silent.fifo")
        os.mkfifo(fifo)
        proc = survey(gpkg, ["status"], "--input", fifo, "--session", "silent")
        self.assertIn("  fix: no GGA yet\n", proc.stdout)
        self.assertIn("  last fix: none yet\n  last attitude: none yet\n", proc.stdout)

    def test_date_refusals(self):
        gpkg = self.new()
        proc = survey(gpkg, ["date 2026-12-14"])
        self.assertIn("error: there is no stream to date", proc.stderr)
        proc = survey(gpkg, ["date 14/12/2026", "date", "stream wait", "date 2026-12-14"], "--input", GGA_ONLY_LOG)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("error: date: '14/12/2026' is not a date (expected YYYY-MM-DD", proc.stderr)
        self.assertIn("error: date: DATE is required", proc.stderr)
        self.assertIn("error: the stream has ended", proc.stderr)
        proc = subprocess.run([TNAV, "survey", gpkg, "--no-window", "--date", "2026-12-14"], input="",
                              capture_output=True, text=True, timeout=60)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("--date: there is no stream to date", proc.stderr)
        proc = subprocess.run([TNAV, "survey", gpkg, "--no-window", "--input", GGA_ONLY_LOG, "--date", "2026-13-01"],
                              input="", capture_output=True, text=True, timeout=60)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("--date: '2026-13-01' is not a date", proc.stderr)

    def test_refusals(self):
        gpkg = self.new()
        proc = subprocess.run([TNAV, "survey", gpkg, "--no-window", "--input", "-"], input="", capture_output=True,
                              text=True, timeout=60)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("standard input is the shell's", proc.stderr)
        proc = subprocess.run([TNAV, "survey", self.path("missing.gpkg"), "--no-window"], input="",
                              capture_output=True, text=True, timeout=60)
        self.assertEqual(proc.returncode, 1)
        proc = survey(gpkg, ["shoot 100", "undo", "calibrate", "stream", "shoot next x", "uncertainty"])
        self.assertEqual(proc.returncode, 0)
        self.assertIn("no observer yet", proc.stderr)
        self.assertIn("nothing to undo", proc.stderr)
        self.assertIn("no sightings yet", proc.stderr)
        self.assertIn("there is no stream", proc.stderr)
        self.assertEqual(proc.stderr.count("error:"), 6, proc.stderr)
        self.assertEqual(run_json("sessions", gpkg), [])

    def test_the_session_frame_is_at_the_first_observer_position(self):
        # A reference point typed before the first shot does not move the frame (docs/user-guide.md,
        # "The survey shell"): the target is at the ENU that locate gives from the observer.
        gpkg = self.new()
        proc = survey(gpkg, [f"observer {OBSERVER} 30 2", "reference R1 45.001,126.001,210", "shoot 1000 mast",
                             "list --json"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(proc.stderr, "")
        located = run_json("locate", "--observer", OBSERVER, "--heading", "30", "--pitch", "2", "--range", "1000")
        for expected, want in zip(located["enu"], (499.695414, 865.497845, 34.899497)):
            self.assertAlmostEqual(expected, want, delta=1e-6)
        listed = json_lines(proc.stdout)[0]
        stored = run_json("targets", gpkg)
        for mast in (listed[0], stored[0]):
            self.assertEqual(mast["name"], "mast")
            for got, want in zip(mast["enu"], located["enu"]):
                self.assertAlmostEqual(got, want, delta=1e-3)
        self.assertIn("ENU 499.695414 865.497845 34.899497 m", proc.stdout)

    def reference_survey(self, gpkg):
        """Three reference points sighted with a heading bias of +0.2 deg, from one observer."""
        lines = [f"observer {OBSERVER} 0 0"]
        for i, (heading, pitch, distance) in enumerate(((10, 1, 400), (130, -1, 700), (250, 2, 1100))):
            ref = run_json("locate", "--observer", OBSERVER, "--heading", str(heading), "--pitch", str(pitch),
                           "--range", str(distance))
            lines += [f"reference R{i} {ref['lat']!r},{ref['lon']!r},{ref['h']!r} 0.02",
                      f"sight R{i} {heading + 0.2} {pitch} {distance}"]
        proc = survey(gpkg, lines + ["shoot 45 1 500 mast"])
        self.assertEqual(proc.returncode, 0, proc.stderr)

    def test_calibrate_takes_the_subcommands_options(self):
        # The shell's "does not fit" advice asks for sensor options: its calibrate takes them, and
        # gives what tnav calibrate gives with the same options on the same file.
        gpkg = self.new()
        self.reference_survey(gpkg)
        other = self.path("copy.gpkg")
        with open(gpkg, "rb") as src, open(other, "wb") as dst:
            dst.write(src.read())
        options = ["--sigma-heading", "0.01", "--estimate", "scale,offset"]
        proc = survey(gpkg, ["calibrate full " + " ".join(options) + " --json"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertEqual(proc.stderr, "")
        from_shell = json_lines(proc.stdout)[0]
        from_subcommand = run_json("calibrate", other, "--method", "full", *options)
        self.assertEqual(from_shell, from_subcommand)
        self.assertAlmostEqual(from_shell["heading_bias_deg"], 0.2, places=6)
        # The method as an option works in the shell too; given twice, it is refused.
        proc = survey(gpkg, ["calibrate --method exact --json", "calibrate exact --method full"])
        self.assertEqual(json_lines(proc.stdout)[0]["method"], "exact")
        self.assertIn("error: --method is given twice", proc.stderr)
        self.assertEqual(proc.stderr.count("error:"), 1, proc.stderr)

    def test_export_writes_the_tracks_as_tnav_export_does(self):
        gpkg = self.new()
        shots = [f"shoot {20 + 2 * i} 1 {600 + 15 * i} truck" for i in range(5)]
        ours, theirs = self.path("shell.geojson"), self.path("export.geojson")
        proc = survey(gpkg, [f"observer {OBSERVER} 0 1", "shoot 300 1 400 mast", *shots, f"export geojson {ours}"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("wrote 2 targets and 1 track to", proc.stdout)
        run("export", gpkg, "--format", "geojson", "-o", theirs)
        with open(ours, encoding="utf-8") as a, open(theirs, encoding="utf-8") as b:
            shell_features, export_features = json.load(a)["features"], json.load(b)["features"]
        self.assertEqual(shell_features, export_features)
        self.assertEqual(len(shell_features), 3)  # mast, the truck at its latest fix, its track
        # The subcommand's options work in the shell too.
        csv = self.path("t.csv")
        proc = survey(gpkg, [f"export --format csv -o {csv}", f"export csv {csv} -o {csv}"])
        self.assertTrue(os.path.exists(csv))
        self.assertIn("error: --output is given twice", proc.stderr)

    def test_a_shot_reads_back_only_its_own_target(self):
        # Each shot's answer comes from its own row: numbered names continue after the names the
        # session already has, read once, and an undone number is not given again.
        gpkg = self.new()
        proc = survey(gpkg, [f"observer {OBSERVER} 0 1", "shoot 100 T1", "shoot 110 T3", "shoot 120", "shoot 130",
                             "undo", "shoot 140", "rename T2 T9", "shoot 150"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        for name in ("T1", "T3", "T2", "T4", "T5", "T6"):
            self.assertIn(f"shot {name} stored", proc.stdout)
        self.assertEqual([t["name"] for t in run_json("targets", gpkg)], ["T1", "T3", "T9", "T5", "T6"])
        # A new run reads the session's names: T2 is still a raw observation's name, T4 is free.
        proc = survey(gpkg, [f"observer {OBSERVER} 0 1", "shoot 160"])
        self.assertIn("shot T4 stored", proc.stdout)

    def test_delete_and_restore_a_shot_of_an_earlier_run(self):
        # A first run shoots; a later run deletes one of its shots and restores it. The figures
        # follow in every command, and come back exactly.
        gpkg = self.new()
        ref = run_json("locate", "--observer", OBSERVER, "--heading", "200", "--pitch", "2", "--range", "400")
        proc = survey(gpkg, [f"observer {OBSERVER} 30 2", 'shoot 1000 "water tower"', 'shoot 30.02 2 1000.5 "water tower"',
                             "shoot 120 -1 850 mast", f"reference REF1 {ref['lat']!r},{ref['lon']!r},{ref['h']!r}",
                             "sight REF1 200 2 400"])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        before = run_json("targets", gpkg)
        self.assertEqual([(t["name"], t["shots"]) for t in before], [("water tower", 2), ("mast", 1)])
        shots = run_json("targets", gpkg, "--shots")
        first = shots[0]["observation_id"]
        proc = survey(gpkg, [
            'delete "water tower"',                              # two shots: which one?
            f'delete --observation {first} --note "beam on the fence"',
            f"delete --observation {first}",                     # already deleted
            "list --json",
            'measure "water tower" mast --json',
            "list --shots --json",
            "delete mast",
            "list --json",
            "delete REF1",
            "calibrate exact",                                   # no reference sighting left
            "restore REF1",
            "restore mast",
            'restore "water tower"',
            "list --json",
        ])
        self.assertEqual(proc.returncode, 0, proc.stderr)
        err = proc.stderr.splitlines()
        self.assertEqual(len(err), 3, proc.stderr)
        self.assertIn(f"'water tower' has 2 shots or sightings (observations {first}, {first + 1}", err[0])
        self.assertIn(f"observation {first}) is already deleted", err[1])
        self.assertIn("no sightings of a reference point", err[2])
        out = proc.stdout
        self.assertIn(f"deleted the shot of water tower (observation {first}, ", out)
        self.assertIn(f"'restore --observation {first}' brings it back", out)
        self.assertIn("deleted the shot of mast", out)
        self.assertIn("deleted the sighting of REF1", out)
        self.assertIn("restored the sighting of REF1", out)
        self.assertIn("restored the shot of mast", out)
        self.assertIn(f"restored the shot of water tower (observation {first}, ", out)
        one_left, measured, listed_shots, no_mast, restored = json_lines(out)
        self.assertEqual([(t["name"], t["shots"]) for t in one_left], [("water tower", 1), ("mast", 1)])
        # The shell's figures are the subcommands' (the one shot left is the target).
        self.assertEqual(one_left[0]["lat"], shots[1]["lat"])
        self.assertEqual([s["flag"] for s in listed_shots], ["deleted", "used", "used"])
        self.assertEqual([t["name"] for t in no_mast], ["water tower"])
        self.assertEqual(restored, before)
        self.assertEqual(run_json("targets", gpkg), before)
        # What the shell measured with one shot deleted, tnav measure gives with it deleted too.
        run("delete", gpkg, "--observation", str(first))
        self.assertEqual(run_json("measure", gpkg, "water tower", "mast"), measured)
        run("restore", gpkg, "water tower")
        self.assertEqual(run_json("targets", gpkg), before)


class NoProgressInPipes(ProjectCase):
    def test_no_progress_output_when_stderr_is_not_a_terminal(self):
        # Long enough (over a second) that a terminal would show a bar.
        proc = run("simulate", "paper", "--out", self.path("sim"), "--trials", "30000")
        self.assertNotIn("\r", proc.stderr)
        self.assertNotIn("\x1b", proc.stderr)
        self.assertEqual(proc.stderr, "")
        gpkg = self.path("p.gpkg")
        run("new", gpkg)
        proc = run("import", gpkg, SAMPLE_LOG, "--session", "s")
        self.assertNotIn("\r", proc.stderr)
        self.assertNotIn("\x1b", proc.stderr)
        self.assertNotIn("import:", proc.stderr)

    @unittest.skipUnless(os.path.exists("/usr/bin/script"), "needs script(1) for a pseudo-terminal")
    def test_progress_shows_on_a_terminal(self):
        # The same work on a pseudo-terminal (script -c) does draw the line, and erases it.
        out = self.path("sim")
        proc = subprocess.run(["/usr/bin/script", "-q", "-e", "-c",
                               f"{TNAV} simulate paper --out {out} --trials 30000 >/dev/null", os.devnull],
                              capture_output=True, timeout=300, env=dict(os.environ, TERM="xterm"))
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertTrue(b"\r\x1b[Ksimulate paper: 30000 Monte Carlo trials" in proc.stdout, proc.stdout[:300])
        self.assertTrue(proc.stdout.rstrip(b"\r\n").endswith(b"\r\x1b[K"), "the line is erased at the end")


if __name__ == "__main__":
    unittest.main()
