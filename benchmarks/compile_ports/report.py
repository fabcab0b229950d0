"""Tables, the issue's bars and the plot for benchmarks/compile_peers.py, all from its JSON payload.

Everything here reads the payload only, so a saved compile_peers.json can be
re-rendered without measuring again.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

from symcompile.scene import write_atomic

ROOT = Path(__file__).resolve().parents[2]
BAR_WORKLOAD = "pendulum10"
PACKAGES = ("numpy", "sympy", "pydy", "numba", "llvmlite", "symengine", "jax", "jaxlib", "casadi", "Cython",
            "matplotlib", "symcompile")


MATRICES_ROW = "symcompile, [M, F] matrices (points first), out= (reused)"


def symc_name(threads: int, reuse: bool) -> str:
    return (f"symcompile, {threads} thread" + ("s" if threads > 1 else "")
            + (", out= (reused)" if reuse else ", fresh outputs"))


def row_record(p: Any) -> dict:
    return {"name": p.name, "threads": p.threads, "build_s": p.build_s, "notes": p.notes, "check": p.check,
            "scalar_check": p.scalar_check, "arrays": p.arrays, "times_s": p.times, "first_call_s": p.first_call,
            "skipped": p.skipped, "one_state_s": p.one_state_s}


def machine() -> dict:
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info = {"cpu": cpu, "cores": str(len(os.sched_getaffinity(0))), "platform": platform.platform(),
            "python": platform.python_version()}
    try:
        info["gcc"] = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        info["gcc"] = "not found"
    for pkg in PACKAGES:
        try:
            info[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            info[pkg] = "not installed"
    git = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain"], capture_output=True, text=True)
    info["commit"] = git.stdout.strip() + (" (dirty)" if dirty.stdout.strip() else "")
    return info


def _median(xs: list[float] | None) -> float | None:
    return statistics.median(xs) if xs else None


def _rows(payload: dict, workload: str) -> dict[str, dict]:
    return {r["name"]: r for r in payload["workloads"].get(workload, {}).get("rows", [])}


def _time(row: dict | None, n: int) -> float | None:
    return _median(row["times_s"].get(n) or row["times_s"].get(str(n))) if row else None


def bars(payload: dict) -> list[dict]:
    """The issue's targets on the 10-link pendulum, as measured in this run (None: not measured)."""
    cores = payload["threads"]
    rs = _rows(payload, BAR_WORKLOAD)
    reused, fresh = rs.get(symc_name(cores, True)), rs.get(symc_name(cores, False))
    lam, jax_row = rs.get("sympy.lambdify numpy, cse"), rs.get("JAX jit (x64, CPU)")
    math_row = rs.get("sympy.lambdify math, cse")
    one = _median(reused["one_state_s"]) if reused else None
    as_matrices = _median(rs[MATRICES_ROW]["one_state_s"]) if MATRICES_ROW in rs else None
    lam_math = _median(math_row["one_state_s"]) if math_row else None
    overhead = payload.get("overhead", {}).get("rows", {}).get(symc_name(cores, True))
    wl = payload["workloads"].get(BAR_WORKLOAD, {})
    floor = wl.get("floor", {}).get(1_000_000) or wl.get("floor", {}).get("1000000")
    cached = (wl.get("cached_build") or {}).get("compile_s")

    def ratio(a: float | None, b: float | None) -> float | None:
        return a / b if a is not None and b is not None else None

    out = [("one state (a list of 506 scalars): µs per call", one and one * 1e6, "≤ 5 µs", lambda v: v <= 5,
            "{:.2f} µs"),
           ("one state (a list): lambdify(math) ÷ symcompile", ratio(lam_math, one), "≥ 10× (aim 30×)",
            lambda v: v >= 10, "{:.1f}×"),
           ("one state ([M, F], two arrays): µs per call", as_matrices and as_matrices * 1e6, "≤ 5 µs",
            lambda v: v <= 5, "{:.2f} µs"),
           ("one state ([M, F]): lambdify(math) ÷ symcompile", ratio(lam_math, as_matrices), "≥ 10× (aim 30×)",
            lambda v: v >= 10, "{:.1f}×"),
           ("per-call overhead (x*y + 1)", overhead and overhead * 1e6, "single-digit µs", lambda v: v < 10,
            "{:.2f} µs"),
           ("1e4 states: lambdify(numpy, cse) ÷ symcompile (out=)", ratio(_time(lam, 10_000), _time(reused, 10_000)),
            "≥ 10×", lambda v: v >= 10, "{:.1f}×"),
           ("1e4 states: JAX jit ÷ symcompile (fresh outputs, as JAX)", ratio(_time(jax_row, 10_000),
                                                                             _time(fresh, 10_000)),
            "≥ 10×", lambda v: v >= 10, "{:.1f}×"),
           ("1e6 states: symcompile (out=) ÷ memory-write floor",
            ratio(_time(reused, 1_000_000), _median(floor["fill_s"]) if floor else None), "≤ 1.3×",
            lambda v: v <= 1.3, "{:.2f}×"),
           ("1e6 states: lambdify(numpy, cse) ÷ symcompile (out=)", ratio(_time(lam, 1_000_000),
                                                                         _time(reused, 1_000_000)),
            "≥ 5×", lambda v: v >= 5, "{:.1f}×"),
           ("cold build (compile + first call, empty cache)", reused and reused["build_s"], "≤ 15 s",
            lambda v: v <= 15, "{:.2f} s"),
           ("cached build in a new process (compile())", cached, "≤ 0.1 s", lambda v: v <= 0.1, "{:.3f} s")]
    return [{"target": t, "measured": None if v is None else fmt.format(v), "value": v, "bar": bar,
             "met": v is not None and bool(test(v))} for t, v, bar, test, fmt in out]


