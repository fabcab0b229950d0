"""Cell 8, the second bounce priced: op counts, growth, times, the depth-2 ledger."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from symcompile import Scene, ledger, render, render_numeric
from symcompile.derive.chambers import derive_kernel
from symcompile.emit.scene_kernel import emit_c
from symcompile.jit import store
from symcompile.jit.build import compile_seconds
from symcompile.jit.scene_kernels import SCENE
from symcompile.lab import figures
from symcompile.lab.common import Result
from symcompile.passes import pipeline
from symcompile.passes.cse import census
from symcompile.runtime import render_values
from symcompile.variant import Variant

DEFAULT_SIZE = 512
DEPTHS = (0, 1, 2, 3)
REPEATS = 9


def _figure(out: Path, size: int, numbers: dict) -> str:
    depths = [d for d in DEPTHS if f"depth{d}" in numbers]
    entries = [numbers[f"depth{d}"] for d in depths]
    timed = all("compile_s" in e for e in entries)
    fig, axes = figures.figure(
        "Cell 8 — the second bounce, priced (blinn, strict, regularized)",
        "Left: operations of the kernel against bounce depth, as the composed tree and as the cse DAG. "
        "Middle: the factor each further bounce multiplies them by. Right: seconds to derive, cse"
        + (", compile" if timed else "") + f" and render {size}² (median of {numbers['repeats']} renders).", 1, 3)
    ax = axes[0, 0]
    figures.log_axes(ax, "ops vs depth", "bounce depth", "ops", x=False)
    ax.plot(depths, [e["tree_ops"] for e in entries], "o-", color="tab:blue", label="tree (composed)")
    ax.plot(depths, [e["dag_ops_cse"] for e in entries], "o-", color="tab:orange", label="DAG (cse)")
    ax.legend(fontsize=7, loc="center right")
    ax = axes[0, 1]
    figures.log_axes(ax, "growth per bounce", "bounce depth", "ops(depth) / ops(depth − 1)", x=False)
    ax.plot(depths[1:], [e["tree_growth"] for e in entries[1:]], "o-", color="tab:blue", label="tree")
    ax.plot(depths[1:], [e["dag_growth"] for e in entries[1:]], "o-", color="tab:orange", label="DAG")
    ax.axhline(1.0, color="k", lw=0.5)
    ax.legend(fontsize=7, loc="center right")
    ax = axes[0, 2]
    figures.log_axes(ax, "time vs depth", "bounce depth", "seconds", x=False)
    for key, label in (("derive_s", "derive"), ("cse_s", "cse"), ("compile_s", "compile (uncached)"),
                       ("render_s", f"render {size}²")):
        if all(key in e for e in entries):
            ax.plot(depths, [e[key] for e in entries], "o-", label=label)
    ax.legend(fontsize=7)
    for ax in axes[0]:
        ax.set_xticks(depths)
    return figures.save(fig, out / "bounce2.png")


def run(out: Path, size: int = DEFAULT_SIZE, time_compiles: bool = True, repeats: int = REPEATS) -> Result:
    """`time_compiles=False` skips the uncached compile of each depth, `repeats` sets the renders timed
    per depth (the notebook's shortcuts: a kernel with no committed C, depth 3, is regenerated per call)."""
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValueError(f"repeats: must be a positive integer, got {repeats!r}")
    figures.require()
    rows, numbers, prev = [], {"repeats": repeats}, None
    values = Scene().kernel_values()
    for depth in DEPTHS:
        v = Variant(depth=depth)
        trace = pipeline.Trace()
        t0 = time.perf_counter()
        optimised = pipeline.run(derive_kernel(v), pipeline.SCENE, trace)
        t2 = time.perf_counter()
        kernel, t1 = trace.after["dead code"]  # the derivation's named values, before numbering and cse
        compile_s = compile_seconds(v.name, emit_c(optimised, v, store.fingerprint(SCENE))) if time_compiles else None
        c_raw, c_cse = census(kernel), census(optimised)
        render_values(v, values, 8, 8)  # build and load outside the clock
        times = [render_values(v, values, size, size).seconds for _ in range(repeats)]  # noisy machine
        entry = {"tree_ops": c_cse.tree_ops, "dag_ops_named": c_raw.dag_ops, "dag_ops_cse": c_cse.dag_ops,
                 "derive_s": t1 - t0, "cse_s": t2 - t1, "render_s": statistics.median(times)}
        if compile_s is not None:
            entry["compile_s"] = compile_s
        if prev:
            entry["tree_growth"] = entry["tree_ops"] / prev["tree_ops"]
            entry["dag_growth"] = entry["dag_ops_cse"] / prev["dag_ops_cse"]
        numbers[f"depth{depth}"] = prev = entry
        rows.append([depth, entry["tree_ops"], entry["dag_ops_cse"], entry.get("tree_growth", "—"),
                     entry.get("dag_growth", "—"), entry["derive_s"], entry["cse_s"],
                     entry.get("compile_s", "not timed"), entry["render_s"]])
    scene = Scene(depth=2)
    led = ledger(render(scene, 256, 256), render_numeric(scene, 256, 256))
    numbers["depth2_ledger_256"] = {"interior_max": led.interior_max, "flips": led.flips}
    d1, d2 = numbers["depth1"], numbers["depth2"]
    findings = [
        f"Each bounce multiplies the composed tree by about {d2['tree_growth']:.0f}x "
        f"({d2['tree_ops']:.3g} ops at depth 2) but the cse DAG only by {d2['dag_growth']:.2f}x "
        f"({d2['dag_ops_cse']} ops): as a tree the second bounce is past usability, as a DAG it is not.",
        f"Depth 2 renders {size}² in {d2['render_s'] * 1e3:.1f} ms ({d2['render_s'] / d1['render_s']:.2f}x depth 1); "
        f"its ledger against the oracle at 256²: interior max {led.interior_max:.2e}, {led.flips} flips.",
    ]
    headers = ["depth", "tree ops", "DAG ops (cse)", "tree growth", "DAG growth", "derive s", "cse s",
               "compile s", f"render {size}² s"]
    return Result("bounce2", "Cell 8 — the second bounce, priced", headers, rows, numbers,
                  [_figure(out, size, numbers)], findings)
