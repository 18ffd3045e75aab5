"""tnav installed like any tool: `cmake --install BUILD --prefix P` into a temporary prefix gives
P/bin/tnav that runs from there, one man page per subcommand that says what its --help says, the
README's example files; and every example command of the README and the user guide, run as written
with the installed binary on PATH, exits 0 (the ones that need a device, a window or a file the
docs only imagine are listed in SKIPPED, with the reason)."""

import os
import re
import shutil
import subprocess
import tempfile
import unittest

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
BUILD = os.environ.get("TNAV_BUILD_DIR", os.path.join(ROOT, "build", "release"))
CMAKE = os.environ.get("CMAKE", "cmake")

# Example commands that are not run, with the reason (each must still be in the docs: see
# test_the_skipped_examples_are_in_the_docs).
SKIPPED = {
    "tnav import demo.gpkg survey.csv --references ref.csv --session morning":
        "survey.csv and ref.csv stand for the user's own files",
    "tnav targets demo.gpkg": "demo.gpkg stands for a project with the user's own targets T1, T2, T3",
    "tnav measure demo.gpkg T1 T3": "demo.gpkg's T1 and T3 are the user's own targets",
    "tnav delete demo.gpkg T2": "demo.gpkg's T2 is the user's own target",
    "tnav delete demo.gpkg --observation 2 --note \"beam on the fence\"": "demo.gpkg's observation 2 is the user's own",
    "tnav targets demo.gpkg --shots": "demo.gpkg's shots are the user's own",
    "tnav restore demo.gpkg T2": "demo.gpkg's T2 is the user's own target",
    "tnav export demo.gpkg --format csv -o demo.gpkg": "shows a refusal (it exits non-zero on purpose)",
    "tnav export demo.gpkg --format csv -o /tmp": "shows a refusal (it exits non-zero on purpose)",
    "tnav measure big.gpkg --all": "big.gpkg is the million-target project of the section on scale",
    "tnav snapshot big.gpkg -o big.png": "big.gpkg is the million-target project of the section on scale",
    "tnav snapshot tests/viz/data/demo_session.csv -o demo.png -v": "a file of the source tree's tests, not installed",
    "tnav nmea2csv /dev/ttyUSB0 --baud 4800 -o -": "needs a serial device",
    "tnav repair demo.gpkg -o fixed.gpkg": "demo.gpkg there is a file holding a trigger tnav did not make",
    "tnav import survey.gpkg obs.csv --references ref-utm.csv --references-crs EPSG:32652+5773":
        "obs.csv and ref-utm.csv stand for the user's own files (cli.crs runs the same with real ones)",
    "tnav merge team.gpkg unitA.gpkg unitB.gpkg": "unitA.gpkg and unitB.gpkg stand for field units' files (cli.merge)",
    "tnav merge team.gpkg unitA.gpkg": "unitA.gpkg stands for a field unit's file (cli.merge)",
    "tnav push survey.gpkg \"PG:host=/run/postgresql dbname=survey\"":
        "needs a PostgreSQL server with PostGIS (cli.pg starts a throwaway one)",
    "tnav pull \"PG:host=/run/postgresql dbname=survey\" back.gpkg --session example-observations":
        "needs a PostgreSQL server with PostGIS (cli.pg starts a throwaway one)",
}


def examples(doc):
    """The example commands of a Markdown file: the lines of its fenced blocks that start with
    `tnav ` or `$ tnav `, continuation lines joined, a trailing comment dropped."""
    with open(os.path.join(ROOT, doc)) as f:
        text = f.read()
    out = []
    for block in re.findall(r"^```[^\n]*\n(.*?)^```", text, re.M | re.S):
        lines = block.split("\n")
        i = 0
        while i < len(lines):
            line = lines[i][2:] if lines[i].startswith("$ ") else lines[i]
            if line.startswith("tnav "):
                while line.endswith("\\") and i + 1 < len(lines):
                    i += 1
                    line = line[:-1].rstrip() + " " + lines[i].strip()
                out.append(re.sub(r"\s+#.*$", "", line).strip())
            i += 1
    return out


