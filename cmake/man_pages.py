#!/usr/bin/env python3
"""Writes the man pages of tnav from the built binary's own --help: tnav.1, and tnav-SUB.1 for every
subcommand `tnav --help` lists (with a section per nested subcommand, e.g. `simulate paper`). So the
pages say what --help says, word for word, in roff (man(7) macros).

    man_pages.py TNAV OUTDIR VERSION
"""

import os
import re
import subprocess
import sys


def help_text(tnav, *words):
    proc = subprocess.run([tnav, *words, "--help"], capture_output=True, text=True, check=True)
    return proc.stdout


def roff(text):
    """Escapes text for a roff line: backslashes, and a leading dot or quote."""
    text = text.replace("\\", "\\e").replace("-", "\\-")
    return "\\&" + text if text[:1] in (".", "'") else text


def parse(text):
    """CLI11's help: (description, usage, [(section title, [(term, description)])])."""
    lines = text.rstrip("\n").split("\n")
    description, usage, sections = "", "", []
    entry = re.compile(r"^  (\S.*?)(?: {2,}(\S.*))?$")
    for line in lines:
        if not line.strip():
            continue
        if line.startswith("Usage: "):
            usage = line[len("Usage: "):]
        elif not line.startswith(" ") and line.endswith(":"):
            sections.append((line[:-1], []))
        elif not line.startswith(" ") and not usage:
            description = f"{description} {line}".strip()
        elif line.startswith(" " * 4) and sections and sections[-1][1]:
            term, words = sections[-1][1][-1]
            sections[-1][1][-1] = (term, f"{words} {line.strip()}".strip())
        elif (m := entry.match(line)) and sections:
            sections[-1][1].append((m.group(1).strip(), (m.group(2) or "").strip()))
        else:
            description = f"{description} {line.strip()}".strip()
    return description, usage, sections


def subcommands(sections):
    return [term for title, entries in sections if title == "Subcommands" for term, _ in entries]


def body(description, usage, sections, heading="SH"):
    out = []
    if usage:
        out += [f".{heading} {'SYNOPSIS' if heading == 'SH' else roff(usage.split(' [')[0])}", ".nf", roff(usage), ".fi"]
    if description:
        out += [roff(description)] if heading == "SS" else [".SH DESCRIPTION", roff(description)]
    for title, entries in sections:
        out.append(f".{heading} {roff(title.upper() if heading == 'SH' else title)}")
        for term, words in entries:
            out += [".TP", f".B {roff(term)}", roff(words) if words else ""]
    return out


def page(tnav, version, words):
    name = "-".join(["tnav", *words])
    description, usage, sections = parse(help_text(tnav, *words))
    description = description.removeprefix("tnav: ")
    out = [f'.TH {name.upper()} 1 "" "tnav {version}" "User Commands"', ".SH NAME",
           f"{roff(name)} \\- {roff(description)}"]
    out += body("", usage, sections)
    for sub in subcommands(sections) if words else []:
        d, u, s = parse(help_text(tnav, *words, sub))
        out += [f".SH {roff(' '.join(['tnav', *words, sub]).upper())}"]
        out += body(d, u, s, heading="SS")
    see = ["tnav(1)"] if words else [f"tnav\\-{sub}(1)" for sub in subcommands(sections)]
    out += [".SH SEE ALSO", ", ".join(see)]
    return name, "\n".join(line for line in out if line is not None) + "\n"


def main():
    tnav, outdir, version = sys.argv[1:4]
    os.makedirs(outdir, exist_ok=True)
    for old in os.listdir(outdir):
        if old.endswith(".1"):
            os.remove(os.path.join(outdir, old))
    _, _, top = parse(help_text(tnav))
    for words in [[]] + [[sub] for sub in subcommands(top)]:
        name, text = page(tnav, version, words)
        with open(os.path.join(outdir, f"{name}.1"), "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
