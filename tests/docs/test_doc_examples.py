"""The Python examples of the README and of every docs page run as printed.

Each page's ```python blocks run in order in one namespace (a page may build on its earlier
blocks), in a fresh temporary folder. A block followed directly by a ```text block must print
that text: line by line, trailing spaces ignored, ``...`` matching any text within a line (and a
line that is only ``...`` any number of lines). Every ```toml block of the docs is a problem
file that the loader accepts.
"""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FENCE = re.compile(r"^```(\w*)\n(.*?)^```\n?", re.S | re.M)


def pages() -> list[Path]:
    """The README and every Markdown page under docs/ (the generated ones hold no examples)."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def blocks(path: Path) -> list[tuple[str, str, int, str]]:
    """(language, code, line, text up to the next block) of every fenced block of a page."""
    text = path.read_text(encoding="utf-8")
    found = list(FENCE.finditer(text))
    return [(m.group(1), m.group(2), text.count("\n", 0, m.start()) + 1,
             text[m.end():found[i + 1].start() if i + 1 < len(found) else len(text)])
            for i, m in enumerate(found)]


def examples(path: Path) -> list[tuple[str, str | None, int]]:
    """(code, expected output or None, line) of each python block of a page."""
    fenced = blocks(path)
    found = []
    for i, (lang, code, line, after) in enumerate(fenced):
        if lang == "python":
            follows = i + 1 < len(fenced) and fenced[i + 1][0] == "text" and not after.strip()
            found.append((code, fenced[i + 1][1] if follows else None, line))
    return found


def matches(expected: str, printed: str) -> bool:
    """``printed`` is ``expected``, ``...`` standing for any text (see the module docstring)."""
    want = [row.rstrip() for row in expected.strip("\n").splitlines()]
    got = "".join(row.rstrip() + "\n" for row in printed.strip("\n").splitlines())
    pattern = "".join(r"(?:[^\n]*\n)*?" if row.strip() == "..." else
                      r"[^\n]*?".join(map(re.escape, row.split("..."))) + r"\n" for row in want)
    return re.fullmatch(pattern, got) is not None


PAGES_WITH_EXAMPLES = [p for p in pages() if examples(p)]


def test_the_readme_and_the_guide_have_examples_that_check_their_output():
    names = {p.relative_to(ROOT).as_posix() for p in PAGES_WITH_EXAMPLES}
    assert {"README.md", "docs/guide/engine.md", "docs/guide/getting-started.md"} <= names
    checked = sum(expected is not None for p in PAGES_WITH_EXAMPLES for _, expected, _ in examples(p))
    assert checked >= 8


@pytest.mark.parametrize("text, printed, ok", [
    ("a 1\nb ...", "a 1\nb 2.5 s", True),
    ("a 1\n...\nz", "a 1\nb\nc\nz", True),
    ("a 1", "a 2", False),
    ("a 1", "a 1\nextra", False),
    ("T = ...", "T = 3  ", True),
])
def test_the_output_rule(text, printed, ok):
    assert matches(text, printed) is ok


@pytest.mark.parametrize("page", PAGES_WITH_EXAMPLES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_python_examples_run_as_printed(page, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)                     # an example writes nothing beside the user
    namespace = {"__name__": "__main__"}
    for code, expected, line in examples(page):
        exec(compile(code, f"{page.relative_to(ROOT)}, python block at line {line}", "exec"), namespace)
        printed = capsys.readouterr().out
        if expected is not None:
            assert matches(expected, printed), (
                f"{page.relative_to(ROOT)} line {line} printed\n{printed}\ninstead of\n{expected}")


TOML_BLOCKS = [(p, code, line) for p in pages() for lang, code, line, _ in blocks(p) if lang == "toml"]


@pytest.mark.parametrize("page, code, line", TOML_BLOCKS,
                         ids=[f"{p.relative_to(ROOT).as_posix()}:{line}" for p, _, line in TOML_BLOCKS])
def test_problem_files_in_the_docs_load(page, code, line):
    import tomllib

    from fluid_ocp.problems import from_dict

    spec = from_dict(tomllib.loads(code), f"{page.name}:{line}")
    assert spec.name
