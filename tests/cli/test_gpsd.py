"""gpsd:// end to end with Debian's real gpsd: a device log fed to gpsd through a pseudo-terminal
pair (socat), gpsd run by the test on a free loopback port (-N -n) and stopped by it, and tnav
watching gpsd's JSON reports (TPV, ATT, SKY, GST) with its devices' raw NMEA for the laser. What
tnav stores or writes from gpsd must be what it stores or writes from the log itself."""

import csv
import json
import math
import os
import shutil
import socket
import subprocess as sp
import sys
import tempfile
import time
import unittest

from tnavcli import TNAV, run

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE = os.path.join(HERE, "..", "..", "resources", "sample-survey.nmea")
CORPUS = os.path.join(HERE, "..", "data", "nmea")
GPSD = shutil.which("gpsd", path=os.environ.get("PATH", "") + ":/usr/sbin")
BAUD = 115200  # the log's seconds go by in milliseconds: the test takes a few seconds


def gga_rmc_hdt_laser(path, keep=("GGA,", "RMC,", "HDT,", "$PLTIT,", "$PTNAV,")):
    """The lines of a log that a GNSS receiver with a heading output and the laser send (GGA, RMC,
    HDT, PLTIT, PTNAV), CR LF ended. Not PASHR: Debian 12's gpsd 3.22 sends no TPV after the first
    second when its device interleaves them (its cycle ends at the wrong sentence)."""
    with open(path, "rb") as f:
        lines = [l for l in f.read().replace(b"\r\n", b"\n").split(b"\n")
                 if l.startswith(b"$") and any(k.encode() in l[:8] for k in keep)]
    return b"".join(l + b"\r\n" for l in lines)


