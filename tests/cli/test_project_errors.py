"""Bad input to the project commands: each class of error gives one line `tnav: error: ...` naming
the file, line, column, value and what was expected, exits 1 (2 for usage errors), and imports
nothing."""

import os
import resource
import signal
import sqlite3
import stat
import subprocess
import unittest

from projectdata import DEMO_OBS, OBS_HEADER, ProjectCase, observation_rows, write_csv
from tnavcli import TNAV, run, run_json


class ImportErrors(ProjectCase):
    def setUp(self):
        super().setUp()
        self.gpkg = self.demo()
        self.before = self.counts()

    def counts(self):
        db = sqlite3.connect(self.gpkg)
        try:
            return tuple(db.execute(f"SELECT count(*) FROM {t}").fetchone()[0]
                         for t in ("observations", "targets", "reference_points", "observer_positions", "sessions"))
        finally:
            db.close()

    def assert_refused(self, proc, *fragments, code=1):
        self.assertEqual(proc.returncode, code, proc.stderr)
        lines = proc.stderr.splitlines()
        self.assertEqual(len(lines), 1, proc.stderr)
        self.assertTrue(lines[0].startswith("tnav: error: "), lines[0])
        for fragment in fragments:
            self.assertIn(fragment, lines[0])
        self.assertEqual(self.counts(), self.before, "nothing may be imported")

    def import_text(self, text, name="bad.csv", *args):
        path = self.path(name)
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        return run("import", self.gpkg, path, "--session", "demo", *args, check=False)

    def good_text(self, n=3, newline="\n"):
        rows = observation_rows(n, seed=7, prefix="N")
        return ",".join(OBS_HEADER) + newline + "".join(
            ",".join(r[c] for c in OBS_HEADER) + newline for r in rows)

    def test_missing_column(self):
        text = self.good_text().replace("range", "rng", 1)  # a renamed column is a missing one
        self.assert_refused(self.import_text(text), "bad.csv:1", "missing column 'range'")
        header = ",".join(c for c in OBS_HEADER if c != "pitch")
        self.assert_refused(self.import_text(header + "\n"), "bad.csv:1", "missing column 'pitch'")

    def test_extra_field_in_a_row(self):
        lines = self.good_text().splitlines()
        lines[2] += ",extra"
        self.assert_refused(self.import_text("\n".join(lines) + "\n"), "bad.csv:3", "11 fields", "10 columns")

    def test_truncated_last_line(self):
        text = self.good_text()
        self.assert_refused(self.import_text(text[:-25]), "bad.csv:4", "fields")

    def test_non_numeric_and_non_finite(self):
        lines = self.good_text().splitlines()
        for value in ("abc", "nan", "inf", "1e999"):
            bad = lines[:]
            fields = bad[2].split(",")
            fields[OBS_HEADER.index("heading")] = value
            bad[2] = ",".join(fields)
            self.assert_refused(self.import_text("\n".join(bad) + "\n"), "bad.csv:3", "heading", f"'{value}'")

    def test_out_of_range_angles_and_coordinates(self):
        lines = self.good_text().splitlines()
        for column, value, expected in (("pitch", "91", "[-90, 90]"), ("lat", "-90.5", "[-90, 90]"),
                                        ("lon", "360", "[-180, 360)"), ("range", "0", "> 0"),
                                        ("range", "-3", "> 0")):
            bad = lines[:]
            fields = bad[3].split(",")
            fields[OBS_HEADER.index(column)] = value
            bad[3] = ",".join(fields)
            self.assert_refused(self.import_text("\n".join(bad) + "\n"), "bad.csv:4", column, value, expected)

    def test_bad_kind_and_time(self):
        lines = self.good_text().splitlines()
        bad = lines[:]
        bad[1] = bad[1].replace("target", "tank")
        self.assert_refused(self.import_text("\n".join(bad) + "\n"), "bad.csv:2", "kind", "'tank'", "target or reference")
        bad = lines[:]
        fields = bad[1].split(",")
        fields[0] = "2026-13-01T00:00:00Z"
        bad[1] = ",".join(fields)
        self.assert_refused(self.import_text("\n".join(bad) + "\n"), "bad.csv:2", "time", "ISO 8601")

    def test_empty_file_and_header_only(self):
        self.assert_refused(self.import_text(""), "bad.csv", "empty")
        self.assert_refused(self.import_text(",".join(OBS_HEADER) + "\n"), "bad.csv", "no observations")

    def test_bom_and_crlf_are_accepted(self):
        path = self.path("crlf.csv")
        write_csv(path, OBS_HEADER, observation_rows(3, seed=9, prefix="C"), newline="\r\n", bom=True)
        out = run_json("import", self.gpkg, path, "--session", "demo")
        self.assertEqual(out["observations"], 3)
        self.assertIn("C0", [t["name"] for t in self.targets_json(self.gpkg)])

    def test_a_reference_name_used_by_a_target(self):
        rows = [dict(DEMO_OBS[0], name="R1", time="2026-12-14T11:00:00Z")]
        write_csv(self.path("clash.csv"), OBS_HEADER, rows)
        proc = run("import", self.gpkg, self.path("clash.csv"), "--session", "demo", check=False)
        self.assert_refused(proc, "clash.csv:2", "'R1'", "reference point")

    def test_duplicates_refused_then_allowed(self):
        proc = run("import", self.gpkg, self.path("obs.csv"), "--session", "demo", check=False)
        self.assert_refused(proc, "obs.csv:2", "'T1'", "--allow-duplicates")
        out = run_json("import", self.gpkg, self.path("obs.csv"), "--session", "demo", "--allow-duplicates")
        self.assertEqual(out["observations"], len(DEMO_OBS))

    def test_unknown_target_and_session(self):
        proc = run("measure", self.gpkg, "T1", "T99", check=False)
        self.assert_refused(proc, "'T99'", "'T1'", "expected one of")
        proc = run("targets", self.gpkg, "--session", "nope", check=False)
        self.assert_refused(proc, "'nope'", "'demo'")
        proc = run("measure", self.gpkg, "T1", check=False)
        self.assert_refused(proc, "--all", code=2)

    def test_missing_observation_file(self):
        proc = run("import", self.gpkg, self.path("absent.csv"), check=False)
        self.assert_refused(proc, "absent.csv", "cannot open")


