"""tnav nmea2csv and tnav simulate-log: a device stream converted to an observation CSV from a file,
standard input and a FIFO; the shots checked with pymap3d against the simulator's truth; the shipped
sample log; bad lines reported with their line numbers, never fatal."""

import csv
import json
import os
import shutil
import subprocess
import tempfile
import threading
import time
import unittest

from tnavcli import TNAV, run

try:
    import pymap3d
except ImportError:  # pragma: no cover
    pymap3d = None

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLE = os.path.join(HERE, "..", "..", "resources", "sample-survey.nmea")
CORPUS = os.path.join(HERE, "..", "data", "nmea")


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
            "FROM shots t JOIN observations o ON o.id = t.observation_id").fetchall()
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
        csv_targets = json.loads(run("targets", gpkg, "--session", "csv", "--shots", "--json").stdout)
        self.assertTrue(all(t["ce90"] == 0 for t in csv_targets))

    def test_refusals(self):
        proc = run("nmea2csv", os.path.join(self.dir, "missing.nmea"), "-o", "x.csv", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("missing.nmea: cannot open for reading", proc.stderr)
        proc = run("nmea2csv", self.log, check=False)
        self.assertEqual(proc.returncode, 2)
        proc = run("nmea2csv", self.log, "-o", "-", "--attitude", "compass", check=False)
        self.assertEqual(proc.returncode, 2)


def corpus_logs():
    with open(os.path.join(CORPUS, "corpus.json")) as f:
        return json.load(f)["logs"]


def corpus_args(log, command):
    args = []
    options = log["options"]
    if "date" in options:
        args += ["--date", options["date"]]
    if options.get("refuse_dead_reckoning"):
        args.append("--refuse-dead-reckoning")
    if command == "nmea2csv" and options.get("attitude") == "ins":
        args += ["--attitude", "ins"]
    return args


def iso(t):
    import datetime
    return datetime.datetime.fromtimestamp(t, datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3] + "Z"


class NmeaCorpus(unittest.TestCase):
    """The logs of tests/data/nmea (make_corpus.py) through the CLI: the counts, the messages, the
    observations, and every shot's target against pymap3d from the shot as written in the log."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_counts_messages_and_observations(self):
        logs = corpus_logs()
        self.assertGreaterEqual(len(logs), 30)
        for log in logs:
            with self.subTest(log=log["log"]):
                path = os.path.join(CORPUS, log["log"])
                out = os.path.join(self.dir, "obs.csv")
                proc = run("nmea2csv", path, "-o", out, "--json", *corpus_args(log, "nmea2csv"))
                counts = json.loads(proc.stdout.splitlines()[-1])
                self.assertEqual(counts["lines"], log["lines"])
                for key, value in log["counts"].items():
                    self.assertEqual(counts[key], value, key)
                stderr = proc.stderr.replace(path, log["log"])
                for message in log["messages"]:
                    self.assertIn(message, stderr)
                # One line per bad sentence or rejected shot; the unused and the noise summed up.
                self.assertEqual(stderr.count("tnav: warning: "),
                                 counts["bad_checksum"] + counts["malformed"] + counts["rejected"], stderr)
                for kind, n in counts["unknown_types"].items():
                    self.assertIn(f"{log['log']}: {n} {kind} sentence", stderr)
                rows = read_csv(out)
                self.assertEqual(len(rows), len(log["shots"]))
                for row, shot in zip(rows, log["shots"]):
                    self.assertEqual(row["name"], shot["name"])
                    self.assertEqual(row["time"], iso(shot["time"]))
                    self.assertAlmostEqual(float(row["lat"]), shot["lat"], delta=1e-9)
                    self.assertAlmostEqual(float(row["lon"]), shot["lon"], delta=1e-9)
                    self.assertAlmostEqual(float(row["h"]), shot["h"], delta=1.5e-4)
                    self.assertAlmostEqual(float(row["heading"]), shot["heading"], delta=1e-6)
                    self.assertAlmostEqual(float(row["pitch"]), shot["pitch"], delta=1e-6)
                    self.assertAlmostEqual(float(row["range"]), shot["range"], delta=1e-4)

    @unittest.skipIf(pymap3d is None, "pymap3d missing")
    def test_every_shot_positioned_to_a_millimetre(self):
        gpkg = os.path.join(self.dir, "corpus.gpkg")
        run("new", gpkg)
        checked = 0
        for log in corpus_logs():
            if not log["shots"]:
                continue
            with self.subTest(log=log["log"]):
                session = log["log"][:-5]
                proc = run("import", gpkg, os.path.join(CORPUS, log["log"]), "--session", session, "--json",
                           *corpus_args(log, "import"))
                self.assertEqual(json.loads(proc.stdout)["observations"], len(log["shots"]))
                targets = {t["name"]: t for t in json.loads(run("targets", gpkg, "--session", session, "--raw",
                                                                "--json").stdout)}
                for shot in log["shots"]:
                    lat, lon, h = pymap3d.aer2geodetic(shot["heading"], shot["pitch"], shot["range"], shot["lat"],
                                                       shot["lon"], shot["h"])
                    t = targets[shot["name"]]
                    e, n, u = pymap3d.geodetic2enu(t["lat"], t["lon"], t["h"], lat, lon, h)
                    self.assertLess((e * e + n * n + u * u) ** 0.5, 1e-3, shot)
                    checked += 1
        self.assertGreater(checked, 60)

    def test_import_detects_logs_by_content_and_does_not_count_unused_sentences_as_bad(self):
        gpkg = os.path.join(self.dir, "detect.gpkg")
        run("new", gpkg)
        for name in ["gpsd_json_preamble", "binary_first", "text_header_first", "binary_frames_before_sentences"]:
            with self.subTest(log=name):
                proc = run("import", gpkg, os.path.join(CORPUS, name + ".nmea"), "--session", name)
                self.assertIn("device log", proc.stdout)
        proc = run("import", gpkg, os.path.join(CORPUS, "gsa_gsv_are_not_bad_lines.nmea"), "--session", "gsv")
        self.assertIn("device log (0 bad lines or rejected shots, 15 sentences not used)", proc.stdout)
        self.assertIn("gsa_gsv_are_not_bad_lines.nmea: 6 GSA sentences not used", proc.stderr)
        self.assertIn("gsa_gsv_are_not_bad_lines.nmea: 9 GSV sentences not used", proc.stderr)
        self.assertNotIn("warning", proc.stderr)

    def test_date_option(self):
        log = os.path.join(CORPUS, "gga_only_without_date.nmea")
        out = os.path.join(self.dir, "obs.csv")
        proc = run("nmea2csv", log, "-o", out, "--json")
        self.assertEqual(json.loads(proc.stdout)["rejected"], 3)
        self.assertIn("give its date with --date YYYY-MM-DD to import or nmea2csv, or with the survey shell's "
                      "'date YYYY-MM-DD' command", proc.stderr)
        proc = run("nmea2csv", log, "-o", out, "--json", "--date", "2026-12-14")
        self.assertEqual(json.loads(proc.stdout)["shots"], 3)
        self.assertEqual(read_csv(out)[0]["time"], "2026-12-14T10:00:00.000Z")
        gpkg = os.path.join(self.dir, "date.gpkg")
        run("new", gpkg)
        proc = run("import", gpkg, log, "--date", "2026-12-14", "--json")
        self.assertEqual(json.loads(proc.stdout)["observations"], 3)
        for command in (["nmea2csv", log, "-o", out], ["import", gpkg, log]):
            proc = run(*command, "--date", "14/12/2026", check=False)
            self.assertEqual(proc.returncode, 2, proc.stderr)
            self.assertIn("--date: '14/12/2026' is not a date (expected YYYY-MM-DD", proc.stderr)

    def test_dead_reckoning_noted_or_refused(self):
        log = os.path.join(CORPUS, "dead_reckoning.nmea")
        out = os.path.join(self.dir, "obs.csv")
        counts = json.loads(run("nmea2csv", log, "-o", out, "--json").stdout)
        self.assertEqual((counts["shots"], counts["dead_reckoning"], counts["refused_fixes"]), (3, 1, 0))
        self.assertEqual(read_csv(out)[2]["h"], "203.5000")  # the dead-reckoning fix: 190.5 + 13
        # Refused, the last shot takes the fix 1 s before it (within --max-fix-age) ...
        proc = run("nmea2csv", log, "-o", out, "--json", "--refuse-dead-reckoning")
        counts = json.loads(proc.stdout)
        self.assertEqual((counts["shots"], counts["dead_reckoning"], counts["refused_fixes"]), (3, 0, 1))
        self.assertEqual(read_csv(out)[2]["h"], "203.0100")
        # ... and none when the nearest is further.
        proc = run("nmea2csv", log, "-o", out, "--json", "--refuse-dead-reckoning", "--max-fix-age", "0.5")
        counts = json.loads(proc.stdout)
        self.assertEqual((counts["shots"], counts["rejected"]), (2, 1))
        self.assertIn("was refused: fix quality 6 (dead reckoning), refused as asked", proc.stderr)


def serve_tcp(parts, pause=0.2):
    """A device's NMEA server on 127.0.0.1: one connection per part, each closed after its part (a
    drop), then the server goes away. Returns (port, thread)."""
    import socket
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    server.settimeout(60)

    def serve():
        try:
            for part in parts:
                conn, _ = server.accept()
                conn.sendall(part)
                time.sleep(pause)
                conn.close()
        finally:
            server.close()

    thread = threading.Thread(target=serve)
    thread.start()
    return server.getsockname()[1], thread


def split_at_line(data, fraction):
    """The bytes cut at the end of the line nearest `fraction` of them."""
    at = int(len(data) * fraction)
    ends = [i + 1 for i, b in enumerate(data) if b in (10, 13) and not (b == 13 and data[i + 1:i + 2] == b"\n")]
    at = min(ends, key=lambda e: abs(e - at))
    return data[:at], data[at:]


class NmeaLive(unittest.TestCase):
    """Network sources end to end: a local TCP server that drops the connection, datagrams over UDP;
    each gives the same rows and counts as the file."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def from_file(self, log, *args):
        out = os.path.join(self.dir, "file.csv")
        counts = json.loads(run("nmea2csv", log, "-o", out, "--json", *args).stdout.splitlines()[-1])
        with open(out) as f:
            return f.read(), counts

    def test_tcp_reconnects_after_a_drop(self):
        for name in ["quality_kept_with_the_shot.nmea", "truPulse_cr_only.nmea", "binary_frames_before_sentences.nmea"]:
            with self.subTest(log=name):
                log = os.path.join(CORPUS, name)
                with open(log, "rb") as f:
                    data = f.read()
                port, thread = serve_tcp(split_at_line(data, 0.5))
                out = os.path.join(self.dir, "tcp.csv")
                proc = run("nmea2csv", f"tcp://127.0.0.1:{port}", "-o", out, "--json", "--reconnect", "1")
                thread.join()
                text, counts = self.from_file(log)
                with open(out) as f:
                    self.assertEqual(f.read(), text)
                self.assertEqual(json.loads(proc.stdout.splitlines()[-1]), counts)
                self.assertIn(f"tcp://127.0.0.1:{port}: the connection dropped; connecting again (for up to 1 s)",
                              proc.stderr)
                self.assertIn(f"tcp://127.0.0.1:{port}: connected again", proc.stderr)
                self.assertIn("could not connect again within 1 s", proc.stderr)

    def test_a_line_cut_by_a_drop_is_not_glued_to_the_next(self):
        log = os.path.join(CORPUS, "quality_kept_with_the_shot.nmea")
        with open(log, "rb") as f:
            lines = f.read().split(b"\r\n")
        # Line 13 is a GST: cut in its middle, the rest of it comes on the next connection.
        self.assertTrue(lines[12].startswith(b"$GNGST"))
        first = b"\r\n".join(lines[:12]) + b"\r\n" + lines[12][:20]
        second = lines[12][20:] + b"\r\n" + b"\r\n".join(lines[13:])
        port, thread = serve_tcp([first, second])
        out = os.path.join(self.dir, "tcp.csv")
        proc = run("nmea2csv", f"tcp://127.0.0.1:{port}", "-o", out, "--json", "--reconnect", "1")
        thread.join()
        text, reference = self.from_file(log)
        counts = json.loads(proc.stdout.splitlines()[-1])
        self.assertEqual(counts["lines"], reference["lines"] + 1)
        self.assertEqual(counts["sentences"], reference["sentences"] - 1)
        self.assertEqual(counts["bad_checksum"], reference["bad_checksum"] + 1)
        self.assertEqual(counts["noise"], reference["noise"] + 1)
        self.assertEqual(counts["shots"], reference["shots"])
        self.assertIn(":13: '$GNGST,100002.00,0.9' has no checksum", proc.stderr)

    def test_udp_datagrams(self):
        import socket
        import subprocess as sp
        log = os.path.join(CORPUS, "ublox_other_sentences.nmea")
        with open(log, "rb") as f:
            data = f.read()
        probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
        probe.close()
        out = os.path.join(self.dir, "udp.csv")
        child = sp.Popen([TNAV, "nmea2csv", f"udp://127.0.0.1:{port}", "-o", out, "--json", "--idle", "1"],
                         stdout=sp.PIPE, stderr=sp.PIPE, text=True)
        try:
            first = child.stderr.readline()
            self.assertIn(f"udp://127.0.0.1:{port}: listening for datagrams", first)
            sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            # Two lines a datagram, as receivers send an epoch's sentences together.
            lines = data.split(b"\r\n")[:-1]
            for i in range(0, len(lines), 2):
                sender.sendto(b"".join(line + b"\r\n" for line in lines[i:i + 2]), ("127.0.0.1", port))
                time.sleep(0.002)
            sender.close()
            stdout, stderr = child.communicate(timeout=60)
        finally:
            if child.poll() is None:
                child.kill()
                child.wait()
        self.assertEqual(child.returncode, 0, stderr)
        self.assertIn("no data for 1 s: the stream ends", stderr)
        text, counts = self.from_file(log)
        with open(out) as f:
            self.assertEqual(f.read(), text)
        self.assertEqual(json.loads(stdout.splitlines()[-1]), counts)

    def test_survey_over_tcp_stores_what_import_stores(self):
        gpkg = os.path.join(self.dir, "live.gpkg")
        run("new", gpkg)
        with open(SAMPLE, "rb") as f:
            data = f.read()
        port, thread = serve_tcp(split_at_line(data, 0.4))
        env = dict(os.environ, TNAV_HISTORY=os.devnull)
        env.pop("DISPLAY", None)
        proc = subprocess.run([TNAV, "survey", gpkg, "--no-window", "--input", f"tcp://127.0.0.1:{port}", "--session",
                               "live"], input="stream wait\nquit\n", capture_output=True, text=True, timeout=120,
                              env=env)
        thread.join()
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("connected again", proc.stderr)
        batch = os.path.join(self.dir, "batch.gpkg")
        run("new", batch)
        run("import", batch, SAMPLE, "--session", "live")
        stored = json.loads(run("targets", gpkg, "--session", "live", "--json").stdout)
        imported = json.loads(run("targets", batch, "--session", "live", "--json").stdout)
        self.assertGreater(len(stored), 5)
        self.assertEqual([t["name"] for t in stored], [t["name"] for t in imported])
        for a, b in zip(stored, imported):
            self.assertAlmostEqual(a["lat"], b["lat"], places=10)
            self.assertAlmostEqual(a["lon"], b["lon"], places=10)
            self.assertAlmostEqual(a["h"], b["h"], places=6)

    def test_bad_urls(self):
        for url, message in [("tcp://127.0.0.1", "not a network source (expected tcp://HOST:PORT"),
                             ("udp://x:99999", "not a network source")]:
            proc = run("nmea2csv", url, "-o", os.path.join(self.dir, "x.csv"), check=False)
            self.assertEqual(proc.returncode, 2, proc.stderr)
            self.assertIn(message, proc.stderr)
        import socket
        probe = socket.socket()
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
        probe.close()  # nobody listens there
        proc = run("nmea2csv", f"tcp://127.0.0.1:{port}", "-o", os.path.join(self.dir, "x.csv"), check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn(f"tcp://127.0.0.1:{port}: cannot connect: Connection refused", proc.stderr)


if __name__ == "__main__":
    unittest.main()