def _n(n: int | str) -> str:
    """10000 → 1e4 (sizes in headings and notes)."""
    mantissa, exponent = f"{int(n):.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _met(b: dict) -> str:
    return "—" if b["value"] is None else "yes" if b["met"] else "NO"


def _mpts(n: int, t: float | None) -> str:
    return "—" if t is None else f"{n / 1e6 / t:.3g}"


def _workload_md(payload: dict, name: str) -> list[str]:
    wl, sizes, cores = payload["workloads"][name], payload["sizes"], payload["threads"]
    info = wl["info"]
    best = _rows(payload, name).get(symc_name(cores, True))
    lines = [f"## {info['title']}", "",
             f"Source: {info['source']}.  {info['args']} args ({info['point_args']} per point, the rest scalars), "
             f"{info['outputs']} outputs; {info['tree_nodes']:,} tree nodes, {info['dag_nodes']:,} distinct.  ",
             f"Reference for the error column: {wl['reference']}; a row is timed only if its max rel err ≤ "
             f"{info['pass_rel']:g} with ≤ 0.2 % of points off by > {info['flip_rel']:g}.", ""]
    head = ["row", "threads", "cold build s", "max rel err (points off)"] + [f"{_n(n)} Mpts/s" for n in sizes] + \
        [f"{_n(n)} ratio" for n in sizes]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in wl["rows"]:
        chk = r["check"] or r["scalar_check"]
        cells = [r["name"], r["threads"], f"{r['build_s']:.2f}", f"{chk['max_rel']:.1e} ({chk['flips']})"]
        cells += [_mpts(n, _time(r, n)) if r["arrays"] else "scalar only" for n in sizes]
        cells += [f"{_time(r, n) / _time(best, n):.2f}x" if _time(r, n) and _time(best, n) else "—" for n in sizes]
        lines.append("| " + " | ".join(cells) + " |")
    fl = {int(k): v for k, v in wl["floor"].items()}
    cells = ["memory-write floor: `fill` of the reused output", "1", "—", "—"]
    cells += [_mpts(n, _median(fl[n]["fill_s"])) if n in fl else "—" for n in sizes]
    cells += [f"{_median(fl[n]['fill_s']) / _time(best, n):.2f}x" if n in fl and _time(best, n) else "—"
              for n in sizes]
    lines.append("| " + " | ".join(cells) + " |")
    for rname, why in wl["failed"].items():
        lines.append(f"| {rname} | | — | failed: {why} |" + " — |" * (2 * len(sizes)))
    notes = [f"{_n(n)} points: output {v['bytes'] / 1e9:.2f} GB, written at "
             f"{v['bytes'] / _median(v['fill_s']) / 1e9:.1f} GB/s" for n, v in sorted(fl.items())]
    lines += ["", "Write floor: " + "; ".join(notes) + "." if notes else "Write floor: no size run."]
    skipped = [f"{r['name']} at {_n(n)}: {why}" for r in wl["rows"] for n, why in r["skipped"].items()]
    if skipped:
        lines += ["", "Not run: " + "; ".join(skipped) + "."]
    row_notes = [f"{r['name']}: {'; '.join(r['notes'])}" for r in wl["rows"] if r["notes"]]
    firsts = [f"{r['name']}: " + ", ".join(f"{_n(n)} {t:.2f} s" for n, t in r["first_call_s"].items())
              for r in wl["rows"] if r["name"].startswith("JAX") and r["first_call_s"]]
    lines += ["", "Notes: " + " · ".join(row_notes + [f"first (untimed) call per size — {f}" for f in firsts])]
    if wl.get("cached_build"):
        lines += ["", f"symcompile in a new process with this run's kernel cache: {wl['cached_build']}."]
    math_row = _rows(payload, name).get("sympy.lambdify math, cse")
    base = _median(math_row["one_state_s"]) if math_row else None
    lines += ["", "One state (plain Python floats, one call):", "", "| row | µs per call | lambdify(math) ÷ row |",
              "|---|---|---|"]
    for r in wl["rows"]:
        t = _median(r["one_state_s"])
        lines.append(f"| {r['name']} | {t * 1e6:.2f} | {f'{base / t:.1f}x' if base else '—'} |")
    return lines + [""]


