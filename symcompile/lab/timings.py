"""Cell 4, honest timings: loop, oracle, compiled kernel; the totality tax."""

from __future__ import annotations

import statistics
from pathlib import Path

from symcompile import Scene, render, render_numeric
from symcompile.lab.common import Result
from symcompile.oracle.loop import render_loop
from symcompile.runtime import available_cores

DEFAULT_SIZE = 1024
LOOP_MAX = 256
REPEATS = 5


def interleaved_medians(rows: dict, repeats: int = REPEATS) -> dict[str, float]:
    """Run every row once per round (A B C A B C …); the median of each row's times."""
    times: dict[str, list[float]] = {name: [] for name in rows}
    for _ in range(repeats):
        for name, call in rows.items():
            times[name].append(call().seconds)
    return {name: statistics.median(ts) for name, ts in times.items()}


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    sizes = [n for n in (64, 128, 256, 512, 1024, 2048) if n <= size]
    d1, d0 = Scene(depth=1), Scene(depth=0)
    render(d1, 8, 8), render(d0, 8, 8)  # build/load outside the clock
    rows, numbers = [], {"threads": available_cores(), "repeats": REPEATS, "sizes": {}}
    for n in sizes:
        loop = render_loop(d1, n, n).seconds if n <= LOOP_MAX else None  # once: it is slow
        m = interleaved_medians({  # interleaved: the machine is shared and noisy
            "c0": lambda n=n: render(d0, n, n), "c1": lambda n=n: render(d1, n, n),
            "o0": lambda n=n: render_numeric(d0, n, n), "o1": lambda n=n: render_numeric(d1, n, n)})
        c0, c1, o0, o1 = m["c0"], m["c1"], m["o0"], m["o1"]
        numbers["sizes"][n] = {"loop_s": loop, "oracle_d0_s": o0, "oracle_d1_s": o1,
                               "compiled_d0_s": c0, "compiled_d1_s": c1}
        rows.append([f"{n}²", loop if loop is not None else "—", o1, c0, c1, c1 / c0, o1 / o0, o1 / c1])
    last = numbers["sizes"][sizes[-1]]
    findings = [
        f"At {sizes[-1]}², the compiled kernel (depth 1) takes {last['compiled_d1_s'] * 1e3:.1f} ms, the "
        f"numpy oracle {last['oracle_d1_s'] * 1e3:.0f} ms ({last['oracle_d1_s'] / last['compiled_d1_s']:.0f}x).",
        f"Totality tax (depth 1 / depth 0) at {sizes[-1]}²: compiled "
        f"{last['compiled_d1_s'] / last['compiled_d0_s']:.2f}x, oracle "
        f"{last['oracle_d1_s'] / last['oracle_d0_s']:.2f}x.",
    ]
    headers = ["size", "loop s", "oracle d1 s", "compiled d0 s", "compiled d1 s",
               "tax compiled", "tax oracle", "oracle/compiled"]
    return Result("timings", f"Cell 4 — timings ({numbers['threads']} threads, median of {REPEATS})",
                  headers, rows, numbers, [], findings)
