"""The compiled kernel against the renderers a user would otherwise pick, side by side.

    python benchmarks/peers.py [--sizes 256 1024 2048] [--repeats 5] [--replot]

Same scene (default: depth 1, blinn, strict), same pixels, same machine, one
run.  Every row must first pass the ledger against the numpy oracle at 256²
(interior max |ΔI| ≤ 1e-12); its set-up (build, JIT) is timed apart from its
warm renders; rows are interleaved round by round and each time is the median
of the warm runs.  A row slower than 30 s at a size is not run at larger sizes.
Under the table, the issue's bars at 1024²: each peer against the symcompile row
that does the same job.  Writes benchmarks/results/peers.{md,json,png}.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from symcompile import Scene, ledger, render, render_numeric  # noqa: E402
from symcompile.jit.build import compiler, compiler_identity, cpu_identity, flags  # noqa: E402
from symcompile.runtime import available_cores  # noqa: E402
from symcompile.scene import write_atomic  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
TOO_SLOW_S = 30.0
LEDGER_BOUND = 1e-12
SYMENGINE_SETUP_LIMIT_S = 120
SYMENGINE_MEMORY_LIMIT = 8 << 30
BAR_SIZE = 1024
# the bars: (peer, required ratio, whether symcompile reuses its output arrays as the peer does;
# Dr.Jit's kernel-only time writes into its own cached allocations, never into fresh memory)
BARS = [("numba njit(parallel) prange", 1.5, False),
        ("Dr.Jit llvm Float64 (to numpy outputs)", 1.5, False),
        ("Dr.Jit llvm Float64 (kernel only, to sync)", 1.5, True),
        ("numpy oracle", 50.0, False)]


def symcompile_name(threads: int, reused: bool) -> str:
    return f"symcompile, {threads} threads" + (", out= (arrays reused)" if reused else "")


class Row:
    def __init__(self, name: str, render_fn: Callable, setup_s: float = 0.0, first_s: float | None = None,
                 max_size: int | None = None, threads: str = "", first_warm_s: float | None = None):
        self.name, self.render, self.setup_s, self.first_s = name, render_fn, setup_s, first_s
        self.first_warm_s = first_warm_s  # a JIT's first call with its on-disk kernel cache already warm
        self.max_size, self.threads = max_size, threads
        self.times: dict[int, list[float]] = {}
        self.ledger: dict | None = None
        self.skipped: dict[int, str] = {}


def _symengine_probe(queue) -> None:  # runs in a child process with a memory limit
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (SYMENGINE_MEMORY_LIMIT, SYMENGINE_MEMORY_LIMIT))
    try:
        from benchmarks.ports.symbolic_peers import SymEngineLLVM

        SymEngineLLVM(Scene())
        queue.put("ok")
    except MemoryError:
        queue.put(f"out of memory (limit {SYMENGINE_MEMORY_LIMIT >> 30} GiB)")
    except Exception as err:  # noqa: BLE001 - reported as the row's result
        queue.put(f"{type(err).__name__}: {err}")


def symengine_row(scene: Scene) -> Row | str:
    """Try SymEngine's set-up in a bounded child first: fed the truth values as Booleans it once
    exhausted the machine on these expressions, and a regression should fail the row, not the run."""
    ctx = multiprocessing.get_context("spawn")  # a fresh interpreter: no inherited JIT threads
    queue = ctx.Queue()
    child = ctx.Process(target=_symengine_probe, args=(queue,))
    start = time.perf_counter()
    child.start()
    child.join(SYMENGINE_SETUP_LIMIT_S)
    if child.is_alive():
        child.kill()
        child.join()
        return f"Lambdify set-up did not finish in {SYMENGINE_SETUP_LIMIT_S} s"
    outcome = queue.get() if not queue.empty() else f"set-up process died (exit {child.exitcode})"
    if outcome != "ok":
        return f"Lambdify set-up failed after {time.perf_counter() - start:.0f} s: {outcome}"
    from benchmarks.ports.symbolic_peers import SymEngineLLVM

    se = SymEngineLLVM(scene)
    return Row("SymEngine Lambdify llvm, cse (per point)", se.render, setup_s=se.setup_s, threads="1")


COLD_DRJIT = """
import sys, time
sys.path.insert(0, sys.argv[1])
from benchmarks.ports.drjit_port import render_drjit
from symcompile import Scene
import drjit  # noqa: F401 - imported outside the clock
start = time.perf_counter()
render_drjit(Scene(), 256, 256)
print(time.perf_counter() - start)
"""


def drjit_cold_first_call() -> float:
    """Dr.Jit's first call in a fresh process whose on-disk kernel cache ($HOME/.drjit) is empty."""
    with tempfile.TemporaryDirectory() as home:
        out = subprocess.run([sys.executable, "-c", COLD_DRJIT, str(ROOT)], capture_output=True, text=True,
                             check=True, env={**os.environ, "HOME": home})
    return float(out.stdout.split()[-1])