def markdown(payload: dict) -> str:
    m = payload["machine"]
    lines = ["# Compiler peers: a user's own SymPy expressions, Mpoints/s (higher is better)", "",
             f"Machine: {m['cpu']}; {m['cores']} cores; threads for parallel rows: {payload['threads']}; "
             f"{m['platform']}; {m['gcc']}.  ",
             "Versions: " + ", ".join(f"{k} {m[k]}" for k in ("python", *PACKAGES)) + f"; commit {m['commit']}.  ",
             f"Command: `{payload['command']}` ({payload['wall_s'] / 60:.1f} min"
             + (", QUICK SMOKE RUN: not a result" if payload["quick"] else "") + ").  ",
             f"Warm calls, median of {payload['repeats']}, rows interleaved, {payload['pause_s'] * 1e3:.0f} ms pause "
             "after every timed call; cold build apart (each tool's set-up from scratch). Inputs are prepared in each "
             "tool's layout outside the clock (for outputs over 1 GB just before each run, one row at a time, "
             "to bound memory); "
             "outputs go into one reused buffer where the tool can write into one. "
             f"Ratio = that row's time / {symc_name(payload['threads'], True)}'s at the same size.  ",
             f"Max rel err: |y − ref| / max(|ref|, {payload['rel_floor']:g} × max |ref| of that output) over points "
             "where both are finite (NaN/inf must match exactly); points off by more than the workload's flip bound "
             "are counted apart (points off); each workload states the agreement a row needs to be timed.", ""]
    for name in payload["workloads"]:
        lines += _workload_md(payload, name)
    for name, error in payload.get("workload_errors", {}).items():
        lines += [f"## {name}: the workload failed", "", f"`{error}` (traceback on the run's stderr)", ""]
    ov = payload["overhead"]
    lines += ["## Per-call overhead: x*y + 1 with plain floats", "", "| row | µs per call |", "|---|---|"]
    lines += [f"| {k} | {v * 1e6:.2f} |" for k, v in ov["rows"].items()]
    lines += [f"| {k} | failed: {v} |" for k, v in ov["failed"].items()]
    names = list(dict.fromkeys(r["name"] for wl in payload["workloads"].values() for r in wl["rows"]))
    names += [n for wl in payload["workloads"].values() for n in wl["failed"] if n not in names]
    wls = list(payload["workloads"])
    lines += ["", "## Cold build seconds by workload", "", "| row | " + " | ".join(wls) + " |",
              "|---|" + "---|" * len(wls)]
    for n in dict.fromkeys(names):
        cells = []
        for w in wls:
            r = _rows(payload, w).get(n)
            cells.append(f"{r['build_s']:.2f}" if r else ("failed" if n in payload["workloads"][w]["failed"] else "—"))
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    lines += ["", f"## Bars (issue 13) on {BAR_WORKLOAD}, this run", "", "| target | measured | bar | met |",
              "|---|---|---|---|"]
    lines += [f"| {b['target']} | {b['measured'] or 'not measured'} | {b['bar']} | {_met(b)} |"
              for b in payload["bars"]]
    return "\n".join(lines) + "\n"


