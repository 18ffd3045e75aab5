"""Runs the tnav executable named by $TNAV for the CLI tests."""

import json
import os
import subprocess

TNAV = os.environ.get("TNAV", "tnav")


def run(*args, check=True):
    """Runs tnav with args; returns the CompletedProcess (text)."""
    proc = subprocess.run([TNAV, *map(str, args)], capture_output=True, text=True, timeout=60)
    if check and proc.returncode != 0:
        raise AssertionError(f"tnav {' '.join(map(str, args))} exited {proc.returncode}: {proc.stderr}")
    return proc


def run_json(*args):
    return json.loads(run(*args, "--json").stdout)


def position(lat, lon, h):
    return f"{lat!r},{lon!r},{h!r}"


class UsageErrors:
    """A TestCase mixin: a usage error exits 2 with nothing on stdout and one line on stderr,
    `tnav: error: ...`, holding every fragment."""

    def assert_usage_error(self, proc, *fragments):
        self.assertEqual(proc.returncode, 2, proc.stderr)
        self.assertEqual(proc.stdout, "")
        lines = proc.stderr.splitlines()
        self.assertEqual(len(lines), 1, proc.stderr)
        self.assertTrue(lines[0].startswith("tnav: error: "), lines[0])
        for fragment in fragments:
            self.assertIn(fragment, lines[0])
