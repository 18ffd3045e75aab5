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
