"""float32 against float64 kernels: the same compiled function on float32 and on float64 arrays.

    python benchmarks/float32.py [--size 1000000] [--rounds 9] [--workloads scene mix]

One `compile(args, exprs)` per workload, called on the workload's points as float64 arrays and as the
same values rounded to float32 (the constants stay Python floats: numpy rounds them into a float32 call),
`out=` preallocated of the result's dtype and reused (the computation alone), threads 1 and 2.  Each
round times both dtypes at both thread counts, the order alternating round by round (float64 first in
even rounds); a timing is the median of 3 calls.  Reported: per dtype the median over rounds (min–max),
the throughput ratio float32 ÷ float64 of the medians (the float64 time over the float32 time) and the
range of the per-round ratios.  Workloads: `scene` (compile_peers' chapter scene as plain expressions,
7 outputs, branchy: Piecewise, sqrt, pow, sin) and `mix` (a polynomial/transcendental mix: a degree-9
Horner polynomial, sin/cos/exp/log/atan2/sqrt/tanh and powers of three variables, 2 outputs).  The
float32 results are compared with the float64 ones (float32 ulps of the float64 value, rounded).
Writes benchmarks/results/float32.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import symcompile  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
CALLS = 3  # per timing: their median


def mix() -> tuple[list[sp.Symbol], list[sp.Expr], dict[sp.Symbol, tuple[float, float]], dict[sp.Symbol, float]]:
    """A compute-bound polynomial/transcendental mix of three variables and two constants."""
    x, y, z, a, b = sp.symbols("x y z a b")
    horner = sp.Integer(0)
    for k, c in enumerate([0.5, -1.25, 0.75, 2.0, -0.3, 0.125, 1.5, -0.8, 0.6, 0.2]):
        horner = horner * x + sp.Float(c) * (k + 1) / 7
    first = (horner + sp.sin(3 * x + y) * sp.exp(-z**2) + sp.cos(x * y) / (1 + z**2)
             + sp.log(1 + x**2 + y**2) * sp.tanh(a * z) + sp.atan2(y, x + 2) + sp.sqrt(x**2 + y**2 + z**2) ** 3)
    second = (sp.exp(sp.sin(x) * sp.cos(y)) + b * (x**5 - y**3 * z) / (2 + sp.cos(z))
              + sp.sqrt(1 + (x - y)**2) * sp.log(2 + sp.sin(a * x * z)) + (x * y * z) ** 2 / 3)
    return [x, y, z, a, b], [first, second], {x: (-1.5, 1.5), y: (-1.5, 1.5), z: (-1.0, 1.0)}, {a: 0.7, b: 1.3}


def workload(name: str, n: int) -> tuple[str, list, list, list]:
    """(title, args, exprs, float64 values)."""
    if name == "mix":
        args, exprs, ranges, constants = mix()
        rng = np.random.default_rng(0)
        values = [rng.uniform(*ranges[s], n) if s in ranges else constants[s] for s in args]
        return "a polynomial/transcendental mix of 3 variables, 2 outputs", args, exprs, values
    from benchmarks.compile_ports import workloads

    w = workloads.load(name)
    return w.title, w.args, w.exprs, w.values(n)


def ulps32(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    """float32 ulps between `got` (float32) and `want` rounded to float32 (NaN where both are NaN: 0)."""
    def ordered(a: np.ndarray) -> np.ndarray:
        i = a.astype(np.float32).view(np.int32).astype(np.int64)
        return np.where(i < 0, -(i & 0x7FFFFFFF), i)
    d = np.abs(ordered(got) - ordered(want))
    return np.where(np.isnan(got) & np.isnan(want), 0, d)


def timed(f, values, out, threads: int) -> float:
    times = []
    for _ in range(CALLS):
        start = time.perf_counter()
        f(*values, out=out, threads=threads)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run(name: str, n: int, rounds: int) -> dict:
    title, args, exprs, values64 = workload(name, n)
    values32 = [v.astype(np.float32) if isinstance(v, np.ndarray) else v for v in values64]
    f = symcompile.compile(args, exprs)
    start = time.perf_counter()
    r64 = f(*values64)
    build64 = time.perf_counter() - start
    start = time.perf_counter()
    r32 = f(*values32)
    build32 = time.perf_counter() - start
    assert all(a.dtype == np.float64 for a in r64) and all(a.dtype == np.float32 for a in r32)
    # the float64 kernel on the float32 inputs' values: what the float32 kernel approximates
    exact = f(*[v.astype(np.float64) if isinstance(v, np.ndarray) else v for v in values32])
    ulps = np.concatenate([ulps32(g, w) for g, w in zip(r32, exact)])
    out64 = tuple(np.empty(n) for _ in exprs)
    out32 = tuple(np.empty(n, np.float32) for _ in exprs)
    samples: dict[tuple[str, int], list[float]] = {(d, t): [] for d in ("f64", "f32") for t in (1, 2)}
    for r in range(rounds):
        order = ("f64", "f32") if r % 2 == 0 else ("f32", "f64")
        for threads in (1, 2):
            for d in order:
                vals, out = (values64, out64) if d == "f64" else (values32, out32)
                samples[(d, threads)].append(timed(f, vals, out, threads))
    rows = []
    for threads in (1, 2):
        t64, t32 = samples[("f64", threads)], samples[("f32", threads)]
        per_round = [a / b for a, b in zip(t64, t32)]
        rows.append({"threads": threads, "f64": t64, "f32": t32,
                     "ratio": statistics.median(t64) / statistics.median(t32),
                     "per_round": (min(per_round), max(per_round))})
    return {"name": name, "title": title, "n_args": len(args), "outputs": len(exprs), "rows": rows,
            "build": (build64, build32), "ulps": ulps, "nan": int(np.isnan(np.concatenate(r32)).sum()),
            "nan64": int(np.isnan(np.concatenate(exact)).sum())}


def cpu() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def simd() -> str:
    flags = Path("/proc/cpuinfo").read_text().split("flags", 1)[1].split("\n", 1)[0].split()
    return ", ".join(f for f in ("avx", "avx2", "fma", "avx512f") if f in flags)


def report(results: list[dict], opts: argparse.Namespace, started: str, minutes: float, loads: list[float]) -> str:
    from symcompile.jit.build import compiler, compiler_identity

    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    lines = [
        "# float32 against float64 kernels (issue 25, item 1)", "",
        f"Machine: {cpu()}; {os.cpu_count()} CPUs (shared with other work); SIMD flags: {simd()} "
        f"(a float64 vector is 4 lanes, a float32 one 8: one AVX register); {platform.platform()}; "
        f"{compiler_identity(tuple(compiler())).split(': ', 1)[1]}.  ",
        f"Versions: python {platform.python_version()}, numpy {np.__version__}, sympy {sp.__version__}; "
        f"symcompile at `{commit}` (plus the working tree).  ",
        f"Command: `python benchmarks/float32.py --size {opts.size} --rounds {opts.rounds} --workloads "
        f"{' '.join(opts.workloads)}`; started {started}, {minutes:.1f} min; 1-minute load average before and "
        f"after: {loads[0]:.2f}, {loads[1]:.2f}.", "",
        f"Method: one `compile(args, exprs)` per workload, called on {opts.size:.0e} points as float64 arrays and "
        "as the same values rounded to float32 (the scalar constants stay Python floats, which numpy rounds into "
        "a float32 call), `out=` preallocated of the result's dtype and reused; threads 1 and 2.  "
        f"{opts.rounds} rounds; each times both dtypes at both thread counts, the dtype order alternating round "
        f"by round; a timing is the median of {CALLS} calls.  Cells: the median over rounds (min–max), ms per "
        "call; **f32÷f64 throughput** = float64's median time ÷ float32's; per-round = the range of that ratio "
        "round by round.", "",
    ]
    for res in results:
        ulps = res["ulps"]
        lines += [f"## {res['name']}: {res['title']}", "",
                  f"{res['n_args']} arguments, {res['outputs']} outputs; first call (build included): "
                  f"float64 {res['build'][0]:.1f} s, float32 {res['build'][1]:.1f} s.", "",
                  "| threads | float64 ms | float32 ms | f32÷f64 throughput | per-round |",
                  "|---:|---:|---:|---:|---:|"]
        for row in res["rows"]:
            def cell(ts: list[float]) -> str:
                return f"{1e3 * statistics.median(ts):.1f} ({1e3 * min(ts):.1f}–{1e3 * max(ts):.1f})"
            lines.append(f"| {row['threads']} | {cell(row['f64'])} | {cell(row['f32'])} | **{row['ratio']:.2f}×** | "
                         f"{row['per_round'][0]:.2f}–{row['per_round'][1]:.2f} |")
        finite = ulps[ulps < 2**31]
        lines += ["", f"float32 results against the float64 kernel on the same (float32) inputs, rounded to float32: "
                      f"median {np.median(finite):.0f} ulp, 99th percentile {np.percentile(finite, 99):.0f}, "
                      f"99.9th {np.percentile(finite, 99.9):.0f}, max {finite.max():.3g} "
                      f"({(ulps <= 4).mean():.1%} of {ulps.size:,} values within 4 ulp); NaN: float32 {res['nan']:,}, "
                      f"float64 {res['nan64']:,}.", ""]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--workloads", nargs="+", default=["scene", "mix"])
    opts = parser.parse_args()
    started, t0, load0 = time.strftime("%Y-%m-%d %H:%M:%S"), time.perf_counter(), os.getloadavg()[0]
    results = [run(name, opts.size, opts.rounds) for name in opts.workloads]
    text = report(results, opts, started, (time.perf_counter() - t0) / 60, [load0, os.getloadavg()[0]])
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "float32.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
