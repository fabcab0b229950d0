"""Cell 4, honest timings: loop, oracle, compiled kernel; the totality tax."""

from __future__ import annotations

import statistics
from pathlib import Path

from symcompile import Scene, render, render_numeric
from symcompile.lab import figures
from symcompile.lab.common import Result
from symcompile.oracle.per_pixel import render_loop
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


PIPELINES = {"loop_s": ("per-pixel Python loop, depth 1", "tab:gray", "x:"),
             "oracle_d0_s": ("numpy oracle, depth 0", "tab:blue", "s--"),
             "oracle_d1_s": ("numpy oracle, depth 1", "tab:blue", "s-"),
             "compiled_d0_s": ("compiled kernel, depth 0", "tab:red", "o--"),
             "compiled_d1_s": ("compiled kernel, depth 1", "tab:red", "o-")}


def _figure(out: Path, numbers: dict) -> str:
    sizes = sorted(numbers["sizes"])
    fig, axes = figures.figure(
        f"Cell 4 — timings ({numbers['threads']} threads, median of {numbers['repeats']}, rows interleaved)",
        "Wall time of one render and the pixel rate it gives, against the image side, for each pipeline "
        "(the loop is run once and only up to 256²); right: the totality tax, depth 1 over depth 0. "
        "Measured on a shared machine: single runs are noisy.", 1, 3, legend_rows=2)
    figures.log_axes(axes[0, 0], "seconds per render", "image side (px)", "seconds")
    figures.log_axes(axes[0, 1], "pixel rate", "image side (px)", "Mpix/s")
    for key, (label, colour, style) in PIPELINES.items():
        ns = [n for n in sizes if numbers["sizes"][n][key] is not None]
        secs = [numbers["sizes"][n][key] for n in ns]
        axes[0, 0].plot(ns, secs, style, color=colour, label=label, ms=4)
        axes[0, 1].plot(ns, [n * n / s / 1e6 for n, s in zip(ns, secs)], style, color=colour, label=label, ms=4)
    figures.figure_legend(fig, axes[0, 0], ncols=3)
    ax = axes[0, 2]
    figures.log_axes(ax, "totality tax (depth 1 / depth 0)", "image side (px)", "time ratio", y=False)
    for name, colour in (("compiled", "tab:red"), ("oracle", "tab:blue")):
        ax.plot(sizes, [numbers["sizes"][n][f"{name}_d1_s"] / numbers["sizes"][n][f"{name}_d0_s"] for n in sizes],
                "o-", color=colour, label=name, ms=4)
    ax.axhline(1.0, color="k", lw=0.5)
    ax.legend(fontsize=7)
    for ax in axes[0]:
        ax.set_xticks(sizes, [str(n) for n in sizes])
        ax.minorticks_off()
    return figures.save(fig, out / "timings.png")


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    figures.require()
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
                  headers, rows, numbers, [_figure(out, numbers)], findings)