def build_rows(scene: Scene, threads: int) -> tuple[list[Row], dict[str, str]]:
    from benchmarks.ports.drjit_port import render_drjit
    from benchmarks.ports.numba_port import render_numba
    from benchmarks.ports.symbolic_peers import Lambdified
    from symcompile.oracle.loop import render_loop

    failed: dict[str, str] = {}
    rows = [Row("numeric loop (Cell 1 style)", render_loop, max_size=256, threads="1"),
            Row("numpy oracle", render_numeric, threads="numpy")]
    lam = Lambdified(scene)
    rows.append(Row("sympy.lambdify numpy, cse", lam.render, setup_s=lam.setup_s, threads="numpy"))
    se = symengine_row(scene)
    if isinstance(se, Row):
        rows.append(se)
    else:
        failed["SymEngine Lambdify llvm, cse (per point)"] = se
    t = time.perf_counter()
    render_numba(scene, 8, 8)
    rows.append(Row("numba njit(parallel) prange", render_numba, setup_s=time.perf_counter() - t,
                    threads=str(threads)))
    cold = drjit_cold_first_call()
    t = time.perf_counter()
    render_drjit(scene, 256, 256)
    warm = time.perf_counter() - t
    rows.append(Row("Dr.Jit llvm Float64 (to numpy outputs)", render_drjit, first_s=cold, first_warm_s=warm,
                    threads=str(threads)))
    rows.append(Row("Dr.Jit llvm Float64 (kernel only, to sync)",
                    lambda s, w, h: render_drjit(s, w, h, numpy_outputs_timed=False), first_s=cold,
                    first_warm_s=warm, threads=str(threads)))
    t = time.perf_counter()
    render(scene, 8, 8)
    setup = time.perf_counter() - t
    rows.append(Row("symcompile, 1 thread", lambda s, w, h: render(s, w, h, threads=1), setup_s=setup,
                    threads="1"))
    rows.append(Row(symcompile_name(threads, False), lambda s, w, h: render(s, w, h, threads=threads),
                    setup_s=setup, threads=str(threads)))
    reused: dict[tuple[int, int], object] = {}

    def render_into(s: Scene, w: int, h: int):  # as a frame loop would: the last frame's arrays, out=
        reused[w, h] = render(s, w, h, threads=threads, out=reused.get((w, h)))
        return reused[w, h]

    rows.append(Row(symcompile_name(threads, True), render_into, setup_s=setup, threads=str(threads)))
    return rows, failed


def check(rows: list[Row], scene: Scene, failed: dict[str, str]) -> list[Row]:
    ref = render_numeric(scene, 256, 256)
    passed = []
    for row in rows:
        led = ledger(row.render(scene, 256, 256), ref)
        row.ledger = {"interior_max": led.interior_max, "flips": led.flips}
        if led.interior_max <= LEDGER_BOUND and led.flips <= 0.002 * led.pixels:
            passed.append(row)
        else:
            failed[row.name] = f"fails the ledger: interior max {led.interior_max:.2e}, {led.flips} flips"
    return passed


def measure(rows: list[Row], scene: Scene, sizes: list[int], repeats: int) -> None:
    for n in sizes:
        active = []
        for row in rows:
            if row.max_size is not None and n > row.max_size:
                row.skipped[n] = f"run at {row.max_size}² only"
            elif any(v for s, v in row.times.items() if s < n and statistics.median(v) > TOO_SLOW_S):
                row.skipped[n] = f"slower than {TOO_SLOW_S:.0f} s at a smaller size"
            else:
                active.append(row)
        for row in active:  # untimed warm-up: a JIT that specialises on the size (Dr.Jit) pays here
            if row.max_size is None:
                row.render(scene, n, n)
        for _ in range(repeats):  # interleaved: A B C … A B C …
            for row in active:
                if row.times.get(n) and row.times[n][-1] > TOO_SLOW_S:
                    continue  # one over-long run is measurement enough
                row.times.setdefault(n, []).append(row.render(scene, n, n).seconds)
        print(f"  {n}² done", flush=True)


def machine() -> dict[str, str]:
    import numpy

    versions = {"python": platform.python_version(), "numpy": numpy.__version__}
    for mod in ("numba", "drjit", "symengine", "sympy"):
        try:
            versions[mod] = __import__(mod).__version__
        except ImportError:
            versions[mod] = "not installed"
    return {"cpu": cpu_identity().split(" | ")[0], "cores": str(available_cores()),
            "compiler": compiler_identity(tuple(compiler())), "flags": " ".join(flags()),
            "platform": platform.platform(), **versions}


