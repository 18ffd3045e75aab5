"""Writes a synthetic height model and image around the demo session (45 N 126 E) for the ground
rendering tests: DEM.tif, hills in geographic coordinates with heights above EGM96; IMAGE.tif, fields
and a road in UTM 52N (another CRS, so that both are reprojected). Deterministic.

    python3 make_ground.py DEM.tif IMAGE.tif"""

import math
import sys

import numpy as np
from osgeo import gdal, osr

gdal.UseExceptions()


def srs(code):
    s = osr.SpatialReference()
    s.SetFromUserInput(code)
    return s.ExportToWkt()


def dem(path):
    w, h = 240, 200
    lon0, lat0, lon1, lat1 = 125.985, 44.99, 126.015, 45.012
    x = np.linspace(lon0, lon1, w)
    y = np.linspace(lat1, lat0, h)
    lon, lat = np.meshgrid(x, y)
    e = (lon - 126.0) * 78700.0
    n = (lat - 45.0) * 111130.0
    height = (160.0 + 30.0 * np.exp(-((e - 300) ** 2 + (n - 700) ** 2) / 2.0e5)
              + 18.0 * np.sin(e / 260.0) * np.cos(n / 340.0) + 0.01 * n)
    ds = gdal.GetDriverByName("GTiff").Create(path, w, h, 1, gdal.GDT_Float32)
    ds.SetGeoTransform((lon0, (lon1 - lon0) / w, 0, lat1, 0, -(lat1 - lat0) / h))
    ds.SetProjection(srs("EPSG:4326"))
    ds.GetRasterBand(1).WriteArray(height.astype(np.float32))
    ds.GetRasterBand(1).SetNoDataValue(-9999)
    ds = None


def image(path):
    w, h = 512, 512
    e0, n0, size = 262500.0, 4985200.0, 3600.0  # UTM 52N around the demo's origin
    col, row = np.meshgrid(np.arange(w), np.arange(h))
    fx = (col // 48 + row // 40) % 4
    palette = np.array([[96, 140, 70], [150, 170, 90], [120, 110, 70], [70, 110, 60]], dtype=np.uint8)
    rgb = palette[fx]
    road = np.abs((col - w / 2) * 0.6 + (row - h / 2) * 0.8) < 4
    rgb[road] = [200, 200, 190]
    water = (col - 380) ** 2 + (row - 120) ** 2 < 40 ** 2
    rgb[water] = [50, 90, 160]
    ds = gdal.GetDriverByName("GTiff").Create(path, w, h, 3, gdal.GDT_Byte)
    ds.SetGeoTransform((e0, size / w, 0, n0 + size, 0, -size / h))
    ds.SetProjection(srs("EPSG:32652"))
    for b in range(3):
        ds.GetRasterBand(b + 1).WriteArray(rgb[:, :, b])
    ds = None


if __name__ == "__main__":
    dem(sys.argv[1])
    image(sys.argv[2])
