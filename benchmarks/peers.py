"""The compiled kernel against the renderers a user would otherwise pick, side by side.

    python benchmarks/peers.py [--sizes 64 256 1024 2048] [--repeats 7] [--replot]

Same scene (default: depth 1, blinn, strict), same pixels, same machine, one
run.  Every row must first pass the ledger against the numpy oracle at 256²
(interior max |ΔI| ≤ 1e-12); its set-up (build, JIT) is timed apart from its
warm renders; rows are interleaved round by round, every call is followed by a
pause (Dr.Jit's worker threads spin for ~20 ms after a call returns), and each
time is the median of the warm runs.  A row slower than 30 s at a size is not
run at larger sizes.  Under the table: the symcompile rows against the derived
limit (benchmarks/limit.py: the kernel's operation mix on this image and the
machine's measured throughputs), and issue 12's bars.
Writes benchmarks/results/peers.{md,json,png}.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import multiprocessing
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.wake import cold_start, wake_latency  # noqa: E402
from symcompile import Scene, ledger, render, render_numeric  # noqa: E402
from symcompile.jit.build import compiler, compiler_identity, cpu_identity, flags  # noqa: E402
from symcompile.runtime import available_cores  # noqa: E402
from symcompile.scene import write_atomic  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
TOO_SLOW_S = 30.0
LEDGER_BOUND = 1e-12
SYMENGINE_SETUP_LIMIT_S = 120
SYMENGINE_MEMORY_LIMIT = 8 << 30
PAUSE_S = 0.05  # after every call of every row: Dr.Jit's workers keep a core busy ~20 ms after returning
BAR_SIZE, SMALL_SIZE, TINY_SIZE = 1024, 256, 64
NUMBA = "numba njit(parallel) prange, arrays reused"
DRJIT_NUMPY = "Dr.Jit llvm Float64, frozen (to numpy views)"
DRJIT_KERNEL = "Dr.Jit llvm Float64, frozen (to sync, outputs in Dr.Jit arrays)"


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
from benchmarks.ports.drjit_port import DrJitRenderer
from symcompile import Scene
import drjit  # noqa: F401 - imported outside the clock
start = time.perf_counter()
DrJitRenderer(Scene()).render(Scene(), 256, 256)
print(time.perf_counter() - start)
"""


def drjit_cold_first_call() -> float:
    """Dr.Jit's first call in a fresh process whose on-disk kernel cache ($HOME/.drjit) is empty."""
    with tempfile.TemporaryDirectory() as home:
        out = subprocess.run([sys.executable, "-c", COLD_DRJIT, str(ROOT)], capture_output=True, text=True,
                             check=True, env={**os.environ, "HOME": home})
    return float(out.stdout.split()[-1])


def build_rows(scene: Scene, threads: int) -> tuple[list[Row], dict[str, str], dict]:
    """The rows, the rows that could not be built, and what the Dr.Jit kernel check found."""
    from benchmarks.ports.drjit_port import DrJitRenderer
    from benchmarks.ports.numba_port import render_numba
    from benchmarks.ports.symbolic_peers import Lambdified
    from symcompile.oracle.per_pixel import render_loop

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
    rows.append(Row(NUMBA, lambda s, w, h: render_numba(s, w, h, reuse=True), setup_s=time.perf_counter() - t,
                    threads=str(threads)))
    cold = drjit_cold_first_call()
    dj = DrJitRenderer(scene)
    t = time.perf_counter()
    dj.render(scene, 256, 256)
    warm = time.perf_counter() - t
    kernel_check = dj.check_kernel(256, 256)
    if kernel_check["launches"] != 1 or not kernel_check["replayed"] or kernel_check["float32_in_ir"]:
        failed[DRJIT_KERNEL] = f"not one float64 kernel per call: {kernel_check}"
    else:
        rows.append(Row(DRJIT_NUMPY, dj.render, first_s=cold, first_warm_s=warm, threads=str(threads)))
        rows.append(Row(DRJIT_KERNEL, lambda s, w, h: dj.render(s, w, h, numpy_outputs_timed=False),
                        first_s=cold, first_warm_s=warm, threads=str(threads)))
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
    return rows, failed, kernel_check


def check(rows: list[Row], scene: Scene, failed: dict[str, str]) -> list[Row]:
    ref = render_numeric(scene, 256, 256)
    passed = []
    for row in rows:
        led = ledger(row.render(scene, 256, 256), ref)
        time.sleep(PAUSE_S)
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
        for row in active:  # untimed warm-ups: a JIT that specialises on the size (Dr.Jit) pays here; twice,
            if row.max_size is None:  # as Dr.Jit's frozen function may record again on its first call back
                for _ in range(2):
                    row.render(scene, n, n)
                    time.sleep(PAUSE_S)
        for _ in range(repeats):  # interleaved: A B C … A B C …
            for row in active:
                if row.times.get(n) and row.times[n][-1] > TOO_SLOW_S:
                    continue  # one over-long run is measurement enough
                row.times.setdefault(n, []).append(row.render(scene, n, n).seconds)
                time.sleep(PAUSE_S)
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