def report(rows: list[Row], failed: dict[str, str], sizes: list[int], threads: int, repeats: int) -> str:
    info = machine()
    by_name = {row.name: row for row in rows}
    best = by_name[symcompile_name(threads, False)]
    lines = ["# Peers: the default scene (depth 1, blinn, strict), Mpix/s (higher is better)", "",
             f"Machine: {info['cpu']}; {info['cores']} cores; threads for parallel rows: {threads}.  ",
             f"Compiler: {info['compiler']}; flags: `{info['flags']}`.  ",
             "Versions: " + ", ".join(f"{k} {info[k]}" for k in ("python", "numpy", "sympy", "numba", "drjit",
                                                                  "symengine")) + ".  ",
             f"Warm renders, median of {repeats}, rows interleaved; set-up (build/JIT) apart. "
             f"Ratio = that row's time / {best.name}'s time at the same size.", ""]
    head = ["row", "threads", "set-up s", "ledger 256²"] + [f"{n}² Mpix/s" for n in sizes] + \
        [f"{n}² ratio" for n in sizes]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        setup = f"{row.setup_s:.2f}" if row.first_s is None else f"first call {row.first_s:.2f}"
        if row.first_warm_s is not None:
            setup += f" (cache cold; warm {row.first_warm_s:.2f})"
        cells = [row.name, row.threads, setup, f"{row.ledger['interior_max']:.1e} / {row.ledger['flips']} flips"]
        for n in sizes:
            cells.append(f"{n * n / 1e6 / statistics.median(row.times[n]):.2f}" if n in row.times else "—")
        for n in sizes:
            cells.append(f"{statistics.median(row.times[n]) / statistics.median(best.times[n]):.1f}x"
                         if n in row.times and n in best.times else "—")
        lines.append("| " + " | ".join(cells) + " |")
    for name, why in failed.items():
        lines.append(f"| {name} | | — | {why} |" + " — |" * (2 * len(sizes)))
    lines += bars_table(rows, threads)
    notes = [f"{row.name}: {n}² {why}" for row in rows for n, why in row.skipped.items()]
    if notes:
        lines += ["", "Not run: " + "; ".join(notes) + "."]
    return "\n".join(lines) + "\n"


def bar_ratios(rows: list[Row], threads: int) -> list[dict]:
    """The issue's bars at BAR_SIZE², each peer against the symcompile row that does the same job."""
    by_name = {row.name: row for row in rows}
    result = []
    for peer, bar, reused in BARS:
        ours, theirs = by_name.get(symcompile_name(threads, reused)), by_name.get(peer)
        measured = all(r is not None and BAR_SIZE in r.times for r in (ours, theirs))
        ratio = (statistics.median(theirs.times[BAR_SIZE]) / statistics.median(ours.times[BAR_SIZE])
                 if measured else None)
        result.append({"peer": peer, "against": ours.name if ours else None, "ratio": ratio, "bar": bar,
                       "met": ratio is not None and ratio >= bar})
    return result


def bars_table(rows: list[Row], threads: int) -> list[str]:
    lines = ["", f"Bars at {BAR_SIZE}² (peer's median time / symcompile's, this run):", "",
             "| peer | against | ratio | bar | met |", "|---|---|---|---|---|"]
    for b in bar_ratios(rows, threads):
        ratio = "not measured" if b["ratio"] is None else f"{b['ratio']:.2f}x"
        lines.append(f"| {b['peer']} | {b['against'] or '—'} | {ratio} | {b['bar']:g}x | "
                     f"{'yes' if b['met'] else 'NO'} |")
    return lines


def plot(rows: list[Row], sizes: list[int], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4.5))
    for k, row in enumerate(rows):
        ns = [n for n in sizes if n in row.times]
        ax.plot(ns, [n * n / 1e6 / statistics.median(row.times[n]) for n in ns], marker="os^vD"[k % 5],
                linestyle="-" if row.name.startswith("symcompile") else "--", label=row.name)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xticks(sizes, [f"{n}²" for n in sizes])
    ax.set_xlabel("image size")
    ax.set_ylabel("Mpix/s")
    ax.set_title("default scene, depth 1 — warm renders")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 1024, 2048])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--replot", action="store_true", help="redraw peers.png from peers.json, measure nothing")
    args = parser.parse_args()
    if args.replot:
        saved = json.loads((RESULTS / "peers.json").read_text())
        rows = []
        for r in saved["rows"]:
            rows.append(Row(r["name"], lambda *a: None))
            rows[-1].times = {int(n): v for n, v in r["times_s"].items()}
        plot(rows, saved["sizes"], RESULTS / "peers.png")
        return 0
    if args.repeats < 1 or any(n < 1 for n in args.sizes):
        parser.error("--sizes and --repeats must be positive")
    scene, threads = Scene(), available_cores()
    print("building rows …", flush=True)
    rows, failed = build_rows(scene, threads)
    rows = check(rows, scene, failed)
    print("measuring …", flush=True)
    measure(rows, scene, sorted(args.sizes), args.repeats)
    text = report(rows, failed, sorted(args.sizes), threads, args.repeats)
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_atomic(RESULTS / "peers.md", text.encode())
    payload = {"machine": machine(), "sizes": sorted(args.sizes), "repeats": args.repeats, "threads": threads,
               "failed": failed, "bars": bar_ratios(rows, threads),
               "rows": [{"name": r.name, "threads": r.threads, "setup_s": r.setup_s, "first_call_s": r.first_s,
                         "first_call_warm_cache_s": r.first_warm_s, "ledger_256": r.ledger, "times_s": r.times,
                         "skipped": r.skipped} for r in rows]}
    write_atomic(RESULTS / "peers.json", (json.dumps(payload, indent=2) + "\n").encode())
    plot(rows, sorted(args.sizes), RESULTS / "peers.png")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
