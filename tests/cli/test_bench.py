"""tnav bench: the JSON keys of issue 7 exactly, sane figures, the table with its ratios and the
pymap3d row where Debian's python3-pymap3d is installed; small N so that it is fast."""

import math
import subprocess
import unittest

from tnavcli import run, run_json

N = 3000


def pymap3d_installed():
    proc = subprocess.run(["/usr/bin/python3", "-c", "import pymap3d, numpy"], capture_output=True)
    return proc.returncode == 0


class Bench(unittest.TestCase):
    def test_json_has_exactly_the_keys_of_the_issue(self):
        j = run_json("bench", "--n", N)
        self.assertEqual(list(j), ["n", "kernel_obs_per_s", "scalar_obs_per_s", "geographiclib_obs_per_s",
                                   "covariance_obs_per_s", "max_error_vs_geographiclib_m"])
        self.assertEqual(j["n"], N)
        self.assertEqual(list(j["kernel_obs_per_s"]), ["1", "2"])
        for rate in [*j["kernel_obs_per_s"].values(), j["scalar_obs_per_s"], j["geographiclib_obs_per_s"],
                     j["covariance_obs_per_s"]]:
            self.assertTrue(math.isfinite(rate) and rate > 0, j)
        # The accuracy bound of batch.hpp, on these observations.
        self.assertLessEqual(j["max_error_vs_geographiclib_m"], 1e-8)

    def test_table_prints_the_method_and_the_ratios(self):
        out = run("bench", "--n", N).stdout
        self.assertIn("method:", out)
        self.assertIn("vs GLib", out)
        self.assertIn("tnav kernel", out)
        self.assertIn("2 threads", out)
        self.assertIn("scalar fallback", out)
        self.assertIn("GeographicLib LocalCartesian", out)
        self.assertIn("thread scaling 1 -> 2:", out)
        self.assertIn("max difference from GeographicLib:", out)
        if pymap3d_installed():
            self.assertIn("aer2geodetic", out)
            self.assertNotIn("pymap3d: not measured", out)
        else:
            self.assertIn("pymap3d: not measured", out)

    def test_bad_n_is_a_usage_error(self):
        for bad in ["0", "-5", "2.5", "abc"]:
            proc = run("bench", "--n", bad, check=False)
            self.assertEqual(proc.returncode, 2, proc.stderr)
            self.assertTrue(proc.stderr.startswith("tnav: error: --n: "), proc.stderr)


if __name__ == "__main__":
    unittest.main()
