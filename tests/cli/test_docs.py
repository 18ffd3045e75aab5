"""The documentation against the code: the NMEA sentence table of the user guide against what the
reader takes, links that resolve, a README a newcomer can read, and a repository that stands alone."""

import json
import os
import re
import subprocess
import tempfile
import unittest

from tnavcli import run

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
GUIDE = os.path.join(ROOT, "docs", "user-guide.md")
SAMPLE_LOG = os.path.join(ROOT, "resources", "sample-survey.nmea")


def section(text, heading):
    start = text.index(f"\n## {heading}\n")
    end = text.find("\n## ", start + 1)
    return text[start:end if end >= 0 else len(text)]


def nmea_checksum(body):
    x = 0
    for c in body:
        x ^= ord(c)
    return f"{x:02X}"


class Docs(unittest.TestCase):
    def counts(self, *lines):
        with tempfile.TemporaryDirectory() as tmp:
            log = os.path.join(tmp, "one.nmea")
            with open(log, "w", newline="") as f:
                f.write("".join(line + "\r\n" for line in lines))
            proc = run("nmea2csv", log, "-o", os.path.join(tmp, "one.csv"), "--json")
            return json.loads(proc.stdout.strip().splitlines()[-1])

    def test_the_nmea_table_is_what_the_reader_takes(self):
        with open(GUIDE) as f:
            table = section(f.read(), "Device streams")
        documented = re.findall(r"^\| `\$(?:--)?([A-Z]+)[,`]", table, re.M)
        self.assertEqual(sorted(documented), sorted(["GGA", "RMC", "GST", "HDT", "PASHR", "PLTIT", "PTNAV"]))
        with open(SAMPLE_LOG, errors="replace") as f:
            lines = [line.strip() for line in f if line.startswith("$")]
        def first(kind):
            return next(line for line in lines if re.match(rf"^\$(..)?{kind},", line)
                        and nmea_checksum(line[1:line.index("*")]) == line[line.index("*") + 1:].upper())

        # Each after a fix and a date (a sentence without a time of its own takes the stream's clock).
        context = [first("GGA"), first("RMC")]
        for kind in documented:
            counts = self.counts(*context, first(kind))
            self.assertEqual((counts["sentences"], counts["unknown"], counts["malformed"]), (3, 0, 0), kind)
        # A sentence the table does not list is counted as unknown, not read.
        for body in ("GPGSV,1,1,00", "GPVTG,,T,,M,0.0,N,0.0,K,N"):
            counts = self.counts(f"${body}*{nmea_checksum(body)}")
            self.assertEqual(counts["unknown"], 1, body)

    def test_links_resolve(self):
        docs = [os.path.join(ROOT, "README.md")] + [os.path.join(ROOT, "docs", f)
                                                    for f in os.listdir(os.path.join(ROOT, "docs"))]
        for doc in docs:
            with open(doc) as f:
                text = f.read()
            for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
                if re.match(r"^[a-z]+://", target):
                    continue
                path = os.path.normpath(os.path.join(os.path.dirname(doc), target))
                self.assertTrue(os.path.exists(path), f"{os.path.relpath(doc, ROOT)}: {target}")

    def test_the_readme_is_short(self):
        with open(os.path.join(ROOT, "README.md")) as f:
            self.assertLessEqual(len(f.read().splitlines()), 200)

    def test_the_repository_stands_alone(self):
        proc = subprocess.run(["git", "-C", ROOT, "grep", "-n", "-I", "-E", r"\.\./shared|DESIGN\.md|NOTES\.md",
                               "--", ".", ":!tests/cli/test_docs.py"], capture_output=True, text=True)
        if proc.returncode == 128:
            self.skipTest("not a git checkout")
        self.assertEqual(proc.stdout, "", "references to files outside the repository")


if __name__ == "__main__":
    unittest.main()