def median_s(row: Row | None, n: int) -> float | None:
    return statistics.median(row.times[n]) if row is not None and n in row.times else None


def report(rows: list[Row], failed: dict[str, str], sizes: list[int], threads: int, repeats: int,
           limits: Limits, kernel_check: dict, note: str = "", wake: dict | None = None) -> str:
    info = machine()
    best = {row.name: row for row in rows}[symcompile_name(threads, True)]
    lines = ["# Peers: the default scene (depth 1, blinn, strict), Mpix/s (higher is better)", ""]
    if note:
        lines += [f"**{note}**", ""]
    lines += [f"Machine: {info['cpu']}; {info['cores']} cores; threads for parallel rows: {threads}.  ",
              f"Compiler: {info['compiler']}; flags: `{info['flags']}`.  ",
              "Versions: " + ", ".join(f"{k} {info[k]}" for k in ("python", "numpy", "sympy", "numba", "drjit",
                                                                   "symengine")) + ".  ",
              f"Warm renders, median of {repeats}, rows interleaved, a {PAUSE_S * 1e3:.0f} ms pause after every "
              f"call; set-up (build/JIT) apart. Ratio = that row's time / {best.name}'s time at the same size.",
              ""]
    if wake and wake.get("before") and wake.get("after"):
        lines[-1:-1] = [f"Waking a thread on the other CPU after a {PAUSE_S * 1e3:.0f} ms sleep "
                        f"(`benchmarks/wake.py`, the floor of any hand-off to a helper): median "
                        f"{wake['before']['median_us']:.0f} µs before the measurements, "
                        f"{wake['after']['median_us']:.0f} µs after."
                        + (f" A tiny numpy operation (64 doubles) took {wake['cold']['warm_us']:.1f} µs back to back "
                           f"and {wake['cold']['after_pause_us']:.1f} µs right after the same sleep "
                           "(`wake.py`'s cold_start: the first work after a pause runs on cold caches)."
                           if wake.get("cold") else "")]
    head = ["row", "threads", "set-up s", "ledger 256²"] + [f"{n}² Mpix/s" for n in sizes] + \
        [f"{n}² ratio" for n in sizes]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        setup = f"{row.setup_s:.2f}" if row.first_s is None else f"first call {row.first_s:.2f}"
        if row.first_warm_s is not None:
            setup += f" (cache cold; warm {row.first_warm_s:.2f})"
        cells = [row.name, row.threads, setup, f"{row.ledger['interior_max']:.1e} / {row.ledger['flips']} flips"]
        cells += [f"{n * n / 1e6 / median_s(row, n):.2f}" if n in row.times else "—" for n in sizes]
        cells += [f"{median_s(row, n) / median_s(best, n):.1f}x" if n in row.times and n in best.times else "—"
                  for n in sizes]
        lines.append("| " + " | ".join(cells) + " |")
    for name, why in failed.items():
        lines.append(f"| {name} | | — | {why} |" + " — |" * (2 * len(sizes)))
    notes = [f"{row.name}: {n}² {why}" for row in rows for n, why in row.skipped.items()]
    if notes:
        lines += ["", "Not run: " + "; ".join(notes) + "."]
    lines += ["", f"Dr.Jit's kernel, checked at 256² (Dr.Jit's kernel history): a warm call "
              f"{'replays the frozen recording (no tracing)' if kernel_check['replayed'] else 'TRACES AGAIN'}, "
              f"launches {kernel_check['launches']} kernel(s), {kernel_check['cache_hits']} from the cache, "
              f"{kernel_check['operations']} IR operations; float32 in its LLVM IR: "
              f"{'YES' if kernel_check['float32_in_ir'] else 'none'}."]
    lines += limit_table(rows, sizes, limits) + bars_table(bar_results(rows, threads, limits))
    return "\n".join(lines) + "\n"