class FileErrors(ProjectCase):
    def one_line(self, proc, *fragments, code=1):
        self.assertEqual(proc.returncode, code, proc.stderr)
        lines = proc.stderr.splitlines()
        self.assertEqual(len(lines), 1, proc.stderr)
        self.assertTrue(lines[0].startswith("tnav: error: "))
        for fragment in fragments:
            self.assertIn(fragment, lines[0])

    def test_not_sqlite(self):
        path = self.path("notes.gpkg")
        with open(path, "w") as f:
            f.write("these are my notes, not a database\n" * 20)
        self.one_line(run("targets", path, check=False), path, "not an SQLite database")

    def test_not_a_tnav_project(self):
        path = self.path("other.sqlite")
        db = sqlite3.connect(path)
        db.execute("CREATE TABLE t (x)")
        db.commit()
        db.close()
        self.one_line(run("sessions", path, check=False), path, "not a tnav project")

    def test_newer_project(self):
        gpkg = self.demo()
        db = sqlite3.connect(gpkg)
        db.execute("UPDATE app_meta SET value = '999' WHERE key = 'schema_version'")
        db.commit()
        db.close()
        self.one_line(run("targets", gpkg, check=False), "newer tnav", "999")

    def test_new_refuses_an_existing_file(self):
        gpkg = self.demo()
        self.one_line(run("new", gpkg, check=False), "already exists")
        self.assertEqual(len(run_json("sessions", gpkg)), 1)

    def test_read_only_file(self):
        gpkg = self.demo()
        os.chmod(self.dir, 0o755)
        os.chmod(gpkg, stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH)
        command = [TNAV, "import", gpkg, self.path("obs.csv"), "--allow-duplicates"]
        if os.geteuid() == 0:
            # Root writes to read-only files: run tnav as nobody.
            command = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *command]
        proc = subprocess.run(command, capture_output=True, text=True, timeout=60)
        if proc.returncode != 0 and proc.stderr.startswith("setpriv"):
            self.skipTest("cannot drop privileges: " + proc.stderr)
        self.one_line(proc, gpkg, "read-only")
        self.assertEqual(run_json("sessions", gpkg)[0]["observations"], len(DEMO_OBS))

    def test_full_disk(self):
        gpkg = self.demo()
        size = os.path.getsize(gpkg)
        write_csv(self.path("big.csv"), OBS_HEADER, observation_rows(20000, seed=3, prefix="B"))

        def limit():
            # A file size limit just above the project: writing past it fails with EFBIG, as on a
            # full disk (SIGXFSZ ignored so the write returns an error instead of killing tnav).
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
            resource.setrlimit(resource.RLIMIT_FSIZE, (size + 64 * 1024, size + 64 * 1024))

        proc = subprocess.run([TNAV, "import", gpkg, self.path("big.csv"), "--session", "demo"], capture_output=True,
                              text=True, timeout=120, preexec_fn=limit)
        self.one_line(proc, gpkg, "disk is full" if "disk is full" in proc.stderr else "write failed")
        self.assertEqual(run_json("sessions", gpkg)[0]["observations"], len(DEMO_OBS))
        db = sqlite3.connect(gpkg)
        self.assertEqual(db.execute("PRAGMA integrity_check").fetchone()[0], "ok")
        db.close()
        self.validate(gpkg)


if __name__ == "__main__":
    unittest.main()
