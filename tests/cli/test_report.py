"""`tnav report`: the survey report of the demo's calibrated session, read as a client would.

Its numbers are checked against `targets --json` and `calibrate --json` (one source for every
figure), its heights above the geoid and its grid coordinates against PROJ through GDAL's osr (an
independent implementation), its checksum against hashlib; it is opened in headless Chromium
(every image loads, no console message) and printed to PDF, whose text holds the target table."""

import base64
import hashlib
import html.parser
import json
import os
import shutil
import struct
import subprocess
import tempfile
import unittest

from tnavcli import run

CHROMIUM = shutil.which("chromium")
PDFTOTEXT = shutil.which("pdftotext")
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-quic"]

try:
    from osgeo import osr
    osr.UseExceptions()
except ImportError:  # Debian's python3-gdal: install-deps.sh installs it
    osr = None


class ReportParser(html.parser.HTMLParser):
    """Tables by id (rows of {data-key: data-value or text}), images, and the ids present."""

    def __init__(self):
        super().__init__()
        self.tables = {}
        self.images = []
        self.ids = set()
        self.svgs = []
        self._table = None
        self._row = None
        self._cell = None
        self._text = ""

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "table":
            self._table = a.get("id")
            self.tables.setdefault(self._table, [])
        elif tag == "tr" and self._table is not None:
            self._row = {}
        elif tag == "td" and self._row is not None:
            self._cell = a
            self._text = ""
        elif tag == "img":
            self.images.append(a)
        elif tag == "svg":
            self.svgs.append(a.get("id"))

    def handle_data(self, data):
        if self._cell is not None:
            self._text += data

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            key = self._cell.get("data-key")
            if key:
                value = self._cell.get("data-value")
                self._row[key] = float(value) if value is not None else self._text.strip()
            self._cell = None
        elif tag == "tr" and self._row is not None:
            if self._row:
                self.tables[self._table].append(self._row)
            self._row = None
        elif tag == "table":
            self._table = None


def parse(path):
    p = ReportParser()
    with open(path, encoding="utf-8") as f:
        p.feed(f.read())
    return p


def png_size(data):
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise AssertionError("not a PNG")
    return struct.unpack(">II", data[16:24])


