"""Bad input: one line on stderr naming the option, the value and what was expected; exit 2 for
usage errors; never a crash, never a NaN in the output."""

import unittest

from tnavcli import run, UsageErrors

GOOD = {"--observer": "45,126,200", "--heading": "30", "--pitch": "2", "--range": "1000"}


def locate_with(**changes):
    args = dict(GOOD)
    for key, value in changes.items():
        option = "--" + key
        if value is None:
            del args[option]
        else:
            args[option] = value
    flat = ["locate"]
    for option, value in args.items():
        flat += [option, value]
    return run(*flat, check=False)


class Errors(UsageErrors, unittest.TestCase):
    def test_not_a_number(self):
        self.assert_usage_error(locate_with(pitch="abc"), "--pitch", "'abc'", "not a number")
        self.assert_usage_error(locate_with(range="1,5"), "--range", "'1,5'", "not a number")
        self.assert_usage_error(locate_with(heading="nan"), "--heading", "'nan'")
        self.assert_usage_error(locate_with(range="inf"), "--range", "'inf'")

    def test_latitude_out_of_range(self):
        self.assert_usage_error(locate_with(observer="90.5,126,0"), "--observer", "90.5", "[-90, 90]")

    def test_longitude_out_of_range(self):
        self.assert_usage_error(locate_with(observer="45,360,0"), "--observer", "360", "[-180, 360)")
        self.assert_usage_error(locate_with(observer="45,-180.5,0"), "--observer", "-180.5", "[-180, 360)")

    def test_longitude_range_edges_accepted(self):
        self.assertEqual(locate_with(observer="45,-180,0").returncode, 0)
        self.assertEqual(locate_with(observer="45,359.999,0").returncode, 0)

    def test_bad_position_shape(self):
        self.assert_usage_error(locate_with(observer="45,126"), "--observer", "'45,126'", "LAT,LON,H")

    def test_pitch_out_of_range(self):
        self.assert_usage_error(locate_with(pitch="95"), "--pitch", "'95'", "[-90, 90]")
        self.assert_usage_error(locate_with(pitch="-90.1"), "--pitch", "'-90.1'", "[-90, 90]")

    def test_range_not_positive(self):
        self.assert_usage_error(locate_with(range="0"), "--range", "'0'", "> 0")
        self.assert_usage_error(locate_with(range="-5"), "--range", "'-5'", "> 0")

    def test_missing_option(self):
        self.assert_usage_error(locate_with(range=None), "--range", "required")
        self.assert_usage_error(run("inverse", "--from", "1,2,3", check=False), "--to", "required")

    def test_no_or_unknown_subcommand(self):
        self.assertEqual(run(check=False).returncode, 2)
        self.assert_usage_error(run("teleport", check=False), "teleport")

    def test_inverse_bad_point(self):
        self.assert_usage_error(run("inverse", "--from", "1,2,x", "--to", "1,2,3", check=False), "--from", "height")

    def test_no_nan_ever(self):
        for pitch in ("90", "-90"):
            proc = locate_with(pitch=pitch)
            self.assertEqual(proc.returncode, 0)
            self.assertNotIn("nan", proc.stdout.lower())
        proc = run("locate", "--observer", "90,0,0", "--heading", "0", "--pitch", "90", "--range", "5", "--json")
        self.assertNotIn("nan", proc.stdout.lower())


if __name__ == "__main__":
    unittest.main()
