"""Cursor-on-Target as TAK clients take it: `export --format cot -o OUT.zip` is a TAK data package
read back as a consumer written to the data-package rules reads it (the manifest's literal
`<MissionPackageManifest` and `version="2"`, its Configuration uid and name, one Content per
entry carrying the uid that is the first `uid=` of the entry), `-o DIR` a directory of the same
documents; every document is one `<event>` that xmllint validates against tests/data/cot/event.xsd;
one uid per named target, the RFC 4122 name-based UUID of `tnav:PROJECT/NAME` (python's uuid5),
so stable across exports; moving targets carry `<track course speed>` of their latest track
epoch."""

import json
import os
import re
import subprocess
import tempfile
import unittest
import uuid
import xml.etree.ElementTree as ET
import zipfile

from tnavcli import run

HERE = os.path.dirname(os.path.abspath(__file__))
SCHEMA = os.path.join(HERE, "..", "data", "cot", "event.xsd")


def xmllint_valid(path):
    proc = subprocess.run(["xmllint", "--noout", "--schema", SCHEMA, path], capture_output=True, text=True)
    return proc.returncode == 0, proc.stderr


class Cot(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        run("demo", "--out", os.path.join(cls.tmp.name, "demo"), "--no-pictures")
        cls.gpkg = os.path.join(cls.tmp.name, "demo", "demo.gpkg")
        cls.targets = json.loads(run("targets", cls.gpkg, "--json").stdout)
        cls.project = "tnav demo"  # the demo's title (tnav new --name)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def uid(self, name):
        return str(uuid.uuid5(uuid.NAMESPACE_URL, f"tnav:{self.project}/{name}"))

    def check_event(self, path, text):
        ok, errors = xmllint_valid(path)
        self.assertTrue(ok, f"{path}: {errors}")
        self.assertEqual(text.count("<event"), 1)
        root = ET.fromstring(text.encode("utf-8"))
        self.assertEqual(root.tag, "event")
        return root

    def read_package(self, path):
        """The package as a data-package consumer reads it: {uid: (entry name, document text)}."""
        with zipfile.ZipFile(path) as z:
            self.assertIsNone(z.testzip())
            names = z.namelist()
            self.assertIn("MANIFEST/manifest.xml", names)
            manifest = z.read("MANIFEST/manifest.xml").decode("utf-8")
            self.assertIn("<MissionPackageManifest", manifest)
            self.assertIn('version="2"', manifest)
            root = ET.fromstring(manifest.encode("utf-8"))
            config = {p.get("name"): p.get("value") for p in root.findall("Configuration/Parameter")}
            self.assertEqual(config["uid"], str(uuid.uuid5(uuid.NAMESPACE_URL, f"tnav:{self.project}/")))
            self.assertTrue(config["name"])
            events = {}
            contents = root.findall("Contents/Content")
            for c in contents:
                entry = c.get("zipEntry")
                self.assertIn(entry, names)
                self.assertTrue(entry.endswith(".cot"))
                params = c.findall("Parameter")
                self.assertEqual([p.get("name") for p in params], ["uid"])  # one Parameter per Content
                text = z.read(entry).decode("utf-8")
                # The uid a consumer takes: the first uid= of the file.
                first_uid = re.search(r'uid="([^"]*)"', text).group(1)
                self.assertEqual(first_uid, params[0].get("value"))
                self.assertEqual(entry, f"{first_uid}/{first_uid}.cot")
                self.assertNotIn(first_uid, events)
                events[first_uid] = (entry, text)
            self.assertEqual(sorted(names), sorted(["MANIFEST/manifest.xml"] + [e for e, _ in events.values()]))
            return events

    def test_the_data_package(self):
        out = self.path("targets.zip")
        proc = run("export", self.gpkg, "--format", "cot", "-o", out)
        self.assertIn(f"wrote {len(self.targets)} targets", proc.stdout)
        events = self.read_package(out)
        self.assertEqual(len(events), len(self.targets))
        moving = 0
        with tempfile.TemporaryDirectory() as tmp:
            for t in self.targets:
                uid = self.uid(t["name"])
                self.assertIn(uid, events, t["name"])
                entry, text = events[uid]
                path = os.path.join(tmp, f"{uid}.cot")
                with open(path, "w") as f:
                    f.write(text)
                e = self.check_event(path, text)
                self.assertEqual((e.get("version"), e.get("type"), e.get("how")), ("2.0", "a-u-G", "m-l"))
                self.assertEqual(e.get("time"), t["time"])
                p = e.find("point")
                self.assertEqual(float(p.get("lat")), t["lat"])
                self.assertEqual(float(p.get("lon")), t["lon"])
                self.assertEqual(float(p.get("hae")), t["h"])
                self.assertEqual(float(p.get("ce")), t["ce90"])
                self.assertEqual(float(p.get("le")), t["le90"])
                self.assertEqual(e.find("detail/contact").get("callsign"), t["name"])
                self.assertIn("ce is the CE90 and le the LE90", e.find("detail/remarks").text)
                track = e.find("detail/track")
                if t.get("motion") == "moving":
                    moving += 1
                    last = json.loads(run("targets", self.gpkg, "--track", t["name"], "--json").stdout)["smoothed"][-1]
                    self.assertEqual(last["time"], t["time"])  # the latest fix is the event's
                    self.assertAlmostEqual(float(track.get("course")), last["course"] % 360.0, delta=1e-9)
                    self.assertAlmostEqual(float(track.get("speed")), last["speed"], delta=1e-12)
                else:
                    self.assertIsNone(track, t["name"])
        self.assertEqual(moving, 1)  # the demo's M1

    def test_a_directory_of_the_same_events_and_stable_uids(self):
        run("export", self.gpkg, "--format", "cot", "-o", self.path("pkg.zip"))
        package = self.read_package(self.path("pkg.zip"))
        out = self.path("cot-dir")
        run("export", self.gpkg, "--format", "cot", "-o", out)
        files = sorted(os.listdir(out))
        self.assertEqual(files, sorted(f"{u}.cot" for u in package))
        for name in files:
            with open(os.path.join(out, name)) as f:
                text = f.read()
            self.check_event(os.path.join(out, name), text)
            self.assertEqual(text, package[name[:-4]][1])
        # Again, into the existing directory and as a second package: the same uids and bytes.
        run("export", self.gpkg, "--format", "cot", "-o", out)
        self.assertEqual(sorted(os.listdir(out)), files)
        run("export", self.gpkg, "--format", "cot", "-o", self.path("again.zip"))
        with open(self.path("pkg.zip"), "rb") as a, open(self.path("again.zip"), "rb") as b:
            self.assertEqual(a.read(), b.read())
        # One session alone: the same uid for the same target.
        session = json.loads(run("sessions", self.gpkg, "--json").stdout)[0]["name"]
        run("export", self.gpkg, "--session", session, "--format", "cot", "-o", self.path("one.zip"))
        self.assertTrue(set(self.read_package(self.path("one.zip"))) <= set(package))

    def test_refusals(self):
        proc = run("export", self.gpkg, "--format", "cot", "--shots", "-o", self.path("shots.zip"), check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("--shots", proc.stderr)
        self.assertFalse(os.path.exists(self.path("shots.zip")))
        afile = self.path("afile")
        with open(afile, "w") as f:
            f.write("keep")
        proc = run("export", self.gpkg, "--format", "cot", "-o", afile, check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn("not a directory", proc.stderr)
        with open(afile) as f:
            self.assertEqual(f.read(), "keep")

    def test_the_schema_can_fail(self):
        good = ('<event version="2.0" uid="x" type="a-u-G" how="m-l" time="2024-01-01T00:00:00Z" '
                'start="2024-01-01T00:00:00Z" stale="2024-01-02T00:00:00Z"><point lat="45" lon="126" hae="1" '
                'ce="1" le="1"/><detail><anything a="b"/></detail></event>')
        bad = {
            "the old wrapper": f"<events>{good}</events>",
            "NaN": good.replace('lat="45"', 'lat="NaN"'),
            "an exponent": good.replace('hae="1"', 'hae="1e7"'),
            "no how": good.replace(' how="m-l"', ""),
            "no point": re.sub(r"<point[^>]*/>", "", good),
            "lat out of range": good.replace('lat="45"', 'lat="91"'),
        }
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "e.cot")
            with open(path, "w") as f:
                f.write(good)
            self.assertTrue(xmllint_valid(path)[0])
            for what, text in bad.items():
                with open(path, "w") as f:
                    f.write(text)
                self.assertFalse(xmllint_valid(path)[0], what)


if __name__ == "__main__":
    unittest.main()
