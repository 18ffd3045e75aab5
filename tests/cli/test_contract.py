"""The command-line contract (docs/developer-guide.md): forms, JSON keys, values, negative numbers."""

import math
import re
import unittest

from tnavcli import position, run, run_json

A = 6378137.0


class Version(unittest.TestCase):
    def test_version(self):
        out = run("--version").stdout
        self.assertRegex(out, r"^tnav \d+\.\d+\.\d+\n$")

    def test_help_of_every_subcommand(self):
        for sub, options in {"locate": ["--observer", "--heading", "--pitch", "--range", "--json"],
                             "inverse": ["--from", "--to", "--json"]}.items():
            out = run(sub, "--help").stdout
            for option in options:
                self.assertIn(option, out, f"tnav {sub} --help")

    def test_top_level_help_lists_subcommands(self):
        out = run("--help").stdout
        # The contract's session commands: each must exist and answer --help.
        for sub in ("locate", "inverse", "new", "import", "calibrate", "sessions", "targets", "measure", "export",
                    "snapshot", "view", "survey", "simulate", "demo"):
            self.assertRegex(out, rf"(?m)^\s+{sub}\b", f"tnav --help lists {sub}")
            self.assertEqual(run(sub, "--help").returncode, 0, sub)
        for sub, options in {"calibrate": ["--session", "--method", "--estimate", "--json"],
                             "targets": ["--session", "--raw", "--json"], "measure": ["--session", "--json"],
                             "import": ["--references", "--session"], "demo": ["--out"],
                             "survey": ["--input", "--session"]}.items():
            help_text = run(sub, "--help").stdout
            for option in options:
                self.assertIn(option, help_text, f"tnav {sub} --help")


class Locate(unittest.TestCase):
    def test_json_keys_and_shapes(self):
        j = run_json("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1000")
        for key in ("lat", "lon", "h"):
            self.assertIsInstance(j[key], float)
        self.assertEqual(len(j["ecef"]), 3)
        self.assertEqual(len(j["enu"]), 3)
        # enu is the line of sight d [cos p sin H, cos p cos H, sin p] from the observer.
        p, h = math.radians(2), math.radians(30)
        expected = [1000 * math.cos(p) * math.sin(h), 1000 * math.cos(p) * math.cos(h), 1000 * math.sin(p)]
        for got, want in zip(j["enu"], expected):
            self.assertAlmostEqual(got, want, delta=1e-9)
        self.assertEqual(j["utm"]["zone"], "52N")
        self.assertRegex(j["mgrs"], r"^52T[A-Z]{2}\d{10}$")

    def test_uncertainty_of_the_paper_model(self):
        j = run_json("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1000")
        u = j["uncertainty"]
        # Heading 0.2 deg at 1 km is 3.49 m across the line of sight: the largest semi-axis.
        self.assertAlmostEqual(u["ellipsoid_1sigma"]["semi_axes_m"][0], 1000 * math.radians(0.2) * math.cos(math.radians(2)), delta=0.01)
        # Vertical: pitch 0.1 deg at 1 km (d cos p dp) and the range's 1.5 m times sin p.
        p = math.radians(2)
        self.assertAlmostEqual(u["sigma_enu_m"][2], math.hypot(1000 * math.cos(p) * math.radians(0.1), 1.5 * math.sin(p)), delta=1e-9)
        self.assertAlmostEqual(u["le90_m"], 1.6448536269514722 * u["sigma_enu_m"][2], delta=1e-9)
        for key in ("cep50_m", "ce90_m", "sep50_m", "sep90_m"):
            self.assertGreater(u[key], 0)
        self.assertGreater(u["ce90_m"], u["cep50_m"])
        self.assertEqual(u["sensor_model"]["heading_deg"]["bias"], 0.2)

    def test_sensor_options(self):
        base = ["locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1000"]
        zero = run_json(*base, "--sensor", "zero")["uncertainty"]
        self.assertEqual(zero["ce90_m"], 0)
        only_range = run_json(*base, "--sensor", "zero", "--sigma-range", "0.02,0.15%")["uncertainty"]
        # Range error along the line of sight: sqrt(0.02^2 + 1.5^2) in 3D.
        total = math.sqrt(sum(x * x for x in only_range["sigma_enu_m"]))
        self.assertAlmostEqual(total, math.hypot(0.02, 1.5), delta=1e-9)
        bad = run(*base, "--sigma-heading", "-1", check=False)
        self.assertEqual(bad.returncode, 2)
        self.assertIn("--sigma-heading", bad.stderr)

    def test_hand_worked_equator(self):
        # Due east, level, 1 km from (0, 0, 0): ECEF (a, 1000, 0).
        j = run_json("locate", "--observer", "0,0,0", "--heading", "90", "--pitch", "0", "--range", "1000")
        self.assertAlmostEqual(j["ecef"][0], A, delta=1e-6)
        self.assertAlmostEqual(j["ecef"][1], 1000, delta=1e-6)
        self.assertAlmostEqual(j["ecef"][2], 0, delta=1e-6)
        self.assertAlmostEqual(j["lat"], 0, delta=1e-12)
        self.assertAlmostEqual(j["lon"], math.degrees(math.atan2(1000, A)), delta=1e-12)
        self.assertAlmostEqual(j["h"], math.hypot(A, 1000) - A, delta=1e-6)

    def test_negative_values_parse_as_values(self):
        forms = [
            ["--observer", "-33.9,151.2,20", "--heading", "-10", "--pitch", "-2.5", "--range", "500"],
            ["--observer=-33.9,151.2,20", "--heading=-10", "--pitch=-2.5", "--range=500"],
            ["--pitch", "-2.5", "--range", "500", "--heading", "350", "--observer", "-33.9,151.2,20"],
        ]
        results = [run_json("locate", *f) for f in forms]
        for r in results[1:]:
            for key in ("lat", "lon", "h"):
                self.assertAlmostEqual(r[key], results[0][key], delta=1e-12)
        self.assertLess(results[0]["enu"][2], 0)  # pitch -2.5 looks down
        self.assertLess(results[0]["lat"], -33.9 + 0.01)

    def test_table_has_the_same_facts(self):
        args = ["locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1000"]
        j = run_json(*args)
        table = run(*args).stdout
        lat = float(re.search(r"^\s*lat\s+(\S+) deg", table, re.M).group(1))
        h = float(re.search(r"^\s*h\s+(\S+) m", table, re.M).group(1))
        self.assertAlmostEqual(lat, j["lat"], delta=1e-9)
        self.assertAlmostEqual(h, j["h"], delta=1e-6)
        self.assertIn(j["mgrs"], table)

    def test_round_trip_digits(self):
        out = run("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2", "--range", "1000",
                  "--json").stdout
        lat_text = re.search(r'"lat":([-0-9.e]+)', out).group(1)
        self.assertGreaterEqual(len(lat_text.split(".")[1]), 12)


