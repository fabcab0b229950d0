"""What every experiment returns and writes: a table, numbers as JSON, figures."""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from symcompile.scene import write_atomic


def load_at_start() -> str:
    """How busy the machine was when a timed experiment began (its timings are only as quiet as that)."""
    try:
        return f"1-min load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs when it started"
    except OSError:  # pragma: no cover - no load average on this platform
        return "load average unknown"


@dataclasses.dataclass(frozen=True)
class PageContext:
    """What a generated block of the lab's page (docs/lab.md) may need: the machine, where the results are."""

    machine: str  # one sentence: CPU, cores, Python, commit, date
    figures: str  # the experiment's output folder, relative to the page (POSIX): for links to committed figures
    results: str  # the same folder as given on the command line (POSIX): for naming uncommitted results


@dataclasses.dataclass
class Result:
    name: str
    title: str
    headers: list[str]
    rows: list[list[Any]]
    numbers: dict[str, Any]
    figures: list[str] = dataclasses.field(default_factory=list)
    findings: list[str] = dataclasses.field(default_factory=list)  # sentences computed from numbers
    # blocks of the lab's page this experiment regenerates, by marker name; made only when a page is updated
    blocks: dict[str, Callable[[PageContext], str]] = dataclasses.field(default_factory=dict)
    load: str = ""  # how busy the machine was when the experiment started (`load_at_start`), set by lab.run

    def table(self) -> str:
        return format_table(self.headers, self.rows)

    def text(self) -> str:
        lines = [f"## {self.name}: {self.title}", "", self.table()]
        if self.findings:
            lines += [""] + [f"- {f}" for f in self.findings]
        if self.figures:
            lines += ["", "figures: " + ", ".join(self.figures)]
        return "\n".join(lines)

    def write(self, out: Path) -> Path:
        path = out / f"{self.name}.json"
        payload = {"name": self.name, "title": self.title, "headers": self.headers,
                   "rows": self.rows, "numbers": self.numbers, "figures": self.figures,
                   "findings": self.findings, "load": self.load}
        write_atomic(path, (json.dumps(payload, indent=2, default=_plain) + "\n").encode())
        return path


def _plain(value: Any) -> Any:
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON: {value!r}")


def fmt(value: Any) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if value == 0:
            return "0"
        if abs(value) >= 1e5 or abs(value) < 1e-3:
            return f"{value:.3e}"
        return f"{value:.4g}"
    return str(value)


def format_table(headers: list[str], rows: list[list[Any]]) -> str:
    """A Markdown table (readable on a console too)."""
    cells = [[fmt(c) for c in row] for row in rows]
    widths = [max(len(h), *(len(r[k]) for r in cells)) if cells else len(h)
              for k, h in enumerate(headers)]
    line = lambda items: "| " + " | ".join(s.ljust(w) for s, w in zip(items, widths)) + " |"  # noqa: E731
    return "\n".join([line(headers), line(["-" * w for w in widths]), *map(line, cells)])
