"""tnav nmea2csv and tnav simulate-log: a device stream converted to an observation CSV from a file,
standard input and a FIFO; the shots checked with pymap3d against the simulator's truth; the shipped
sample log; bad lines reported with their line numbers, never fatal."""

import csv
import json
import os
import subprocess
import tempfile
import threading
import unittest

from tnavcli import TNAV, run

try:
    import pymap3d
except ImportError:  # pragma: no cover
    pymap3d = None

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE = os.path.join(HERE, "..", "..", "resources", "sample-survey.nmea")


def checksum(body):
    value = 0
    for c in body:
        value ^= ord(c)
    return f"${body}*{value:02X}"


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class Nmea2Csv(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        run("simulate-log", "--out", self.dir)
        self.log = os.path.join(self.dir, "survey.nmea")

    def tearDown(self):
        self.tmp.cleanup()

    @unittest.skipIf(pymap3d is None, "pymap3d missing")
    def test_shots_against_truth(self):
        out = os.path.join(self.dir, "obs.csv")
        proc = run("nmea2csv", self.log, "-o", out, "--json")
        counts = json.loads(proc.stdout)
        truth = [t for t in read_csv(os.path.join(self.dir, "truth.csv")) if t["rejected"] == "false"]
        rows = read_csv(out)
        self.assertEqual(counts["shots"], len(rows))
        self.assertEqual(len(rows), len(truth))
        self.assertEqual(counts["rejected"], 1)
        # The simulator's corrupt lines: a bad checksum, a cut sentence, a GSV (well-formed, not read) and noise.
        self.assertEqual(counts["bad_checksum"], 2)
        self.assertEqual(counts["malformed"], 0)
        self.assertEqual(counts["unknown"], 1)
        self.assertEqual(counts["unknown_types"], {"GSV": 1})
        self.assertEqual(counts["noise"], 1)
        # Every problem is on stderr with its line number; the unused and the noise once each, summed up.
        self.assertEqual(proc.stderr.count("tnav: warning: "), 3, proc.stderr)
        self.assertIn("survey.nmea: 1 GSV sentence not used", proc.stderr)
        self.assertRegex(proc.stderr, r"survey\.nmea:\d+: checksum")
        self.assertRegex(proc.stderr, r"survey\.nmea:\d+: shot of 'silo' rejected: no INS heading")
        for row, t in zip(rows, truth):
            self.assertEqual(row["name"], t["name"])
            self.assertEqual(row["kind"], t["kind"])
            self.assertEqual(row["time"], t["time"])
            # The target from the row, by pymap3d (independent of tnav).
            r, hd, p = float(row["range"]), float(row["heading"]), float(row["pitch"])
            lat, lon, h = pymap3d.aer2geodetic(hd, p, r, float(row["lat"]), float(row["lon"]), float(row["h"]))
            e, n, u = pymap3d.geodetic2enu(lat, lon, h, float(t["lat"]), float(t["lon"]), float(t["h"]))
            error = (e * e + n * n + u * u) ** 0.5
            self.assertLess(error, 0.5 + r * (3 * 0.3 / 57.3 + 3 * 0.0015), row)

    def test_stdin_and_stdout(self):
        with open(self.log, "rb") as f:
            proc = subprocess.run([TNAV, "nmea2csv", "-", "-o", "-", "--quiet"], stdin=f, capture_output=True,
                                  timeout=60)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        lines = proc.stdout.decode().splitlines()
        self.assertEqual(lines[0], "time,kind,name,lat,lon,h,heading,pitch,roll,range")
        self.assertEqual(len(lines), 1 + 49)
        self.assertEqual(proc.stderr, b"")

    def test_fifo(self):
        fifo = os.path.join(self.dir, "stream")
        os.mkfifo(fifo)
        with open(self.log, "rb") as f:
            data = f.read()

        def writer():
            with open(fifo, "wb") as w:
                w.write(data)

        thread = threading.Thread(target=writer)
        thread.start()
        out = os.path.join(self.dir, "fifo.csv")
        run("nmea2csv", fifo, "-o", out, "--quiet")
        thread.join()
        self.assertEqual(len(read_csv(out)), 49)

    def test_sample_log_is_the_simulators(self):
        with open(SAMPLE, "rb") as a, open(self.log, "rb") as b:
            self.assertEqual(a.read(), b.read(), "resources/sample-survey.nmea: regenerate with tnav simulate-log")

    def test_a_bad_stream_is_not_fatal(self):
        path = os.path.join(self.dir, "bad.nmea")
        with open(path, "wb") as f:
            f.write(b"\x00\xff garbage\n$GPGGA,1*00\n")
            f.write((checksum("GPRMC,100000.00,A,4500.0,N,12600.0,E,0.0,0.0,141226,,,A") + "\r\n").encode())
            f.write((checksum("GPGGA,100000.00,4500.0,N,12600.0,E,1,12,0.9,190.0,M,10.0,M,,") + "\r\n").encode())
            f.write((checksum("PLTIT,HV,10.00,M,45.00,D,1.00,D,10.00,M,") + "\r\n").encode())
        out = os.path.join(self.dir, "bad.csv")
        proc = run("nmea2csv", path, "-o", out, "--json")
        counts = json.loads(proc.stdout)
        self.assertEqual(counts["shots"], 1)
        self.assertIn("bad.nmea: 1 line held bytes outside any sentence (binary data or text), skipped; the first is "
                      "line 1", proc.stderr)
        self.assertIn("bad.nmea:2: checksum '00' does not match", proc.stderr)

    def test_import_detects_a_log_by_content(self):
        gpkg = os.path.join(self.dir, "survey.gpkg")
        run("new", gpkg)
        renamed = os.path.join(self.dir, "survey.txt")  # not by extension
        os.rename(self.log, renamed)
        proc = run("import", gpkg, renamed, "--references", os.path.join(self.dir, "references.csv"), "--json")
        result = json.loads(proc.stdout)
        self.assertEqual(result["observations"], 49)
        self.assertEqual(proc.stderr.count("tnav: warning: "), 3, proc.stderr)
        self.assertEqual(result["session"], "survey")
        self.assertIn("survey.txt:", proc.stderr)
        names = {t["name"] for t in json.loads(run("targets", gpkg, "--json").stdout)}
        self.assertTrue({"mast", "gate", "truck", "T1", "T2"} <= names, names)
        # The truck's track: 41 shots, 8 m/s east while it drives straight (t = 40 to 55 s), stopping at the end.
        track = json.loads(run("targets", gpkg, "--track", "truck", "--json").stdout)
        self.assertEqual(track["shots"], 41)
        self.assertEqual(track["session"], "survey")
        for epoch in track["smoothed"][4:14]:
            self.assertAlmostEqual(epoch["speed"], 8.0, delta=max(1.0, 3 * epoch["speed_sigma"]))
            self.assertAlmostEqual(epoch["course"], 90.0, delta=max(8.0, 3 * epoch["course_sigma"]))
        # It stops 3 s before the last shot: slower than half its driving speed (0.3 deg of azimuth noise).
        self.assertLess(track["smoothed"][-1]["speed"], 4.0)
        self.assertIn("track of 'truck'", run("targets", gpkg, "--track", "truck").stdout)
        proc = run("targets", gpkg, "--track", "bus", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("no target named 'bus'", proc.stderr)
        # A CSV still imports as before.
        obs = os.path.join(self.dir, "obs.csv")
        run("nmea2csv", renamed, "-o", obs, "--quiet")
        result = json.loads(run("import", gpkg, obs, "--session", "csv", "--json").stdout)
        self.assertEqual(result["observations"], 49)

    def test_import_keeps_the_sigmas_the_stream_reported(self):
        import math
        import sqlite3
        gpkg = os.path.join(self.dir, "sigmas.gpkg")
        run("new", gpkg)
        # No error source but what the stream reports: the figures are the GST's and PASHR's alone.
        run("import", gpkg, self.log, "--session", "s", "--sensor", "zero")
        db = sqlite3.connect(gpkg)
        rows = db.execute(
            "SELECT t.name, t.ce90, t.le90, o.reported_sigma_east_m, o.reported_sigma_north_m, o.reported_sigma_up_m, "
            "o.reported_sigma_heading_deg, o.reported_sigma_pitch_deg "
            "FROM targets t JOIN observations o ON o.id = t.observation_id").fetchall()
        db.close()
        with_gst = [r for r in rows if r[3] is not None]
        self.assertGreater(len(with_gst), len(rows) // 2)
        checked = 0
        for name, ce90, le90, east, north, up, heading, pitch in with_gst:
            if heading is None and pitch is None and abs(east - north) < 1e-12:
                # A circular horizontal error: CE90 = sigma sqrt(-2 ln 0.1) (Rayleigh); LE90 = 1.6449 sigma.
                self.assertAlmostEqual(ce90, east * math.sqrt(-2 * math.log(0.1)), delta=1e-6, msg=name)
                self.assertAlmostEqual(le90, up * 1.6448536269514722, delta=1e-6, msg=name)
                checked += 1
        self.assertGreater(checked, 0)
        # The same shots through a CSV carry no sigma: under the zero model their figures are 0.
        obs = os.path.join(self.dir, "obs.csv")
        run("nmea2csv", self.log, "-o", obs, "--quiet")
        run("import", gpkg, obs, "--session", "csv", "--sensor", "zero")
        csv_targets = json.loads(run("targets", gpkg, "--session", "csv", "--json").stdout)
        self.assertTrue(all(t["ce90"] == 0 for t in csv_targets))

    def test_refusals(self):
        proc = run("nmea2csv", os.path.join(self.dir, "missing.nmea"), "-o", "x.csv", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("missing.nmea: cannot open for reading", proc.stderr)
        proc = run("nmea2csv", self.log, check=False)
        self.assertEqual(proc.returncode, 2)
        proc = run("nmea2csv", self.log, "-o", "-", "--attitude", "compass", check=False)
        self.assertEqual(proc.returncode, 2)


if __name__ == "__main__":
    unittest.main()
