"""The README's Python examples run as written (in a scratch folder: they write vtk/)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def python_blocks(text: str) -> list[str]:
    """The fenced ```python blocks of a Markdown text, in order."""
    return re.findall(r"^```python\n(.*?)^```$", text, flags=re.DOTALL | re.MULTILINE)


def test_readme_has_python_examples():
    blocks = python_blocks(README.read_text(encoding="utf-8"))
    assert blocks and any("fem_reference.solve" in b and "write_vtk" in b for b in blocks)


@pytest.mark.parametrize("index", range(len(python_blocks(README.read_text(encoding="utf-8")))))
def test_readme_python_block_runs(index, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = python_blocks(README.read_text(encoding="utf-8"))[index]
    compiled = compile(code, f"README.md python block {index + 1}", "exec")
    exec(compiled, {"__name__": "readme"})  # noqa: S102 - running the README is the test
    if "write_vtk(" in code:  # the example's VTK series is there and complete
        pvd = tmp_path / "vtk" / "fields.pvd"
        assert pvd.is_file() and len(list(pvd.parent.glob("fields_*.vtu"))) == 2