def is_synopsis(command):
    """A command's synopsis, not an example: optional parts in brackets, alternatives, placeholders."""
    return "[" in command or "|" in command or re.search(r"\b(FILE|OBS|LOG|DIR|OUT|LAT|DEG)\b", command) is not None


class Installed(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.prefix = os.path.join(cls.tmp.name, "prefix")
        subprocess.run([CMAKE, "--install", BUILD, "--prefix", cls.prefix], check=True, capture_output=True, text=True)
        cls.tnav = os.path.join(cls.prefix, "bin", "tnav")
        cls.env = {**os.environ, "PATH": os.path.join(cls.prefix, "bin") + os.pathsep + os.environ.get("PATH", ""),
                   "LIBGL_ALWAYS_SOFTWARE": "1"}
        cls.env.pop("TNAV", None)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def run_installed(self, *args, cwd=None):
        return subprocess.run([self.tnav, *args], capture_output=True, text=True, check=True, cwd=cwd or self.tmp.name,
                              env=self.env, timeout=120)

    def subcommands(self):
        text = self.run_installed("--help").stdout
        listing = text[text.index("\nSubcommands:\n"):]
        return re.findall(r"^  (\S+)", listing, re.M)

    def test_the_binary_runs_from_the_prefix(self):
        self.assertTrue(os.access(self.tnav, os.X_OK))
        built = subprocess.run([os.path.join(BUILD, "app", "tnav"), "--version"], capture_output=True, text=True, check=True)
        self.assertEqual(self.run_installed("--version").stdout, built.stdout)
        self.assertRegex(built.stdout, r"^tnav \d+\.\d+\.\d+\n$")
        # It reads nothing of the build or source tree: a run from elsewhere computes the same.
        out = self.run_installed("locate", "--observer", "45,126,200", "--heading", "30", "--pitch", "2",
                                 "--range", "1000", "--json", cwd="/")
        self.assertIn('"lat"', out.stdout)

    def test_one_man_page_per_subcommand_from_its_help(self):
        man1 = os.path.join(self.prefix, "share", "man", "man1")
        subs = self.subcommands()
        self.assertGreater(len(subs), 10)
        pages = sorted(os.listdir(man1))
        self.assertEqual(pages, sorted(["tnav.1"] + [f"tnav-{s}.1" for s in subs]))
        for sub in [None, *subs]:
            page = os.path.join(man1, f"tnav-{sub}.1" if sub else "tnav.1")
            # groff's own reading of the page (warnings on), as man shows it, against --help.
            rendered = subprocess.run(["groff", "-man", "-Tutf8", "-ww", "-rLL=300n", "-P-c", "-P-b", "-P-u", page],
                                      capture_output=True, text=True, check=True)
            self.assertEqual(rendered.stderr, "", page)
            text = re.sub(r"\s+", " ", rendered.stdout.replace("\u2010", "-").replace("\u2212", "-"))
            help_text = self.run_installed(*([sub] if sub else []), "--help").stdout
            for option in set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", help_text)):
                self.assertIn(option, text, f"{page}: {option}")
            for line in help_text.splitlines():
                m = re.match(r"^  \S.*? {2,}(\S.*)$", line)
                if m:
                    self.assertIn(re.sub(r"\s+", " ", m.group(1)), text, page)
            self.assertIn(f"tnav-{sub}" if sub else "tnav", text)

    def test_the_example_files_are_installed(self):
        examples_dir = os.path.join(self.prefix, "share", "tnav", "examples")
        for name in ("example-observations.csv", "example-references.csv", "sample-survey.nmea"):
            with open(os.path.join(examples_dir, name), "rb") as a, open(os.path.join(ROOT, "resources", name), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)

    def run_examples(self, doc):
        """Runs a doc's examples in order in one directory whose `resources` is the installed
        examples (as the checkout's root has them); `/tmp/` in a command is that directory."""
        ran = []
        which = subprocess.run(["bash", "-c", "command -v tnav"], env=self.env, capture_output=True, text=True)
        self.assertEqual(which.stdout.strip(), self.tnav)
        with tempfile.TemporaryDirectory() as work:
            os.symlink(os.path.join(self.prefix, "share", "tnav", "examples"), os.path.join(work, "resources"))
            for command in examples(doc):
                if is_synopsis(command) or command in SKIPPED:
                    continue
                proc = subprocess.run(["bash", "-c", command.replace("/tmp/", work + "/")], cwd=work, env=self.env,
                                      capture_output=True, text=True, timeout=300)
                self.assertEqual(proc.returncode, 0, f"{doc}: `{command}` exited {proc.returncode}: {proc.stderr}")
                ran.append(command)
        return ran

    def test_every_readme_example_runs_as_written(self):
        ran = self.run_examples("README.md")
        self.assertEqual(ran, examples("README.md"))  # the README skips none
        self.assertGreaterEqual(len(ran), 10)

    def test_the_user_guide_examples_run_as_written(self):
        ran = self.run_examples(os.path.join("docs", "user-guide.md"))
        self.assertGreaterEqual(len(ran), 12)
        skipped = [c for c in examples(os.path.join("docs", "user-guide.md")) if c in SKIPPED]
        print("\nskipped examples of the user guide:\n" + "\n".join(f"  {c}  ({SKIPPED[c]})" for c in skipped))

    def test_the_skipped_examples_are_in_the_docs(self):
        documented = set(examples("README.md")) | set(examples(os.path.join("docs", "user-guide.md")))
        self.assertEqual(sorted(set(SKIPPED) - documented), [])


@unittest.skipUnless(shutil.which("cpack") and shutil.which("dpkg-deb"), "cpack and dpkg-deb")
class DebianPackage(unittest.TestCase):
    def test_cpack_makes_a_deb_whose_depends_are_computed(self):
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([os.path.join(os.path.dirname(CMAKE), "cpack") if os.path.isabs(CMAKE) else "cpack",
                            "--config", os.path.join(BUILD, "CPackConfig.cmake"), "-B", out],
                           check=True, capture_output=True, text=True)
            debs = [f for f in os.listdir(out) if f.endswith(".deb")]
            version = subprocess.run([os.path.join(BUILD, "app", "tnav"), "--version"], capture_output=True,
                                     text=True, check=True).stdout.split()[1]
            arch = subprocess.run(["dpkg", "--print-architecture"], capture_output=True, text=True, check=True).stdout.strip()
            self.assertEqual(debs, [f"tnav_{version}_{arch}.deb"])
            deb = os.path.join(out, debs[0])
            field = lambda name: subprocess.run(["dpkg-deb", "--field", deb, name], capture_output=True, text=True,
                                                check=True).stdout.strip()
            self.assertEqual(field("Package"), "tnav")
            depends = [d.strip().split()[0] for d in field("Depends").split(",")]
            # dpkg-shlibdeps' part (the libraries the binary links) and the data it loads by name.
            for package in ("libc6", "libstdc++6", "libproj25", "libsqlite3-0", "proj-data", "libgl1-mesa-dri"):
                self.assertIn(package, depends)
            self.assertTrue(any(d.startswith("libvtk9") for d in depends), depends)
            files = subprocess.run(["dpkg-deb", "--contents", deb], capture_output=True, text=True, check=True).stdout
            self.assertIn("./usr/bin/tnav\n", files)
            self.assertIn("./usr/share/man/man1/tnav-locate.1", files)
            self.assertIn("./usr/share/doc/tnav/copyright", files)


if __name__ == "__main__":
    unittest.main()
