"""The survey shell's commands and the subcommands they share are one CLI11 definition each.

For every shared command, the options `tnav COMMAND --help` lists and those the shell's
`help COMMAND` lists are the same, with the same descriptions, but for the project FILE and
--session (and a CSV's --references), which the shell supplies itself. The shell's `help` lists
each of them with the subcommand's description, and the user guide's table of the shell's
commands is the syntax `help` prints."""

import os
import re
import subprocess
import unittest

from projectdata import ProjectCase
from tnavcli import TNAV, run

HERE = os.path.dirname(os.path.abspath(__file__))
USER_GUIDE = os.path.join(HERE, "..", "..", "docs", "user-guide.md")

# shell command -> subcommand
SHARED = {"calibrate": "calibrate", "delete": "delete", "export": "export", "list": "targets", "measure": "measure",
          "rename": "rename", "restore": "restore", "snapshot": "snapshot"}
# What only the subcommand has: the shell supplies the project and the session, and reads no CSV.
SUBCOMMAND_ONLY = {"--session", "--references", "--references-crs"}
# calibrate's --strict-crs is for its --references-crs, so the subcommand's alone.
# snapshot's ground options are the subcommand's: the shell draws its session over the survey's
# ground (tnav survey's options, or the project's remembered rasters).
SUBCOMMAND_ONLY_OF = {"calibrate": {"--strict-crs"},
                      "snapshot": {"--terrain", "--imagery", "--terrain-heights", "--no-terrain", "--no-imagery",
                                   "--json"}}
COLUMN = 30  # CLI11's default column width: descriptions start there


def parse_help(text):
    """CLI11's help: (description, {option name: (value type, description)}) for the non-positional
    options; positionals are left out."""
    lines = text.splitlines()
    description = lines[0] if lines and not lines[0].startswith("Usage:") else ""
    options = {}
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("  -"):
            if len(line) > COLUMN and line[COLUMN - 1] == " " and line[COLUMN] != " ":
                names, what = line[:COLUMN].strip(), line[COLUMN:].strip()
            else:
                names = line.strip()
                i += 1
                what = lines[i].strip() if i < len(lines) else ""
            head, _, value = names.partition(" ")
            # A required option of the subcommand the shell also takes as a word (export's --format
            # and --output, snapshot's --out): the same option, required only there.
            options[head.split(",")[-1]] = (value.removesuffix(" REQUIRED"), what)
        i += 1
    return description, options


def shell(gpkg, *lines):
    env = dict(os.environ, TNAV_HISTORY=os.devnull)
    env.pop("DISPLAY", None)
    proc = subprocess.run([TNAV, "survey", gpkg, "--no-window"], input="\n".join(lines) + "\n", capture_output=True,
                          text=True, timeout=60, env=env)
    if proc.returncode != 0 or proc.stderr:
        raise AssertionError(f"tnav survey: {proc.returncode}: {proc.stderr}")
    return proc.stdout


class SharedHelp(ProjectCase):
    def setUp(self):
        super().setUp()
        self.gpkg = self.path("p.gpkg")
        run("new", self.gpkg)

    def test_every_shared_command_has_the_subcommands_options_and_descriptions(self):
        for command, subcommand in SHARED.items():
            with self.subTest(command=command):
                sub_what, sub = parse_help(run(subcommand, "--help").stdout)
                shell_what, shl = parse_help(shell(self.gpkg, f"help {command}"))
                self.assertIn("--json" if command not in ("delete", "export", "rename", "restore", "snapshot") else "--help",
                              sub)
                expected = {k: v for k, v in sub.items()
                            if k not in SUBCOMMAND_ONLY | SUBCOMMAND_ONLY_OF.get(command, set())}
                self.assertEqual(shl, expected)
                if command != "list":  # the shell's list also shows the reference points
                    self.assertEqual(shell_what, sub_what)
                # COMMAND --help is the same text as help COMMAND.
                self.assertEqual(shell(self.gpkg, f"{command} --help"), shell(self.gpkg, f"help {command}"))

    def test_the_command_list_gives_each_shared_command_its_subcommands_description(self):
        listing = shell(self.gpkg, "help")
        for command, subcommand in SHARED.items():
            if command == "list":
                continue
            with self.subTest(command=command):
                sub_what, _ = parse_help(run(subcommand, "--help").stdout)
                self.assertRegex(listing, rf"\n  {command}\b[^\n]*(\n +)?{re.escape(sub_what)}\n")


    def test_the_user_guides_table_is_the_syntax_help_prints(self):
        listing = shell(self.gpkg, "help")
        printed = []
        for line in listing.splitlines()[2:]:
            if line.startswith("  ") and not line.startswith("   "):
                printed.append(re.split(r"\s{2,}", line.strip())[0])
        with open(USER_GUIDE, encoding="utf-8") as f:
            guide = f.read()
        section = guide[guide.index("## The survey shell"):]
        section = section[:section.index("\n## ", 1)]
        table = [m.group(1).replace("\\|", "|") for m in re.finditer(r"^\| `([^`]+)`", section, re.M)]
        self.assertEqual(table, printed)


if __name__ == "__main__":
    unittest.main()
