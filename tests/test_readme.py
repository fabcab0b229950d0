"""The README's examples run as written (docs that match the code)."""

from __future__ import annotations

from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _block(section: str) -> str:
    text = README.read_text().split(f"## {section}\n", 1)[1]
    return text.split("```python\n", 1)[1].split("```", 1)[0]


def test_compiling_your_own_expressions_example_runs(capsys):
    namespace: dict = {}
    exec(compile(_block("Compiling your own expressions"), "README.md", "exec"), namespace)  # noqa: S102
    values, matrix = namespace["values"], namespace["matrix"]
    assert values.shape == (300, 500) and matrix.shape == (300, 500, 2, 2)
    assert namespace["jac"].shape == (300, 500, 2)
    assert "after cse" in capsys.readouterr().out
