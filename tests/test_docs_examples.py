"""Every ```python block of README.md and docs/*.md runs against the code as it is (issue 22).

A block runs on its own, in a fresh namespace and a temporary working directory, so an example cannot
lean on another one or leave files in the checkout. A block that must not run here (long training) is
preceded by the line ``<!-- skip-example -->``; keep those few.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SKIP_MARKER = "<!-- skip-example -->"
FENCE = re.compile(r"^```python[^\n]*\n(.*?)^```[ \t]*$", re.S | re.M)


def doc_files() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def python_blocks() -> list:
    params = []
    for path in doc_files():
        text = path.read_text(encoding="utf-8")
        for match in FENCE.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            skip = text[: match.start()].rstrip().endswith(SKIP_MARKER)
            marks = [pytest.mark.skip(reason=f"{SKIP_MARKER} in the doc")] if skip else []
            params.append(pytest.param(match.group(1), id=f"{path.relative_to(ROOT)}:{line}", marks=marks))
    return params


BLOCKS = python_blocks()


def test_the_docs_have_examples():
    """The extraction finds the examples: a broken fence pattern would otherwise pass every doc."""
    ids = [p.id for p in BLOCKS]
    assert any(i.startswith("README.md:") for i in ids)
    assert any(i.startswith("docs/") for i in ids)


@pytest.mark.parametrize("code", BLOCKS)
def test_doc_example_runs(code: str, request: pytest.FixtureRequest, tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    name = request.node.callspec.id
    exec(compile(code, name, "exec"), {"__name__": "__doc_example__"})