MARKERS = "os^vDXP*h<>pd"  # distinct marker shapes, so that rows stay apart where colours look alike
FLOOR = "memory-write floor"


def row_styles(payload: dict) -> dict[str, dict]:
    """Colour, marker and line style of every row name in every panel: one style per name, everywhere.

    Names are numbered in the order they first appear across the workloads; the k-th takes the k-th
    colour of tab20 and the k-th marker, so no two names share both (a panel's own row order no
    longer picks its colours).
    """
    import matplotlib

    colours = matplotlib.colormaps["tab20"].colors
    names: list[str] = []
    for wl in payload["workloads"].values():
        names += [r["name"] for r in wl["rows"] if r["name"] not in names]
    styles = {name: {"color": colours[(2 * k) % 20 + (2 * k) // 20 % 2], "marker": MARKERS[k % len(MARKERS)],
                     "linestyle": "-" if name.startswith("symcompile") else "--"} for k, name in enumerate(names)}
    styles[FLOOR] = {"color": "black", "marker": "*", "linestyle": ":"}
    return styles


def figure(payload: dict) -> Any:
    """The warm-call panels, one per workload, with one legend below them all."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = row_styles(payload)
    names = list(payload["workloads"])
    cols = min(3, len(names))
    rows_n = -(-len(names) // cols)
    legend_cols = min(3, cols + 1)
    legend_rows = -(-len(styles) // legend_cols)
    legend_in = 0.22 * legend_rows + 0.3
    fig, axes = plt.subplots(rows_n, cols, figsize=(5.4 * cols + 1, 3.8 * rows_n + legend_in), squeeze=False)
    for ax, name in zip(axes.flat, names):
        wl = payload["workloads"][name]
        for r in wl["rows"]:
            ns = sorted(int(n) for n in r["times_s"])
            if ns:
                ax.plot(ns, [n / 1e6 / _time(r, n) for n in ns], label=r["name"], **styles[r["name"]])
        fl = {int(n): v for n, v in wl["floor"].items()}
        if fl:
            ax.plot(sorted(fl), [n / 1e6 / _median(fl[n]["fill_s"]) for n in sorted(fl)], label=FLOOR,
                    **styles[FLOOR])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("points")
        ax.set_ylabel("Mpoints/s")
        ax.set_title(name, fontsize=9)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    handles = {}
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    ordered = [name for name in styles if name in handles]
    fig.suptitle("compile peers: warm calls" + (" (quick smoke run)" if payload["quick"] else ""))
    bottom = legend_in / fig.get_figheight()
    fig.tight_layout(rect=(0, bottom, 1, 1))
    fig.legend([handles[n] for n in ordered], ordered, fontsize=7, loc="lower center", ncol=legend_cols,
               frameon=False, bbox_to_anchor=(0.5, 0.0))
    return fig


def plot(payload: dict, path: Path) -> None:
    fig = figure(payload)
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)
    import matplotlib.pyplot as plt

    plt.close(fig)


def write(payload: dict, results: Path, stem: str = "compile_peers") -> None:
    results.mkdir(parents=True, exist_ok=True)
    write_atomic(results / f"{stem}.json", (json.dumps(payload, indent=1, default=str) + "\n").encode())
    write_atomic(results / f"{stem}.md", markdown(payload).encode())
    plot(payload, results / f"{stem}.png")
