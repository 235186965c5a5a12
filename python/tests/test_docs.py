"""Every Python block of the README and the guide, run as it is written.

The blocks are read from the Markdown files, not copied here: the blocks of one file run in
order in one namespace (a later block uses what an earlier one imported), and a block followed
by a ``text,output`` block must print what that block shows. Numbers match within half a unit
of the last digit shown, ``…`` stands for any text (``119.55…``: a number that starts so), and
runs of spaces are one space. A polars frame is compared as text only with the polars version
the prose before it names (``prints (polars 2.2``); with another version its numbers are.
"""

import contextlib
import io
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs" / "guide" / "src").glob("*.md"))]

NUMBER = r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?"


def blocks(text):
    """The fenced blocks of a Markdown text as (info, code, line, prose before it)."""
    found, lines, at, prose = [], text.splitlines(), 0, []
    while at < len(lines):
        line = lines[at].strip()
        if line.startswith("```"):
            info, start, body = line[3:].strip(), at + 1, []
            at += 1
            while not lines[at].strip().startswith("```"):
                body.append(lines[at])
                at += 1
            found.append((info, "\n".join(body) + "\n", start, "\n".join(prose)))
            prose = []
        else:
            prose.append(lines[at])
        at += 1
    return found


def line_matches(shown, printed):
    """Whether one printed line is the shown one, within its rounding and its `…`."""
    pattern, numbers = "", []
    for token in re.findall(rf"{NUMBER}…|{NUMBER}|…|\s+|[^\s…\d-]+|.", shown.strip()):
        if token.endswith("…") and len(token) > 1:
            pattern += rf"({re.escape(token[:-1])}\d*)"
            numbers.append(None)
        elif re.fullmatch(NUMBER, token):
            pattern += f"({NUMBER})"
            numbers.append(token)
        elif token == "…":
            pattern += ".*?"
        elif token.isspace():
            pattern += r"\s+"
        else:
            pattern += re.escape(token)
    match = re.fullmatch(pattern, printed.strip())
    if match is None:
        return False
    for want, got in zip(numbers, match.groups()):
        if want is not None:
            decimals = len(want.split(".")[1]) if "." in want and "e" not in want.lower() else 0
            if abs(float(want) - float(got)) > 0.5 * 10.0**-decimals * (1 + 1e-9):
                return False
    return True


def same_output(shown, printed):
    shown_lines = [line for line in shown.strip().splitlines()]
    printed_lines = [line for line in printed.strip().splitlines()]
    return len(shown_lines) == len(printed_lines) and all(map(line_matches, shown_lines, printed_lines))


@pytest.mark.parametrize(
    "shown, printed, same",
    [
        ("{'mean': 130.4, 'ci95': [119.55…, 141.24…]}", "{'mean': 130.4, 'ci95': [119.553, 141.247]}", True),
        ("{'mean': 130.4, 'ci95': [119.55…, 141.24…]}", "{'mean': 130.5, 'ci95': [119.553, 141.247]}", False),
        ("{'mean': 130.4, 'ci95': [119.55…, 141.24…]}", "{'mean': 130.4, 'ci95': [119.563, 141.247]}", False),
        ("a:3:1: `x`: unknown field, … did you mean `y`?", "a:3:1: `x`: unknown field, expected z; did you mean `y`?", True),
        ("a:3:1: `x`: unknown field, … did you mean `y`?", "a:3:1: `x`: unknown key, expected z; did you mean `y`?", False),
        ("│ 1   ┆ 0.30 │", "│ 1 ┆ 0.304 │", True),
        ("│ 1   ┆ 0.30 │", "│ 1 ┆ 0.31 │", False),
        ("3 world.pukcs", "3 world.pukcs\nmore", False),
    ],
)
def test_the_comparison_of_outputs_can_fail(shown, printed, same):
    assert same_output(shown, printed) == same


def numbers(text):
    return [float(n) for n in re.findall(NUMBER, text)]


def numbers_as_shown(text):
    """Each number with half a unit of its last digit."""
    return [(float(n), 0.5 * 10.0 ** -len(n.partition(".")[2]) * (1 + 1e-9)) for n in re.findall(NUMBER, text)]


def documents_with_python():
    return [path for path in DOCUMENTS if any(info == "python" for info, *_ in blocks(path.read_text()))]


def test_the_readme_and_the_python_page_have_python_blocks():
    names = [path.name for path in documents_with_python()]
    assert "README.md" in names and "python.md" in names


@pytest.mark.parametrize("path", documents_with_python(), ids=lambda path: path.name)
def test_every_python_block_runs_and_prints_what_the_docs_show(path):
    import polars as pl

    found = blocks(path.read_text())
    namespace = {"__name__": "__docs__"}
    for index, (info, code, line, _) in enumerate(found):
        if info != "python":
            continue
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            exec(compile(code, f"{path.name}:{line}", "exec"), namespace)
        if index + 1 < len(found) and found[index + 1][0] == "text,output":
            _, shown, shown_line, prose = found[index + 1]
            version = re.search(r"\(polars (\d+\.\d+)", prose)
            if version and not pl.__version__.startswith(version.group(1) + "."):
                # Another polars draws its frames otherwise: compare the numbers alone.
                want, got = numbers_as_shown(shown), numbers(printed.getvalue())
                assert len(want) == len(got), f"{path.name}:{shown_line}"
                for (value, half_unit), value_got in zip(want, got):
                    assert abs(value - value_got) <= half_unit, f"{path.name}:{shown_line}: {value} against {value_got}"
            else:
                assert same_output(shown, printed.getvalue()), (
                    f"{path.name}:{line} printed\n{printed.getvalue()}\nwhere {path.name}:{shown_line} shows\n{shown}"
                )
