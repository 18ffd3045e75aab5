"""Crash safety and concurrency of the project file.

Crash: a child `tnav import` is killed with SIGKILL at random moments (at least 20 times); every
time the file passes PRAGMA integrity_check, opens in tnav, and holds either all of that import or
none of it. The default size keeps CI fast; TNAV_CRASH_N=1000000 runs the issue's full-size
variant (minutes). Concurrency: `tnav targets` run while an import is in progress reads a
consistent state and does not fail."""

import json
import os
import random
import signal
import sqlite3
import subprocess
import time
import unittest

from projectdata import DEMO_OBS, OBS_HEADER, PYTHON, ProjectCase, observation_rows, write_csv
from tnavcli import TNAV, run, run_json

N = int(os.environ.get("TNAV_CRASH_N", "3000"))
KILLS = int(os.environ.get("TNAV_CRASH_KILLS", "20"))


class Crash(ProjectCase):
    def test_sigkill_leaves_all_or_nothing(self):
        gpkg = self.demo()
        base = len(DEMO_OBS)
        big = self.path("big.csv")
        write_csv(big, OBS_HEADER, observation_rows(N, seed=11, prefix="K"))
        # How long one import takes here, so the kills spread over the whole of it.
        probe = self.path("probe.gpkg")
        run("new", probe)
        start = time.monotonic()
        run("import", probe, big, "--session", "probe")
        duration = time.monotonic() - start

        outcomes = {"none": 0, "all": 0}
        rng = random.Random(2026)
        expected = base
        for i in range(KILLS):
            child = subprocess.Popen([TNAV, "import", gpkg, big, "--session", f"crash{i}"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(rng.uniform(0.0, 1.1 * duration))
            child.send_signal(signal.SIGKILL)
            child.wait()
            # tnav opens it first (a hot journal is rolled back by the next connection).
            sessions = run_json("sessions", gpkg)
            db = sqlite3.connect(gpkg)
            try:
                self.assertEqual(db.execute("PRAGMA integrity_check").fetchone()[0], "ok", f"kill {i}")
                self.assertEqual(db.execute("PRAGMA foreign_key_check").fetchall(), [], f"kill {i}")
                count = db.execute("SELECT count(*) FROM observations").fetchone()[0]
            finally:
                db.close()
            crashed = [s for s in sessions if s["name"] == f"crash{i}"]
            if crashed:
                self.assertEqual(crashed[0]["observations"], N, f"kill {i}: a partial import")
                self.assertEqual(crashed[0]["targets"], N)
                expected += N
                outcomes["all"] += 1
            else:
                outcomes["none"] += 1
            self.assertEqual(count, expected, f"kill {i}")
        self.assertEqual(sum(outcomes.values()), KILLS)
        print(f"\n{KILLS} kills during an import of {N} observations ({duration:.2f} s): "
              f"{outcomes['none']} left none, {outcomes['all']} left all", flush=True)
        self.assertFalse(os.path.exists(gpkg + "-wal"))
        self.validate(gpkg)


class HotJournal(ProjectCase):
    def test_readers_recover_a_crashed_write(self):
        gpkg = self.demo()
        # A writer that spilled changes into the file and died before committing leaves a hot
        # journal; the next reader (read-only) must still read, and see the old state.
        script = (
            "import os, sqlite3\n"
            f"db = sqlite3.connect({gpkg!r}, isolation_level=None)\n"
            "db.execute('PRAGMA cache_size = 10')\n"
            "db.execute('BEGIN IMMEDIATE')\n"
            "db.execute('CREATE TABLE junk (x)')\n"
            "for i in range(20000):\n"
            "    db.execute('INSERT INTO junk VALUES (randomblob(200))')\n"
            "db.execute(\"UPDATE sessions SET name = 'half-written'\")\n"
            "os._exit(0)\n")
        subprocess.run([PYTHON, "-c", script], check=True, timeout=120)
        self.assertGreater(os.path.getsize(gpkg + "-journal"), 0)
        self.assertEqual([t["name"] for t in self.targets_json(gpkg)], ["T1", "T2", "T3"])
        self.assertEqual(run_json("sessions", gpkg)[0]["targets"], 3)
        self.assertEqual(run_json("sessions", gpkg)[0]["name"], "demo")
        db = sqlite3.connect(gpkg)
        try:
            self.assertEqual(db.execute("PRAGMA integrity_check").fetchone()[0], "ok")
            self.assertEqual(db.execute("SELECT count(*) FROM sqlite_master WHERE name = 'junk'").fetchone()[0], 0)
        finally:
            db.close()
        self.validate(gpkg)


class Concurrency(ProjectCase):
    def test_targets_during_an_import(self):
        gpkg = self.demo()
        big = self.path("big.csv")
        write_csv(big, OBS_HEADER, observation_rows(N, seed=12, prefix="C"))
        writer = subprocess.Popen([TNAV, "import", gpkg, big, "--session", "demo"], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.PIPE, text=True)
        seen = set()
        reads = 0
        while True:
            done = writer.poll() is not None
            proc = subprocess.run([TNAV, "targets", gpkg, "--session", "demo", "--json"], capture_output=True,
                                  text=True, timeout=120)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            count = len(json.loads(proc.stdout))
            self.assertIn(count, (3, 3 + N), "a reader saw part of an import")
            seen.add(count)
            reads += 1
            if done:
                break
        errors = writer.stderr.read()
        writer.stderr.close()
        self.assertEqual(writer.wait(), 0, errors)
        self.assertIn(3 + N, seen)
        self.assertGreaterEqual(reads, 2)


if __name__ == "__main__":
    unittest.main()
