"""tnav against an independent implementation: Debian's python3-pymap3d (aer2geodetic,
geodetic2aer), agreeing within 1 mm and 1e-7 deg."""

import os
import random
import unittest

from tnavcli import position, run_json

try:
    import pymap3d
except ImportError:  # pragma: no cover - the install script provides python3-pymap3d
    pymap3d = None

# 150 random geometries; the sanitizer run (whose every process start costs most of a second)
# asks the same two questions of 25 (still drawing near the poles and the antimeridian).
CASES = int(os.environ.get("TNAV_PYMAP3D_CASES", "150"))


def cases(seed):
    rng = random.Random(seed)
    for i in range(CASES):
        # Poles, the antimeridian, and heights from -100 m to 10 km among the draws.
        lat = rng.choice([rng.uniform(-89.9, 89.9), rng.uniform(89.0, 89.999), rng.uniform(-89.999, -89.0)])
        lon = rng.choice([rng.uniform(-180, 180), rng.uniform(179.9, 180), rng.uniform(-180, -179.9)])
        yield (lat, lon, rng.uniform(-100, 10000), rng.uniform(0, 360), rng.uniform(-89.9, 89.9),
               rng.uniform(1, 5000))


@unittest.skipIf(pymap3d is None, "python3-pymap3d is not installed")
class AgainstPymap3d(unittest.TestCase):
    def test_locate_matches_aer2geodetic(self):
        for lat0, lon0, h0, az, el, rng in cases(1):
            j = run_json("locate", "--observer", position(lat0, lon0, h0), "--heading", repr(az),
                         "--pitch", repr(el), "--range", repr(rng))
            lat, lon, h = pymap3d.aer2geodetic(az, el, rng, lat0, lon0, h0)
            msg = f"observer {lat0},{lon0},{h0} az {az} el {el} range {rng}"
            self.assertAlmostEqual(j["lat"], lat, delta=1e-7, msg=msg)
            self.assertAlmostEqual((j["lon"] - lon + 180) % 360 - 180, 0, delta=1e-7, msg=msg)
            self.assertAlmostEqual(j["h"], h, delta=1e-3, msg=msg)

    def test_inverse_matches_geodetic2aer(self):
        for lat0, lon0, h0, az, el, rng in cases(2):
            lat, lon, h = pymap3d.aer2geodetic(az, el, rng, lat0, lon0, h0)
            j = run_json("inverse", "--from", position(lat0, lon0, h0), "--to", position(lat, lon, h))
            paz, pel, prange = pymap3d.geodetic2aer(lat, lon, h, lat0, lon0, h0)
            msg = f"from {lat0},{lon0},{h0} to {lat},{lon},{h}"
            self.assertAlmostEqual((j["azimuth"] - paz + 180) % 360 - 180, 0, delta=1e-7, msg=msg)
            self.assertAlmostEqual(j["elevation"], pel, delta=1e-7, msg=msg)
            self.assertAlmostEqual(j["slant_range"], prange, delta=1e-3, msg=msg)
            self.assertAlmostEqual(j["height_difference"], h - h0, delta=1e-3, msg=msg)


if __name__ == "__main__":
    unittest.main()