class Limits:
    """The derived limit of the symcompile rows' kernel at each size, and the machine it was measured on."""

    def __init__(self, scene: Scene, sizes: list[int]):
        from benchmarks.limit import bound, derive_mix, measure_machine
        from symcompile.runtime import variant_of

        self.machine = measure_machine()
        self.variant = variant_of(scene)
        self.mix = {n: derive_mix(self.variant, n, scene, lanes=self.machine.lanes) for n in sizes}
        self.bound = {n: bound(self.mix[n].per_pixel, self.machine, available_cores()) for n in sizes}

    def cycles_per_pixel(self, row: Row, n: int) -> float | None:
        """Core cycles a pixel took: time × clock × the row's threads / pixels."""
        t = median_s(row, n)
        return None if t is None else t * self.machine.clock_ghz * 1e9 * int(row.threads) / (n * n)

    def fraction(self, row: Row, n: int) -> float | None:
        measured = self.cycles_per_pixel(row, n)
        return None if measured is None else self.bound[n].cycles_per_pixel / measured

    def as_json(self) -> dict:
        return {"variant": self.variant.name, "machine": dataclasses.asdict(self.machine),
                "sizes": {n: {"mix": dataclasses.asdict(self.mix[n]), "bound": dataclasses.asdict(self.bound[n])}
                          for n in self.mix}}