@unittest.skipUnless(GPSD and shutil.which("socat"), "gpsd or socat missing (Debian: gpsd, socat)")
class Gpsd(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.children = []
        self.feed = os.path.join(self.dir, "feed")
        dev = os.path.join(self.dir, "dev")
        probe = socket.socket()
        probe.bind(("127.0.0.1", 0))
        self.port = probe.getsockname()[1]
        probe.close()
        self.children.append(sp.Popen(["socat", f"pty,raw,echo=0,link={self.feed},b{BAUD}",
                                       f"pty,raw,echo=0,link={dev},b{BAUD}"], stdout=sp.DEVNULL, stderr=sp.DEVNULL))
        for _ in range(100):
            if os.path.exists(self.feed) and os.path.exists(dev):
                break
            time.sleep(0.05)
        self.children.append(sp.Popen([GPSD, "-N", "-n", "-b", "-s", str(BAUD), "-f", "8N1", "-S", str(self.port), dev],
                                      stdout=sp.DEVNULL, stderr=sp.DEVNULL))
        for _ in range(100):
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=1).close()
                break
            except OSError:
                time.sleep(0.05)
        self.url = f"gpsd://127.0.0.1:{self.port}"

    def tearDown(self):
        for c in reversed(self.children):
            if c.poll() is None:
                c.terminate()
                c.wait(timeout=10)
        self.tmp.cleanup()

    def write_device(self, data):
        """Writes the log to the fake device at its baud rate's pace, line by line."""
        with open(self.feed, "wb", buffering=0) as f:
            for line in data.split(b"\r\n")[:-1]:
                f.write(line + b"\r\n")
                time.sleep(len(line) * 10 / BAUD)

    def watching(self, child):
        line = child.stderr.readline()
        self.assertIn(f"{self.url}: watching gpsd (its TPV, ATT, SKY and GST reports", line)
        time.sleep(0.3)  # gpsd has the watch before the first byte comes

    def test_survey_through_gpsd_stores_what_import_stores(self):
        data = gga_rmc_hdt_laser(SAMPLE)
        log = os.path.join(self.dir, "log.nmea")
        with open(log, "wb") as f:
            f.write(data)
        imported = os.path.join(self.dir, "imported.gpkg")
        run("new", imported)
        refused = run("import", imported, log, "--session", "s").stderr.count("rejected")
        live = os.path.join(self.dir, "live.gpkg")
        run("new", live)
        child = sp.Popen([TNAV, "survey", live, "--no-window", "--input", self.url, "--session", "s"],
                         stdin=sp.PIPE, stdout=sp.PIPE, stderr=sp.PIPE, text=True)
        self.children.append(child)
        started = time.monotonic()
        self.watching(child)
        self.write_device(data)
        time.sleep(1.0)  # gpsd's last reports, then the shots that waited for them
        out, err = child.communicate("status\nquit\n", timeout=60)
        elapsed = time.monotonic() - started
        self.assertEqual(child.returncode, 0, err)
        self.assertIn("fix: quality 4 (RTK fixed)", out)
        self.assertIn("date: from gpsd's TPV", out)
        self.assertEqual(err.count("rejected"), refused)  # a shot with no heading near it, in both
        want = {t["name"]: t for t in json.loads(run("targets", imported, "--json").stdout)}
        got = {t["name"]: t for t in json.loads(run("targets", live, "--json").stdout)}
        self.assertGreaterEqual(len(want), 8)
        self.assertEqual(sorted(got), sorted(want))
        largest = 0.0
        for name, t in want.items():
            g = got[name]
            with self.subTest(target=name):
                north = (g["lat"] - t["lat"]) * 111_132.0
                east = (g["lon"] - t["lon"]) * 111_320.0 * math.cos(math.radians(t["lat"]))
                self.assertLess(math.hypot(north, east), 1e-3)
                self.assertLess(abs(g["h"] - t["h"]), 1e-3)
                largest = max(largest, math.hypot(north, east), abs(g["h"] - t["h"]))
        print(f"\n{len(want)} targets through gpsd against import: largest difference {largest * 1000:.3f} mm "
              f"(horizontal or vertical), {elapsed:.1f} s", file=sys.stderr)
        self.assertLess(elapsed, 30)

    def test_nmea2csv_through_gpsd_writes_what_the_log_gives(self):
        data = gga_rmc_hdt_laser(os.path.join(CORPUS, "quality_kept_with_the_shot.nmea"),
                                 ("GGA,", "RMC,", "GST,", "$PLTIT,", "$PTNAV,"))
        log = os.path.join(self.dir, "log.nmea")
        with open(log, "wb") as f:
            f.write(data)
        want_csv = os.path.join(self.dir, "file.csv")
        want_counts = json.loads(run("nmea2csv", log, "-o", want_csv, "--json").stdout)
        out = os.path.join(self.dir, "gpsd.csv")
        child = sp.Popen([TNAV, "nmea2csv", self.url, "-o", out, "--json", "--idle", "2"],
                         stdout=sp.PIPE, stderr=sp.PIPE, text=True)
        self.children.append(child)
        self.watching(child)
        self.write_device(data)
        stdout, stderr = child.communicate(timeout=60)
        self.assertEqual(child.returncode, 0, stderr)
        counts = json.loads(stdout.splitlines()[-1])
        self.assertEqual(counts["shots"], want_counts["shots"])
        self.assertGreater(counts["gpsd_reports"], 0)
        self.assertGreater(counts["gpsd_carried"], 0)  # the GGA, RMC and GST passed through, not read twice
        self.assertEqual((counts["malformed"], counts["bad_checksum"], counts["rejected"]), (0, 0, 0))
        self.assertIn("gpsd reports not used:", stderr)  # VERSION, DEVICES, WATCH, DEVICE
        with open(want_csv, newline="") as f:
            want = list(csv.DictReader(f))
        with open(out, newline="") as f:
            got = list(csv.DictReader(f))
        self.assertEqual(len(got), len(want))
        for w, g in zip(want, got):
            self.assertEqual((g["time"], g["kind"], g["name"]), (w["time"], w["kind"], w["name"]))
            for key in ("heading", "pitch", "range"):
                self.assertEqual(g[key], w[key])
            self.assertAlmostEqual(float(g["lat"]), float(w["lat"]), delta=1e-8)
            self.assertAlmostEqual(float(g["lon"]), float(w["lon"]), delta=1e-8)
            self.assertAlmostEqual(float(g["h"]), float(w["h"]), delta=1e-3)


if __name__ == "__main__":
    unittest.main()
