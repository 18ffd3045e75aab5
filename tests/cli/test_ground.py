"""The terrain and imagery a project remembers: `tnav demo` writes a synthetic height model and
image beside its project and the project remembers them (paths relative to it); a later
`snapshot` without options draws them (its pixels against the same snapshot with --no-terrain
--no-imagery and with the options given again); a remembered raster that is missing is a
warning naming it, not a failure. The rasters are read with GDAL (osgeo), the app_meta entries
with sqlite3, the heights above the geoid against PROJ's EGM96 (osr)."""

import json
import os
import shutil
import sqlite3
import tempfile
import unittest

import numpy as np

from pngcheck import read_png
from tnavcli import UsageErrors, run

try:
    from osgeo import gdal, osr
    gdal.UseExceptions()
    osr.UseExceptions()
except ImportError:  # Debian's python3-gdal: install-deps.sh installs it
    gdal = None

SIZE = ("--size", "320x200", "--view", "top", "--no-labels")


def meta(gpkg):
    with sqlite3.connect(gpkg) as db:
        return dict(db.execute("SELECT key, value FROM app_meta WHERE key IN ('terrain', 'imagery', 'terrain_heights')"))


def changed(a, b):
    """The fraction of pixels that differ between two PNGs of one size."""
    _, _, pa = read_png(a)
    _, _, pb = read_png(b)
    return float(np.mean(np.any(pa[:, :, :3] != pb[:, :, :3], axis=2)))