def limit_table(rows: list[Row], sizes: list[int], limits: Limits) -> list[str]:
    from benchmarks.limit import flops

    m, mix = limits.machine, limits.mix[max(sizes)]
    ops = mix.per_pixel
    lines = ["", f"Against the derived limit (`python benchmarks/limit.py`): the kernel {limits.variant.name} "
             f"executes per pixel at {mix.size}² (guards measured per {mix.lanes}-pixel block on this image) "
             f"{ops.get('sqrt', 0):.2f} sqrt, {ops.get('div', 0):.2f} div, {ops.get('sin', 0):.2f} sin, "
             f"{ops.get('pow_loop', 0):.2f} power loops (exponent {mix.pow_exponent:g}), {flops(ops):.0f} flops "
             f"and {sum(ops.get(k, 0) for k in ('cmp', 'select', 'logic', 'max')):.0f} compares/selects/mask ops.  ",
             f"Machine, measured: {m.describe()}.  ",
             "Limit = the busier of the divider (sqrt, div) and the FP pipes (flops, sines); cycles/pixel "
             "measured = median time × clock × threads / pixels; fraction = limit / measured.", "",
             "Beside it, the limit with the compares, selects and mask logic on the FP pipes too, and with "
             "each instruction kind on the pipes it was measured to use (benchmarks/machine.py's `pipes`), "
             "and the fraction of that one.", "",
             "| row | size | Mpix/s | cycles/pixel | limit cycles/pixel | limit Mpix/s | fraction of limit | "
             "limit with masks, cycles/pixel | limit on the measured pipes, cycles/pixel | fraction of it |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        if not row.name.startswith("symcompile"):
            continue
        for n in sizes:
            if n not in row.times:
                continue
            b, threads = limits.bound[n], int(row.threads)
            limit_mpix = threads * m.clock_ghz * 1e3 / b.cycles_per_pixel
            measured = limits.cycles_per_pixel(row, n)
            pipes = "— | —" if b.pipes is None else f"{b.pipes:.1f} | {100 * b.pipes / measured:.0f} %"
            lines.append(f"| {row.name} | {n}² | {n * n / 1e6 / median_s(row, n):.2f} | "
                         f"{measured:.1f} | {b.cycles_per_pixel:.1f} | {limit_mpix:.0f} | "
                         f"{100 * limits.fraction(row, n):.0f} % | {b.with_masks:.1f} | {pipes} |")
    return lines


def bar_results(rows: list[Row], threads: int, limits: Limits) -> list[dict]:
    """Issue 12's targets, each measured in this run on the render() row that writes into reused outputs."""
    by_name = {row.name: row for row in rows}
    ours = by_name.get(symcompile_name(threads, True))

    def ratio(peer: str, n: int) -> float | None:
        a, b = median_s(by_name.get(peer), n), median_s(ours, n)
        return None if a is None or b is None else a / b

    small, big = median_s(ours, SMALL_SIZE), median_s(ours, BAR_SIZE)
    tiny = median_s(ours, TINY_SIZE)
    n = BAR_SIZE
    fraction = limits.fraction(ours, n) if ours is not None and n in limits.bound else None
    per_pixel = None if small is None or big is None else (small / SMALL_SIZE**2) / (big / BAR_SIZE**2)
    bars = [
        {"target": f"{n}²: Dr.Jit (to sync, its own reused outputs) / render(out=)", "measured": ratio(DRJIT_KERNEL, n),
         "bar": 3.0, "higher_is_better": True, "unit": "x"},
        {"target": f"{n}²: numba (arrays reused) / render(out=)", "measured": ratio(NUMBA, n), "bar": 10.0,
         "higher_is_better": True, "unit": "x"},
        {"target": f"{n}²: render(out=) as a fraction of the derived limit", "measured": fraction, "bar": 0.6,
         "higher_is_better": True, "unit": "%"},
        {"target": f"render(out=) per-pixel cost, {SMALL_SIZE}² / {BAR_SIZE}²", "measured": per_pixel,
         "bar": 1 / 0.7, "higher_is_better": False, "unit": "x"},
        {"target": f"render(out=) at {TINY_SIZE}², seconds", "measured": tiny, "bar": 100e-6,
         "higher_is_better": False, "unit": "s"},
    ]
    for b in bars:
        m = b["measured"]
        b["met"] = None if m is None else (m >= b["bar"] if b["higher_is_better"] else m <= b["bar"])
    return bars


def _fmt(value: float, unit: str) -> str:
    if unit == "%":
        return f"{100 * value:.0f} %"
    if unit == "s":
        return f"{value * 1e6:.0f} µs"
    return f"{value:.2f}x"


def bars_table(bars: list[dict]) -> list[str]:
    lines = ["", "Issue 12's bars (this run):", "", "| target | measured | bar | met |", "|---|---|---|---|"]
    for b in bars:
        measured, met = b["measured"], b["met"]
        sign = "≥" if b["higher_is_better"] else "≤"
        lines.append(f"| {b['target']} | {'not measured' if measured is None else _fmt(measured, b['unit'])} | "
                     f"{sign} {_fmt(b['bar'], b['unit'])} | {'—' if met is None else 'yes' if met else 'NO'} |")
    return lines


def plot(rows: list[Row], sizes: list[int], path: Path, limit_mpix: dict[int, float] | None = None,
         note: str = "") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4.5))
    for k, row in enumerate(rows):
        ns = [n for n in sizes if n in row.times]
        ax.plot(ns, [n * n / 1e6 / statistics.median(row.times[n]) for n in ns], marker="os^vD"[k % 5],
                linestyle="-" if row.name.startswith("symcompile") else "--", label=row.name)
    if limit_mpix:
        ns = sorted(limit_mpix)
        ax.plot(ns, [limit_mpix[n] for n in ns], color="black", linestyle=":", label="derived limit, all cores")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xticks(sizes, [f"{n}²" for n in sizes])
    ax.set_xlabel("image size")
    ax.set_ylabel("Mpix/s")
    ax.set_title("default scene, depth 1 — warm renders" + ("\n" + textwrap.fill(note, 70) if note else ""),
                 fontsize=9 if note else None)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[TINY_SIZE, SMALL_SIZE, BAR_SIZE, 2048])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--replot", action="store_true", help="redraw peers.png from peers.json, measure nothing")
    parser.add_argument("--note", default="", help="a line written at the top of the results (e.g. 'smoke run')")
    args = parser.parse_args()
    if args.replot:
        saved = json.loads((RESULTS / "peers.json").read_text())
        rows = []
        for r in saved["rows"]:
            rows.append(Row(r["name"], lambda *a: None))
            rows[-1].times = {int(n): v for n, v in r["times_s"].items()}
        limit = {int(n): s["bound"]["mpix_s"] for n, s in saved.get("limit", {}).get("sizes", {}).items()}
        plot(rows, saved["sizes"], RESULTS / "peers.png", limit, saved.get("note", ""))
        return 0
    if args.repeats < 1 or any(n < 1 for n in args.sizes):
        parser.error("--sizes and --repeats must be positive")
    scene, threads = Scene(), available_cores()
    sizes = sorted(set(args.sizes))
    print("building rows …", flush=True)
    rows, failed, kernel_check = build_rows(scene, threads)
    rows = check(rows, scene, failed)
    print("deriving the limit …", flush=True)
    limits = Limits(scene, sizes)
    print("measuring …", flush=True)
    wake = {"before": wake_latency(PAUSE_S * 1e3)}
    measure(rows, scene, sizes, args.repeats)
    wake["after"] = wake_latency(PAUSE_S * 1e3)
    wake["cold"] = cold_start(PAUSE_S * 1e3)
    text = report(rows, failed, sizes, threads, args.repeats, limits, kernel_check, args.note, wake)
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_atomic(RESULTS / "peers.md", text.encode())
    payload = {"note": args.note, "machine": machine(), "wake_latency": wake, "sizes": sizes, "repeats": args.repeats,
               "threads": threads,
               "pause_s": PAUSE_S, "failed": failed, "drjit_kernel_check": kernel_check,
               "bars": bar_results(rows, threads, limits), "limit": limits.as_json(),
               "rows": [{"name": r.name, "threads": r.threads, "setup_s": r.setup_s, "first_call_s": r.first_s,
                         "first_call_warm_cache_s": r.first_warm_s, "ledger_256": r.ledger, "times_s": r.times,
                         "skipped": r.skipped} for r in rows]}
    write_atomic(RESULTS / "peers.json", (json.dumps(payload, indent=2) + "\n").encode())
    plot(rows, sizes, RESULTS / "peers.png", {n: b.mpix_s for n, b in limits.bound.items()}, args.note)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
