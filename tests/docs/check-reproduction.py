#!/usr/bin/env python3
"""The committed reproduction and the README's verdicts are what the build writes.

Runs `forage reproduce` (FORAGE_BIN, default target/release/forage) into a temporary folder and
checks, without naming any experiment (a new one is checked as soon as reproduce runs it):
- docs/reproduction/REPRODUCTION.md equals the new report except its "Made by" line (which
  names the commit);
- docs/reproduction holds exactly the files the report links to (its figures), each equal byte
  for byte to the one reproduce wrote;
- the README's verdict table has a row for each experiment the report gives a verdict, in the
  report's order, with the report's verdict, and every number its row quotes is a number of
  that experiment's section of the report, rounded as the row shows it.

With --update it first makes docs/reproduction the new report and its figures and sets each
README row's verdict to the report's; a row whose quoted numbers are gone is then reported for
a person to rewrite (the words of the table are not generated).

Usage, from the repository's root: python3 tests/docs/check-reproduction.py [--update] [--from DIR]
(--from checks a reproduction already written into DIR instead of running one).
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "docs" / "reproduction"
README = ROOT / "README.md"
MADE_BY = re.compile(r"^Made by `forage reproduce` with .*$", re.M)
NUMBER = re.compile(r"(?<![\w.])−?-?\d+(?:[.,]\d+)*")
VERDICTS = ("confirmed", "partly", "not reproduced", "inconclusive")


def report_verdicts(report):
    """(experiment, verdict) for each experiment of the report's table that has a verdict."""
    rows = re.findall(r"^\| \[([\w-]+)\]\(#[^)]*\)[^|]*\| \d+ \| \d+ \| \*\*([a-z ]+)\*\* \|$", report, re.M)
    return [(name, verdict) for name, verdict in rows if verdict in VERDICTS]


def report_section(report, name):
    match = re.search(rf"^## {re.escape(name)}\b.*?(?=^## |\Z)", report, re.M | re.S)
    return match.group(0) if match else ""


def readme_rows(readme):
    """The README's verdict table: (experiment, verdict cell, the row's line) in order."""
    rows = []
    for line in readme.splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if line.startswith("| ") and len(cells) == 3 and any(cells[2].startswith(v) for v in VERDICTS):
            rows.append((cells[0], cells[2], line))
    return rows


def verdict_of(cell):
    return next(v for v in sorted(VERDICTS, key=len, reverse=True) if cell.startswith(v))


def normalised(number):
    return number.replace("−", "-").replace(",", "")


def linked_files(report):
    return sorted(set(re.findall(r"\]\(((?:[\w-]+/)+[\w.-]+)\)", report)))


def compare(new, problems):
    new_report = (new / "REPRODUCTION.md").read_text()
    old_report = (COMMITTED / "REPRODUCTION.md").read_text()
    if MADE_BY.sub("", new_report) != MADE_BY.sub("", old_report):
        problems.append("docs/reproduction/REPRODUCTION.md differs from what `forage reproduce` writes (beyond its commit line)")
    wanted = linked_files(new_report)
    present = sorted(str(p.relative_to(COMMITTED)) for p in COMMITTED.rglob("*") if p.is_file() and p.name != "REPRODUCTION.md")
    for extra in sorted(set(present) - set(wanted)):
        problems.append(f"docs/reproduction/{extra}: the report does not link it")
    for path in wanted:
        if not (COMMITTED / path).exists():
            problems.append(f"docs/reproduction/{path}: missing (the report links it)")
        elif (COMMITTED / path).read_bytes() != (new / path).read_bytes():
            problems.append(f"docs/reproduction/{path}: differs from what `forage reproduce` draws")
    check_readme(new_report, problems)


def check_readme(report, problems):
    verdicts = report_verdicts(report)
    rows = readme_rows(README.read_text())
    if [name for name, _ in verdicts] != [name for name, _, _ in rows]:
        problems.append(
            f"README.md: the verdict table's experiments {[n for n, _, _ in rows]} are not the report's {[n for n, _ in verdicts]}"
        )
    for (name, verdict), (row_name, cell, _) in zip(verdicts, rows):
        if name != row_name:
            continue
        if verdict_of(cell) != verdict:
            problems.append(f"README.md: {name}: verdict `{verdict_of(cell)}`, the report gives `{verdict}`")
        section = [float(normalised(n)) for n in NUMBER.findall(report_section(report, name))]
        for number in NUMBER.findall(cell):
            decimals = len(normalised(number).partition(".")[2])
            value, half_unit = float(normalised(number)), 0.5 * 10.0**-decimals * (1 + 1e-9)
            if not any(abs(value - got) <= half_unit for got in section):
                problems.append(f"README.md: {name}: `{number}` is no number of the report's section {name}, rounded")


def update(new):
    new_report = (new / "REPRODUCTION.md").read_text()
    shutil.rmtree(COMMITTED)
    COMMITTED.mkdir()
    shutil.copyfile(new / "REPRODUCTION.md", COMMITTED / "REPRODUCTION.md")
    for path in linked_files(new_report):
        (COMMITTED / path).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(new / path, COMMITTED / path)
    readme = README.read_text()
    verdicts = dict(report_verdicts(new_report))
    for name, cell, line in readme_rows(readme):
        if name in verdicts and verdict_of(cell) != verdicts[name]:
            readme = readme.replace(line, line.replace(f"| {cell}", f"| {verdicts[name]}{cell[len(verdict_of(cell)):]}"))
    README.write_text(readme)


def main():
    args = sys.argv[1:]
    given = pathlib.Path(args[args.index("--from") + 1]) if "--from" in args else None
    with tempfile.TemporaryDirectory() as scratch:
        new = given or pathlib.Path(scratch) / "reproduce"
        if given is None:
            forage = os.environ.get("FORAGE_BIN", str(ROOT / "target" / "release" / "forage"))
            subprocess.run([forage, "reproduce", "--out", str(new), "--quiet"], check=True)
        if "--update" in args:
            update(new)
        problems = []
        compare(new, problems)
    for problem in problems:
        print(problem, file=sys.stderr)
    if problems:
        sys.exit(f"{len(problems)} differences; `python3 tests/docs/check-reproduction.py --update` regenerates both")
    print("docs/reproduction and the README's verdicts are what `forage reproduce` writes")


if __name__ == "__main__":
    main()
