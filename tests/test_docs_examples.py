"""Every ```python block of README.md and docs/*.md runs against the code as it is (issue 22).

A block runs on its own, in a fresh namespace and a temporary working directory, so an example cannot
lean on another one or leave files in the checkout. A block that must not run here (long training) is
preceded by the line ``<!-- skip-example -->``; keep those few.
"""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SKIP_MARKER = "<!-- skip-example -->"
FENCE = re.compile(r"^([ \t]*)```python[^\n]*\n(.*?)^\1```[ \t]*$", re.S | re.M)


def doc_files() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def fenced_python(text: str) -> list[tuple[int, str, bool]]:
    """(line of the fence, code, skipped) for every ```python block of a Markdown text."""
    blocks = []
    for match in FENCE.finditer(text):
        line = text.count("\n", 0, match.start()) + 1
        code = textwrap.dedent(match.group(2))
        blocks.append((line, code, text[: match.start()].rstrip().endswith(SKIP_MARKER)))
    return blocks


def python_blocks() -> list:
    params = []
    for path in doc_files():
        for line, code, skip in fenced_python(path.read_text(encoding="utf-8")):
            marks = [pytest.mark.skip(reason=f"{SKIP_MARKER} in the doc")] if skip else []
            params.append(pytest.param(code, id=f"{path.relative_to(ROOT)}:{line}", marks=marks))
    return params


BLOCKS = python_blocks()


def test_the_docs_have_examples():
    """The extraction finds the examples: a broken fence pattern would otherwise pass every doc."""
    ids = [p.id for p in BLOCKS]
    assert any(i.startswith("README.md:") for i in ids)
    assert any(i.startswith("docs/") for i in ids)


def test_fences_and_the_skip_marker():
    """Only ```python fences count, one indented in a list too, and the marker skips the next one only."""
    text = (
        "```bash\nfalse\n```\n\n```python\na = 1\n```\n\n"
        f"{SKIP_MARKER}\n```python\ntrain()\n```\n\n* item\n\n  ```python\n  b = 2\n  ```\n"
    )
    assert [(code.strip(), skip) for _, code, skip in fenced_python(text)] == [
        ("a = 1", False), ("train()", True), ("b = 2", False),
    ]


@pytest.mark.parametrize("code", BLOCKS)
def test_doc_example_runs(code: str, request: pytest.FixtureRequest, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    name = request.node.callspec.id
    exec(compile(code, name, "exec"), {"__name__": "__doc_example__"})
