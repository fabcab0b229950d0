"""`f.export_c`'s batch function, built with -O2 and no vector code, beside `compile()`'s one-thread call.

    python benchmarks/export_c.py [--links 10] [--points 100000] [--rounds 9]
                                  [--results benchmarks/results/export_c.md]

The workload is PyDy's n-link pendulum on a cart (`benchmarks/compile_ports/workloads.py`: the mass matrix
and the forcing vector, q and u per point, the constants fixed).  Rows, each timed in the same rounds
(interleaved: every round times each row once, in turn), the median round reported:

- `compile()`'s call with `threads=1` and `out=` arrays reused, the constants passed as Python floats (how
  the function is called: what depends only on them is computed once per call) — and again with every
  constant an array per point, as the exported function must take them;
- the exported `name_batch(n, in, out)` built three ways, each a shared library called through ctypes once
  per round (in: n × n_in, points first): `cc -std=c99 -O2` (the headline: x86-64's baseline SSE2, no
  -march; GCC 12's -O2 vectorises loops with the very-cheap cost model), `-O2 -fno-tree-vectorize`
  (scalar), and `-O2 -march=native -ffp-contract=off` (AVX2 here).

Before timing, the exported values are checked: the batch function against the one-point function at every
point (through ctypes: the same bits expected), against the one-state Python call at some points (the same
bits), across the three builds (the same bits), and against the array call (libmvec in its SIMD loop) to
1e-15 of each output's scale.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import symcompile  # noqa: E402
from benchmarks.compile_ports.workloads import load as load_workload  # noqa: E402
from benchmarks.ode_peers import cpu, load  # noqa: E402

FLAGS = {"-O2": ["-O2"], "-O2 -fno-tree-vectorize": ["-O2", "-fno-tree-vectorize"],
         "-O2 -march=native -ffp-contract=off": ["-O2", "-march=native", "-ffp-contract=off"]}
HEADLINE = "-O2"
DOUBLES = ctypes.POINTER(ctypes.c_double)
# measured on the 10-link pendulum (docs/compile.md, "Standalone C: export_c")
NOTE = ("How the batch function runs: 4-point blocks, the one-point statements in loops over the 4 points split "
        "by call depth (arithmetic, the 20 sin/cos calls, arithmetic), which GCC 12's plain -O2 vectorises "
        "into SSE2 (2 points per instruction; -march=native: AVX2, 4); the calls stay scalar libm, so the "
        "bits are the one-point function's.  Where the time goes (perf, `-O2`, cache-resident blocks): "
        "3/4 in the block's loops, 1/4 in libm's scalar sincos (10 calls per point), which compile()'s call "
        "makes 4 points at a time with libmvec.  The one-point function per point (the batch function "
        "before) was 2.29x at `-O2 -fno-tree-vectorize` (the previous run of this benchmark).  Tried and "
        "not kept (cache-resident A/B of the block, same machine): each statement repeated per point for "
        "the SLP vectoriser (1.12-1.15x the one-point loop's time at -O2), one loop per statement over "
        "t[B] arrays (0.89-1.46x), lane loops reading in[] strided (no SSE2 vector form: not vectorised), "
        "outputs staged and transposed at the end (the copy took 40 % of the block), statements reordered "
        "depth first (no change) or by a greedy list scheduler keeping few values live (1315 stack "
        "references against 1403; 1.02x cache-resident and 0.97x at 1e5 points at -O2, 0.93x at "
        "-march=native: too little for a quadratic pass), the arithmetic loops cut into chunks of 150 or "
        "400 statements (1.13-1.24x at -O2), blocks of 2 (the same at -O2, 1.26x at -march=native) or 8 points (1.19x "
        "at -O2); and, for the memory side (with 1e5 points the 405 MB of outputs are fetched before they "
        "are written, where compile()'s call writes whole lines by AVX non-temporal stores): one store "
        "per output cache line at the block's start (1.07x) or the next "
        "block's (1.14x), reading the next block's lines (1.04x), the outputs of constants and inputs "
        "stored after the arithmetic (1.20x); non-temporal stores through <emmintrin.h> from a staged "
        "block (not C99, so not an option) gained 3 % at 1e5 points and lost 24 % cache-resident.")


def build(cc: str, folder: Path, name: str, flags: list[str]) -> tuple[ctypes.CDLL, float]:
    """The exported file as a shared library (its build time in s)."""
    lib = folder / f"lib{name}_{abs(hash(tuple(flags)))}.so"
    start = time.perf_counter()
    subprocess.run([cc, "-std=c99", *flags, "-Wall", "-Wextra", "-pedantic", "-Werror", "-fPIC", "-shared",
                    str(folder / f"{name}.c"), "-o", str(lib), "-lm"], check=True)
    return ctypes.CDLL(str(lib)), time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--links", type=int, default=10)
    parser.add_argument("--points", type=int, default=100_000)
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--results", type=Path, default=ROOT / "benchmarks" / "results" / "export_c.md")
    opts = parser.parse_args()
    cc = os.environ.get("CC") or shutil.which("cc") or "gcc"
    load_before = load()

    w = load_workload(f"pendulum{opts.links}")
    start = time.perf_counter()
    f = symcompile.compile(w.args, w.matrices)
    M, F = w.matrices
    n, k_in = opts.points, len(w.args)
    values = w.values(n, seed=1)  # arrays for q, u; Python floats for the constants
    per_point = [np.asarray(v, dtype=float) if isinstance(v, np.ndarray) else np.full(n, v) for v in values]
    points = np.ascontiguousarray(np.stack(per_point, axis=1))  # n × n_in, points first
    out_m, out_f = np.empty((n, *M.shape)), np.empty((n, *F.shape))
    f(*values, threads=1, out=(out_m, out_f))  # built (and warm)
    f(*per_point, threads=1, out=(out_m, out_f))
    setup_compile = time.perf_counter() - start

    folder = Path(tempfile.mkdtemp(prefix="symcompile-export-"))
    start = time.perf_counter()
    f.export_c(folder, "pendulum")
    export_s = time.perf_counter() - start
    libs, build_s = {}, {}
    for label, flags in FLAGS.items():
        libs[label], build_s[label] = build(cc, folder, "pendulum", flags)
        libs[label].pendulum_batch.argtypes = [ctypes.c_int64, DOUBLES, DOUBLES]
        libs[label].pendulum.argtypes = [DOUBLES, DOUBLES]
    n_out = M.shape[0] * M.shape[1] + F.shape[0] * F.shape[1]
    exported = np.empty((n, n_out))

    # agreement: bits with the one-point function and the one-state call, 1e-15 of each output's scale with
    # the array call
    lib = libs[HEADLINE]
    lib.pendulum_batch(n, points.ctypes.data_as(DOUBLES), exported.ctypes.data_as(DOUBLES))
    one_point = np.empty(n_out)
    batch_bits = True
    for i in range(n):
        lib.pendulum(points[i].ctypes.data_as(DOUBLES), one_point.ctypes.data_as(DOUBLES))
        batch_bits &= np.array_equal(one_point.view(np.int64), exported[i].view(np.int64))
    sample = range(0, n, max(1, n // 200) - 1)  # an odd stride: every lane of the 4-point blocks
    one_state = np.array([np.concatenate([np.ravel(a) for a in f(*map(float, points[i]))]) for i in sample])
    same_bits = np.array_equal(exported[list(sample)].view(np.int64), one_state.view(np.int64))
    f(*values, threads=1, out=(out_m, out_f))
    arrays = np.hstack([out_m.reshape(n, -1), out_f.reshape(n, -1)])
    scale = np.maximum(np.abs(arrays).max(axis=0), np.finfo(float).tiny)
    rel = float((np.abs(exported - arrays).max(axis=0) / scale).max())
    other = np.empty_like(exported)
    flavour_bits = {}
    for label, lib_ in libs.items():
        lib_.pendulum_batch(n, points.ctypes.data_as(DOUBLES), other.ctypes.data_as(DOUBLES))
        flavour_bits[label] = np.array_equal(other.view(np.int64), exported.view(np.int64))

    rows = {
        "compile() call, threads=1, out= reused; constants as scalars": lambda: f(
            *values, threads=1, out=(out_m, out_f)),
        "compile() call, threads=1, out= reused; every input an array": lambda: f(
            *per_point, threads=1, out=(out_m, out_f)),
        **{f"export_c batch, {label}": (lambda lib=lib_: lib.pendulum_batch(
            n, points.ctypes.data_as(DOUBLES), exported.ctypes.data_as(DOUBLES))) for label, lib_ in libs.items()},
    }
    times: dict[str, list[float]] = {r: [] for r in rows}
    ratios: dict[str, list[float]] = {r: [] for r in rows}
    base = next(iter(rows))
    for _ in range(opts.rounds):
        this = {}
        for label, call in rows.items():
            start = time.perf_counter()
            call()
            this[label] = time.perf_counter() - start
            times[label].append(this[label])
        for label in rows:
            ratios[label].append(this[label] / this[base])
    load_after = load()

    ratio_noscalar = [a / b for a, b in zip(times[f"export_c batch, {HEADLINE}"],
                                            times["compile() call, threads=1, out= reused; every input an array"])]
    lines = [
        f"# export_c: the exported batch function beside compile()'s call ({opts.links}-link pendulum [M, F])",
        "",
        f"Machine: {cpu()}, {os.cpu_count()} CPUs, {platform.platform()}; one thread.  ",
        f"Versions: python {platform.python_version()}, numpy {metadata.version('numpy')}, sympy "
        f"{metadata.version('sympy')}, {_cc_version(cc)}, symcompile {metadata.version('symcompile')}.  ",
        f"Command: `python benchmarks/export_c.py --links {opts.links} --points {opts.points} "
        f"--rounds {opts.rounds}`.  ",
        f"Workload: {w.title}; {k_in} inputs per point ({len(w.point_args)} states, {k_in - len(w.point_args)} "
        f"constants), {n_out} outputs per point, {f.census.assignments} assignments; {n} points.  ",
        f"Set-up: compile() and its first calls {setup_compile:.1f} s; export_c {export_s:.2f} s; cc "
        + ", ".join(f"`{label}` {s:.2f} s" for label, s in build_s.items()) + ".  ",
        f"Load average (1 min) before and after: {load_before}, {load_after} (the machine has 2 cores; another "
        "benchmark may have been running: the ratios are of interleaved rounds, so both sides saw the same load).",
        "",
        f"## {n} points (median of {opts.rounds} interleaved rounds)",
        "",
        "| call | ms per call | ns per point | ÷ compile() (scalar constants), median of per-round ratios |",
        "|---|---:|---:|---:|",
    ]
    for label in rows:
        t = statistics.median(times[label])
        lines.append(f"| {label} | {t * 1e3:.2f} | {t / n * 1e9:.0f} | {statistics.median(ratios[label]):.2f}x |")
    plain = statistics.median(ratios[f"export_c batch, {HEADLINE}"])
    lines += [
        "",
        f"The exported batch function (`{HEADLINE}`) against compile()'s call with every input an "
        f"array (the same work per point): {statistics.median(ratio_noscalar):.2f}x (median of per-round ratios).  "
        f"Issue 25's target, the batch function built with -O2 and no vector extensions (plain `{HEADLINE}`) "
        f"within 2x of compile()'s one-thread call: {'met' if plain <= 2 else 'NOT met'} ({plain:.2f}x).",
        "",
        "## Agreement",
        "",
        f"- the batch function (`{HEADLINE}`: 4-point blocks, vector loops) vs the exported one-point function "
        f"at all {n} points: {'the same bits' if batch_bits else 'NOT the same bits'}.",
        f"- exported (`{HEADLINE}`) vs the one-state call `f(*floats)` at {len(sample)} points: "
        f"{'the same bits' if same_bits else 'NOT the same bits'} (the same C statements, scalar libm).",
        f"- exported vs the array call (its SIMD loop calls libmvec, within 4 ulp of libm): max |diff| / the "
        f"output's largest |value| = {rel:.1e}.",
        *(f"- `{label}` vs `{HEADLINE}`: {'the same bits' if same else 'different bits'}."
          for label, same in flavour_bits.items() if label != HEADLINE),
        "",
        "Why the exported function is slower: its vector loops are SSE2 at plain -O2 (2 points per "
        "instruction) and its sin and cos are scalar libm, where compile()'s call evaluates 4 points per "
        "AVX2 vector with libmvec and writes its outputs by non-temporal stores from a stage "
        "(emit/streams.py: a line written without being read first; C99 cannot ask for them, so the "
        "exported function's output lines are read from memory before they are written); and it "
        "recomputes per point what depends only on the constants, which compile() hoists out of the "
        "element loop when they are scalars.",
        "",
        NOTE,
        "",
    ]
    text = "\n".join(lines)
    opts.results.parent.mkdir(parents=True, exist_ok=True)
    staged = opts.results.with_name(f".{opts.results.name}.{os.getpid()}.tmp")
    staged.write_text(text)
    os.replace(staged, opts.results)
    shutil.rmtree(folder, ignore_errors=True)
    print(text)


def _cc_version(cc: str) -> str:
    out = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.splitlines()
    return out[0] if out else cc


if __name__ == "__main__":
    main()