class Report(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="tnav_report_")
        run("demo", "--out", cls.dir, "--no-pictures")
        cls.gpkg = os.path.join(cls.dir, "demo.gpkg")
        cls.html = os.path.join(cls.dir, "report.html")
        cls.proc = run("report", cls.gpkg, "-o", cls.html, "--size", "640x400")
        cls.report = parse(cls.html)
        cls.targets = json.loads(run("targets", cls.gpkg, "--json").stdout)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, True)

    def test_every_section_is_there(self):
        for section in ("setup", "calibration", "targets", "tracks", "pictures", "plots", "project-sha256"):
            self.assertIn(section, self.report.ids)
        self.assertIn("report of session", self.proc.stdout)
        self.assertIn("plot-error-range", self.report.svgs)
        self.assertIn("plot-residuals", self.report.svgs)
        self.assertTrue(any(s and s.startswith("plot-speed-") for s in self.report.svgs))

    def test_targets_are_those_of_targets_json(self):
        rows = self.report.tables["targets-table"]
        self.assertEqual([r["name"] for r in rows], [t["name"] for t in self.targets])
        for row, t in zip(rows, self.targets):
            for key in ("lat", "lon", "h", "ce90", "le90"):
                self.assertEqual(row[key], t[key], f"{t['name']} {key}")
            self.assertEqual(row["motion"], t["motion"])
            self.assertEqual(row["calibrated"], "yes" if t["calibrated"] else "no")
            self.assertEqual(row["last_time"], t["last_time"])

    @unittest.skipIf(osr is None, "python3-gdal (osr) is not installed")
    def test_geoid_heights_and_grid_agree_with_proj(self):
        wgs84 = osr.SpatialReference()
        wgs84.SetFromUserInput("EPSG:4979")
        wgs84.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        msl = osr.SpatialReference()
        msl.SetFromUserInput("EPSG:4326+5773")  # WGS84 with EGM96 heights
        msl.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        to_msl = osr.CoordinateTransformation(wgs84, msl)
        # The demo's origin is at 126 E: zone 52 (126 E is the western edge of 52), one grid for all.
        utm = osr.SpatialReference()
        utm.SetFromUserInput("EPSG:32652")
        utm.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        to_utm = osr.CoordinateTransformation(wgs84, utm)
        rows = self.report.tables["targets-table"]
        west = 0
        for row in rows:
            _, _, height = to_msl.TransformPoint(row["lon"], row["lat"], row["h"])
            self.assertAlmostEqual(row["geoid_height"], height, delta=1e-3, msg=row["name"])
            e, n, _ = to_utm.TransformPoint(row["lon"], row["lat"], row["h"])
            self.assertAlmostEqual(row["easting"], e, delta=1e-3, msg=row["name"])
            self.assertAlmostEqual(row["northing"], n, delta=1e-3, msg=row["name"])
            west += row["lon"] < 126
        self.assertGreater(west, 0, "some targets lie west of 126 E: the one grid is tested across the boundary")

    def test_snapshots_over_the_remembered_ground(self):
        # The demo's project remembers its synthetic height model and image: the report's scene
        # draws them and says whether any line of sight runs below the terrain (the demo's hills
        # keep clear of them).
        self.assertIn("terrain-note", self.report.ids)
        with open(self.html, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("Ground: terrain demo-dem.tif (EGM96 heights), imagery demo-imagery.tif.", text)
        self.assertIn("Every line of sight clears the terrain.", text)

    def test_coordinates_in_the_projects_crs(self):
        # A project with a CRS of its own (UTM 51N, west of the session's zone, with EGM96 heights):
        # the table gives each target in it, as `targets --json` does and as PROJ (osr) computes.
        gpkg = os.path.join(self.dir, "crs.gpkg")
        shutil.copy(self.gpkg, gpkg)
        run("crs", gpkg, "EPSG:32651+5773")
        out = os.path.join(self.dir, "crs.html")
        run("report", gpkg, "-o", out, "--no-pictures")
        rows = parse(out).tables["targets-table"]
        targets = {t["name"]: t for t in json.loads(run("targets", gpkg, "--json").stdout)}
        wgs84 = osr.SpatialReference()
        wgs84.SetFromUserInput("EPSG:4979")
        wgs84.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        utm51 = osr.SpatialReference()
        utm51.SetFromUserInput("EPSG:32651+5773")
        utm51.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        to_utm51 = osr.CoordinateTransformation(wgs84, utm51)
        self.assertEqual(len(rows), len(targets))
        for row in rows:
            self.assertNotIn("easting", row)
            x, y, z = to_utm51.TransformPoint(row["lon"], row["lat"], row["h"])
            self.assertAlmostEqual(row["crs_x"], x, delta=1e-3, msg=row["name"])
            self.assertAlmostEqual(row["crs_y"], y, delta=1e-3, msg=row["name"])
            self.assertAlmostEqual(row["crs_z"], z, delta=1e-3, msg=row["name"])
            self.assertAlmostEqual(row["crs_z"], row["geoid_height"], delta=1e-3, msg=row["name"])
            shown = targets[row["name"]]["crs"]
            self.assertAlmostEqual(row["crs_x"], shown["x"], delta=1e-6, msg=row["name"])
            self.assertAlmostEqual(row["crs_y"], shown["y"], delta=1e-6, msg=row["name"])
        with open(out, encoding="utf-8") as f:
            self.assertIn("the project&#39;s CRS", f.read().replace("'", "&#39;"))

    def test_calibration_is_the_stored_one(self):
        import sqlite3
        rows = {}
        for cell_row in self.report.tables["calibration-table"]:
            rows.update(cell_row)
        # Read back as stored, with SQLite itself (read-only: the file is not touched).
        db = sqlite3.connect(f"file:{self.gpkg}?mode=ro", uri=True)
        try:
            heading, pitch, scale, rms, report = db.execute(
                "SELECT heading_bias_deg, pitch_bias_deg, range_scale, residual_rms_m, report_json "
                "FROM calibrations WHERE active").fetchone()
        finally:
            db.close()
        self.assertEqual(rows["heading_bias_deg"], heading)
        self.assertEqual(rows["pitch_bias_deg"], pitch)
        self.assertEqual(rows["range_scale"], scale)
        self.assertEqual(rows["residual_rms_m"], rms)
        stored = json.loads(report)
        residuals = self.report.tables["residuals-table"]
        self.assertEqual(len(residuals), len(stored["residuals"]))
        for shown, r in zip(residuals, stored["residuals"]):
            self.assertEqual(shown["name"], r["name"])
            self.assertEqual(shown["w"], r["w"])
        # The demo's unit has a heading bias of +0.2 deg: the calibration found it.
        self.assertAlmostEqual(heading, 0.2, delta=0.02)

    def test_checksum_is_the_files(self):
        with open(self.gpkg, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()
        with open(self.html, encoding="utf-8") as f:
            text = f.read()
        self.assertIn(f'<code id="project-sha256">{digest}</code>', text)
        self.assertIn('<span id="tnav-version">tnav ', text)

    def test_images_are_embedded_pngs(self):
        self.assertEqual(len(self.report.images), 2)
        for img in self.report.images:
            prefix = "data:image/png;base64,"
            self.assertTrue(img["src"].startswith(prefix))
            self.assertEqual(png_size(base64.b64decode(img["src"][len(prefix):])), (640, 400))

    def test_tracks_table(self):
        tracks = self.report.tables["tracks-table"]
        moving = [t["name"] for t in self.targets if t["motion"] == "moving"]
        self.assertEqual([t["name"] for t in tracks], moving)
        for t in tracks:
            track = json.loads(run("targets", self.gpkg, "--track", t["name"], "--json").stdout)
            speeds = [e["speed"] for e in track["smoothed"]]
            self.assertAlmostEqual(t["max_speed"], max(speeds), delta=1e-9)
            self.assertAlmostEqual(t["mean_speed"], sum(speeds) / len(speeds), delta=1e-9)

    @unittest.skipIf(CHROMIUM is None or PDFTOTEXT is None, "chromium or poppler-utils is not installed")
    def test_opens_and_prints_in_chromium(self):
        # A copy with a probe: after load, the title says how many images decoded; errors go to the
        # console, which Chromium logs to stderr.
        probe = os.path.join(self.dir, "probe.html")
        with open(self.html, encoding="utf-8") as f:
            text = f.read()
        script = ("<script>window.addEventListener('load', function () {"
                  "var imgs = Array.from(document.images);"
                  "var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;"
                  "document.title = 'images ' + ok + ' of ' + imgs.length;});</script>")
        with open(probe, "w", encoding="utf-8") as f:
            f.write(text.replace("</body>", script + "</body>"))
        profile = tempfile.mkdtemp(prefix="tnav_chromium_")
        pdf = os.path.join(self.dir, "report.pdf")
        try:
            dom = subprocess.run([CHROMIUM, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", "--enable-logging=stderr",
                                  "--v=0", "--virtual-time-budget=3000", "--dump-dom", f"file://{probe}"],
                                 capture_output=True, text=True, timeout=120)
            self.assertEqual(dom.returncode, 0, dom.stderr[-2000:])
            self.assertIn("<title>images 2 of 2</title>", dom.stdout)
            console = [line for line in dom.stderr.splitlines() if ":CONSOLE" in line]
            self.assertEqual(console, [], "console messages")
            printed = subprocess.run([CHROMIUM, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                                      f"--print-to-pdf={pdf}", "--no-pdf-header-footer", f"file://{self.html}"],
                                     capture_output=True, text=True, timeout=120)
            self.assertEqual(printed.returncode, 0, printed.stderr[-2000:])
        finally:
            shutil.rmtree(profile, True)
        text = subprocess.run([PDFTOTEXT, "-layout", pdf, "-"], capture_output=True, text=True, check=True).stdout
        self.assertIn("Targets", text)
        for t in self.targets:
            self.assertIn(t["name"], text)
        first = self.report.tables["targets-table"][0]
        self.assertIn(f"{first['lat']:.8f}", text)


class ReportErrors(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="tnav_report_err_")
        run("demo", "--out", cls.dir, "--no-pictures")
        cls.gpkg = os.path.join(cls.dir, "demo.gpkg")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, True)

    def test_output_is_required(self):
        proc = run("report", self.gpkg, check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("--out", proc.stderr)

    def test_never_over_the_project(self):
        with open(self.gpkg, "rb") as f:
            before = f.read()
        proc = run("report", self.gpkg, "-o", self.gpkg, check=False)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("project file", proc.stderr)
        with open(self.gpkg, "rb") as f:
            self.assertEqual(f.read(), before)

    def test_missing_file_and_unknown_session(self):
        out = os.path.join(self.dir, "r.html")
        proc = run("report", os.path.join(self.dir, "nope.gpkg"), "-o", out, check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("nope.gpkg", proc.stderr)
        proc = run("report", self.gpkg, "--session", "nosuch", "-o", out, check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("nosuch", proc.stderr)
        self.assertFalse(os.path.exists(out))

    def test_no_pictures_and_a_bad_size(self):
        out = os.path.join(self.dir, "plain.html")
        run("report", self.gpkg, "-o", out, "--no-pictures")
        self.assertEqual(parse(out).images, [])
        proc = run("report", self.gpkg, "-o", os.path.join(self.dir, "bad.html"), "--size", "10x10", check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("--size", proc.stderr)


if __name__ == "__main__":
    unittest.main()
