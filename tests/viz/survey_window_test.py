#!/usr/bin/python3
"""tnav survey with its window (run under xvfb-run): a shot typed in the shell shows in the window.

The shell is driven through a pipe; `status` reports how many targets the window shows (asked on
the window's thread, after its timer drained the queue), and `snapshot` writes the window."""

import os
import shutil
import struct
import subprocess
import tempfile
import unittest

TNAV = os.environ.get("TNAV", "tnav")


class SurveyWindow(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="tnav_survey_window_")
        self.addCleanup(shutil.rmtree, self.dir, True)

    def test_a_typed_shot_shows_in_the_window(self):
        self.assertTrue(os.environ.get("DISPLAY"), "run under xvfb-run")
        gpkg = os.path.join(self.dir, "w.gpkg")
        png = os.path.join(self.dir, "w.png")
        subprocess.run([TNAV, "new", gpkg], check=True, capture_output=True, timeout=60)
        env = dict(os.environ, TNAV_HISTORY=os.devnull)
        child = subprocess.Popen([TNAV, "survey", gpkg, "--size", "640x480"], stdin=subprocess.PIPE,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, bufsize=1)

        def ask(command, until):
            child.stdin.write(command + "\n")
            child.stdin.flush()
            lines = []
            while True:
                line = child.stdout.readline()
                self.assertTrue(line, f"tnav survey ended while answering {command!r}: {lines}")
                lines.append(line)
                if until in line:
                    return "".join(lines)

        try:
            status = ask("status", "window:")
            if "window: none" in status:
                # No window: say why (tnav's warning on stderr names the display it could not open).
                _, err = child.communicate("quit\n", timeout=60)
                self.fail(f"tnav survey opened no window: {err.strip()}")
            self.assertIn("window: 0 targets shown", status)
            ask("observer 45,126,200 30 2", "observer at")
            ask("shoot 1000 mast", "shot mast stored")
            # The new shot is drawn with its label (the window's declutter kept it).
            self.assertIn("window: 1 targets shown; labels: mast", ask("status", "window:"))
            ask("shoot 120 -1 700", "shot T1 stored")
            ask("undo", "removed")
            ask("shoot 200 1 500 gate", "shot gate stored")
            self.assertIn("window: 2 targets shown; labels: gate, mast", ask("status", "window:"))
            # Reference points stay in the project through undos: their cubes and labels together.
            ask("reference R1 45.005,126.005,210", "reference R1 at")
            ask("sight R1 300", "sighting of reference R1 stored")
            ask("undo", "removed")
            ask("undo", "removed")
            self.assertIn("window: 1 targets shown; labels: R1, mast", ask("status", "window:"))
            self.assertIn("the window, 1 targets", ask(f"snapshot {png}", "wrote"))
            out, err = child.communicate("quit\n", timeout=60)
        finally:
            if child.poll() is None:
                child.kill()
                child.wait()
        self.assertEqual(child.returncode, 0, err)
        with open(png, "rb") as f:
            header = f.read(24)
        self.assertEqual(header[:8], b"\x89PNG\r\n\x1a\n")
        self.assertEqual(struct.unpack(">II", header[16:24]), (640, 480))

    def test_the_streams_health_shows_in_the_overlay(self):
        # The health `status` prints is the overlay's too (one function); the snapshot shows it.
        self.assertTrue(os.environ.get("DISPLAY"), "run under xvfb-run")
        here = os.path.dirname(os.path.abspath(__file__))
        log = os.path.join(here, "..", "..", "resources", "sample-survey.nmea")
        gpkg = os.path.join(self.dir, "h.gpkg")
        png = os.path.join(self.dir, "h.png")
        subprocess.run([TNAV, "new", gpkg], check=True, capture_output=True, timeout=60)
        env = dict(os.environ, TNAV_HISTORY=os.devnull)
        proc = subprocess.run([TNAV, "survey", gpkg, "--size", "1024x768", "--input", log],
                              input=f"stream wait\nstatus\nsnapshot {png}\nquit\n", capture_output=True,
                              text=True, env=env, timeout=120)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("  fix: quality 4 (RTK fixed), 14 satellites, HDOP 0.8\n", proc.stdout)
        self.assertIn("window: 8 targets shown; the stream's health in its overlay (8 lines); labels: ", proc.stdout)
        self.assertIn("wrote", proc.stdout)
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")


if __name__ == "__main__":
    unittest.main(verbosity=2)