class Inverse(unittest.TestCase):
    def test_json_keys_and_equator_values(self):
        j = run_json("inverse", "--from", "0,10,0", "--to", "0,11,5")
        self.assertEqual(set(j), {"slant_range", "horizontal_range", "height_difference", "azimuth", "elevation"})
        self.assertAlmostEqual(j["horizontal_range"], A * math.pi / 180, delta=1e-6)
        self.assertAlmostEqual(j["height_difference"], 5, delta=1e-12)
        self.assertAlmostEqual(j["azimuth"], 90, delta=1e-9)

    def test_signed_height_difference(self):
        j = run_json("inverse", "--from", "45,126,250", "--to", "45.001,126,200")
        self.assertEqual(j["height_difference"], -50)
        self.assertLess(j["elevation"], 0)

    def test_inverse_inverts_locate(self):
        obs = "-33.9,151.2,20"
        t = run_json("locate", "--observer", obs, "--heading", "300", "--pitch", "-1.5", "--range", "750")
        j = run_json("inverse", "--from", obs, "--to", position(t["lat"], t["lon"], t["h"]))
        self.assertAlmostEqual(j["slant_range"], 750, delta=1e-6)
        self.assertAlmostEqual(j["azimuth"], 300, delta=1e-8)
        self.assertAlmostEqual(j["elevation"], -1.5, delta=1e-8)

    def test_azimuth_in_range(self):
        j = run_json("inverse", "--from", "10,20,0", "--to", "10.01,19.99999999,0")
        self.assertGreaterEqual(j["azimuth"], 0)
        self.assertLess(j["azimuth"], 360)
        self.assertGreater(j["azimuth"], 359)


if __name__ == "__main__":
    unittest.main()