@unittest.skipIf(gdal is None, "python3-gdal is not installed")
class RememberedGround(unittest.TestCase, UsageErrors):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="tnav_ground_")
        cls.demo = os.path.join(cls.dir, "demo")
        run("demo", "--out", cls.demo, "--no-pictures")
        cls.gpkg = os.path.join(cls.demo, "demo.gpkg")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, True)

    def path(self, name):
        return os.path.join(self.dir, name)

    def copy(self, name):
        """A copy of the demo's folder (project and rasters), for a test that changes it."""
        folder = self.path(name)
        shutil.copytree(self.demo, folder)
        return folder

    def test_demo_remembers_its_rasters_relative_to_the_project(self):
        self.assertEqual(meta(self.gpkg), {"terrain": "demo-dem.tif", "imagery": "demo-imagery.tif",
                                           "terrain_heights": "geoid"})

    def test_demo_rasters_are_georeferenced_geotiffs_under_the_targets(self):
        dem = gdal.Open(os.path.join(self.demo, "demo-dem.tif"))
        self.assertEqual(dem.GetDriver().ShortName, "GTiff")
        self.assertEqual(dem.RasterCount, 1)
        self.assertEqual(dem.GetRasterBand(1).DataType, gdal.GDT_Float32)
        self.assertEqual(dem.GetSpatialRef().GetAuthorityCode(None), "4326")
        image = gdal.Open(os.path.join(self.demo, "demo-imagery.tif"))
        self.assertEqual(image.RasterCount, 3)
        self.assertEqual(image.GetRasterBand(1).DataType, gdal.GDT_Byte)
        self.assertGreater(float(np.std(image.ReadAsArray())), 5)  # a texture, not a flat colour
        # Each target lies on the ground: its height above EGM96 (PROJ) 1 m above the model's, to
        # within the smoothing of the surface through them (a few metres).
        wgs84 = osr.SpatialReference()
        wgs84.SetFromUserInput("EPSG:4979")
        wgs84.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        msl = osr.SpatialReference()
        msl.SetFromUserInput("EPSG:4326+5773")
        msl.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
        to_msl = osr.CoordinateTransformation(wgs84, msl)
        gt = dem.GetGeoTransform()
        heights = dem.GetRasterBand(1).ReadAsArray()
        targets = json.loads(run("targets", self.gpkg, "--json").stdout)
        self.assertGreater(len(targets), 5)
        for t in targets:
            _, _, height = to_msl.TransformPoint(t["lon"], t["lat"], t["h"])
            col = int((t["lon"] - gt[0]) / gt[1])
            row = int((t["lat"] - gt[3]) / gt[5])
            ground = float(heights[row, col])
            self.assertGreater(height - ground, 0, t["name"])
            self.assertLess(abs(height - ground - 1), 5, t["name"])
        # Hills: the model spans tens of metres, not a plane through the targets alone.
        self.assertGreater(float(heights.max() - heights.min()), 15)

    def test_second_snapshot_draws_the_remembered_rasters(self):
        folder = self.copy("remembered")
        gpkg = os.path.join(folder, "demo.gpkg")
        dem = os.path.join(folder, "demo-dem.tif")
        image = os.path.join(folder, "demo-imagery.tif")
        run("snapshot", gpkg, "-o", self.path("given.png"), "--terrain", dem, "--imagery", image, *SIZE)
        run("snapshot", gpkg, "-o", self.path("remembered.png"), *SIZE)
        run("snapshot", gpkg, "-o", self.path("bare.png"), "--no-terrain", "--no-imagery", *SIZE)
        run("snapshot", gpkg, "-o", self.path("flat.png"), "--no-terrain", *SIZE)
        # The remembered ground is the one given: the same pixels.
        self.assertEqual(changed(self.path("given.png"), self.path("remembered.png")), 0)
        # Without it most of the picture is the background and the grid instead of the image.
        self.assertGreater(changed(self.path("remembered.png"), self.path("bare.png")), 0.5)
        # The image alone lies flat: the relief's shading and the hills' outlines differ.
        self.assertGreater(changed(self.path("remembered.png"), self.path("flat.png")), 0.02)
        self.assertEqual(meta(gpkg)["terrain"], "demo-dem.tif")  # --no-terrain forgets nothing

    def test_a_moved_folder_keeps_its_rasters(self):
        folder = self.copy("moved")
        moved = self.path("elsewhere")
        os.rename(folder, moved)
        proc = run("snapshot", os.path.join(moved, "demo.gpkg"), "-o", self.path("moved.png"), *SIZE)
        self.assertNotIn("warning", proc.stderr)
        run("snapshot", self.gpkg, "-o", self.path("original.png"), *SIZE)
        self.assertEqual(changed(self.path("moved.png"), self.path("original.png")), 0)

    def test_a_new_raster_is_remembered_relative_to_the_project(self):
        folder = self.copy("replaced")
        gpkg = os.path.join(folder, "demo.gpkg")
        os.mkdir(os.path.join(folder, "rasters"))
        shutil.move(os.path.join(folder, "demo-imagery.tif"), os.path.join(folder, "rasters", "ortho.tif"))
        cwd = os.getcwd()
        try:
            os.chdir(os.path.join(folder, "rasters"))  # a path relative to the working folder
            run("snapshot", gpkg, "-o", self.path("replaced.png"), "--imagery", "ortho.tif", *SIZE)
        finally:
            os.chdir(cwd)
        self.assertEqual(meta(gpkg), {"terrain": "demo-dem.tif", "imagery": "rasters/ortho.tif",
                                      "terrain_heights": "geoid"})

    def test_merge_carries_the_rasters_rewritten_for_its_output(self):
        folder = self.copy("merged")
        os.mkdir(os.path.join(folder, "out"))
        out = os.path.join(folder, "out", "merged.gpkg")
        run("merge", out, os.path.join(folder, "demo.gpkg"))
        # The same rasters, now relative to the output's folder; the picture is the input's.
        self.assertEqual(meta(out), {"terrain": "../demo-dem.tif", "imagery": "../demo-imagery.tif",
                                     "terrain_heights": "geoid"})
        run("snapshot", out, "-o", self.path("merged.png"), *SIZE)
        run("snapshot", self.gpkg, "-o", self.path("merged-original.png"), *SIZE)
        self.assertEqual(changed(self.path("merged.png"), self.path("merged-original.png")), 0)
        # An output that remembers its own keeps them.
        other = os.path.join(folder, "out", "own.gpkg")
        run("new", other)
        with sqlite3.connect(other) as db:
            db.execute("INSERT OR REPLACE INTO app_meta (key, value) VALUES ('imagery', 'own.tif')")
        run("merge", other, os.path.join(folder, "demo.gpkg"))
        self.assertEqual(meta(other), {"imagery": "own.tif"})

    def test_a_missing_remembered_raster_is_a_warning(self):
        folder = self.copy("missing")
        gpkg = os.path.join(folder, "demo.gpkg")
        os.remove(os.path.join(folder, "demo-dem.tif"))
        proc = run("snapshot", gpkg, "-o", self.path("missing.png"), *SIZE)
        self.assertIn("tnav: warning: ", proc.stderr)
        self.assertIn(os.path.join(folder, "demo-dem.tif"), proc.stderr)
        self.assertIn("is not there", proc.stderr)
        # The image is still drawn (flat): the same picture as --no-terrain on the full folder.
        run("snapshot", self.gpkg, "-o", self.path("no_terrain.png"), "--no-terrain", *SIZE)
        self.assertEqual(changed(self.path("missing.png"), self.path("no_terrain.png")), 0)
        # The report goes on without it too.
        report = run("report", gpkg, "-o", self.path("missing.html"), "--size", "320x200")
        self.assertIn("demo-dem.tif", report.stderr)

    def test_no_terrain_with_terrain_is_a_usage_error(self):
        proc = run("snapshot", self.gpkg, "-o", self.path("x.png"), "--no-terrain", "--terrain",
                   os.path.join(self.demo, "demo-dem.tif"), check=False)
        self.assert_usage_error(proc, "--no-terrain and --terrain")
        self.assertFalse(os.path.exists(self.path("x.png")))


if __name__ == "__main__":
    unittest.main()
