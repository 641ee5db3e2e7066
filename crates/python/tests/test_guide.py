"""The Python code blocks of the user guide (`docs/`) and the README run as written.

A block fenced as ```python that holds `>>>` prompts is a doctest: every statement runs and
every output shown must be the one printed (`...` stands for any text). Any other ```python
block runs as a script. Both run from the repository root, as the guide says to.
"""

import doctest
import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
FENCE = re.compile(r"^```python\n(.*?)^```$", re.M | re.S)


def documents():
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def blocks():
    for doc in documents():
        text = doc.read_text()
        for m in FENCE.finditer(text):
            line = text[: m.start()].count("\n") + 1
            yield pytest.param(m.group(1), id=f"{doc.relative_to(ROOT)}:{line}")


ALL = list(blocks())


def test_the_guide_has_python_blocks():
    assert len(ALL) >= 3, [p.id for p in ALL]


@pytest.mark.parametrize("code", ALL)
def test_a_python_block_of_the_guide_runs_as_written(code, monkeypatch, tmp_path):
    monkeypatch.chdir(ROOT)
    if ">>>" in code:
        parser = doctest.DocTestParser()
        test = parser.get_doctest(code, {}, "guide", None, 0)
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
        out = []
        runner.run(test, out=out.append)
        assert runner.failures == 0, "".join(out)
    else:
        exec(compile(code, "guide", "exec"), {"__name__": "__guide__", "OUT": os.fspath(tmp_path)})
