"""`f.export_c`'s batch function, built with -O2 and no vector code, beside `compile()`'s one-thread call.

    python benchmarks/export_c.py [--links 10] [--points 100000] [--rounds 9]
                                  [--results benchmarks/results/export_c.md]

The workload is PyDy's n-link pendulum on a cart (`benchmarks/compile_ports/workloads.py`: the mass matrix
and the forcing vector, q and u per point, the constants fixed).  Rows, each timed in the same rounds
(interleaved: every round times each row once, in turn), the median round reported:

- `compile()`'s call with `threads=1` and `out=` arrays reused, the constants passed as Python floats (how
  the function is called: what depends only on them is computed once per call) — and again with every
  constant an array per point, as the exported function must take them;
- the exported `name_batch(n, in, out)`, `cc -std=c99 -O2 -fno-tree-vectorize` (x86-64's baseline: SSE2,
  scalar arithmetic), a shared library called through ctypes once per round (in: n × n_in, points first);
  and the same file at `-O2 -march=native -ffp-contract=off` for reference.

Before timing, the exported values are checked against the Python call: the one-state call at some points
(the same bits expected) and the array call (libmvec in its SIMD loop) to 1e-15 of each output's scale.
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

FLAGS = {"-O2 -fno-tree-vectorize": ["-O2", "-fno-tree-vectorize"],
         "-O2 -march=native -ffp-contract=off": ["-O2", "-march=native", "-ffp-contract=off"]}
DOUBLES = ctypes.POINTER(ctypes.c_double)
# measured on the 10-link pendulum (docs/compile.md, "Standalone C: export_c")
NOTE = ("Where the time goes (perf, `-O2 -fno-tree-vectorize`, 10 links): 67 % in the one-point function's "
        "arithmetic, 11 % in libm's sincos (10 calls per point, which GCC pairs from sin and cos); of its "
        '5136 instructions 1405 address the stack (16 SSE registers for a DAG of 1535 values).  Tried and not'
        ' kept: every call moved up to just after its operands (the same bits) left the 1405 stack references'
        ' as they were; two points interleaved statement by statement gave no clear gain on this loaded '
        'machine (1054-1848 against 1163-1330 ns per point over three runs).')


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
    n_out = M.shape[0] * M.shape[1] + F.shape[0] * F.shape[1]
    exported = np.empty((n, n_out))

    # agreement: bits with the one-state call, 1e-15 of each output's scale with the array call
    lib = libs["-O2 -fno-tree-vectorize"]
    lib.pendulum_batch(n, points.ctypes.data_as(DOUBLES), exported.ctypes.data_as(DOUBLES))
    sample = range(0, n, max(1, n // 200))
    one_state = np.array([np.concatenate([np.ravel(a) for a in f(*map(float, points[i]))]) for i in sample])
    same_bits = np.array_equal(exported[list(sample)].view(np.int64), one_state.view(np.int64))
    f(*values, threads=1, out=(out_m, out_f))
    arrays = np.hstack([out_m.reshape(n, -1), out_f.reshape(n, -1)])
    scale = np.maximum(np.abs(arrays).max(axis=0), np.finfo(float).tiny)
    rel = float((np.abs(exported - arrays).max(axis=0) / scale).max())
    native = np.empty_like(exported)
    libs["-O2 -march=native -ffp-contract=off"].pendulum_batch(n, points.ctypes.data_as(DOUBLES),
                                                               native.ctypes.data_as(DOUBLES))
    native_bits = np.array_equal(native.view(np.int64), exported.view(np.int64))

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

    ratio_noscalar = [a / b for a, b in zip(times["export_c batch, -O2 -fno-tree-vectorize"],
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
    plain = statistics.median(ratios["export_c batch, -O2 -fno-tree-vectorize"])
    lines += [
        "",
        f"The exported batch function (`-O2 -fno-tree-vectorize`) against compile()'s call with every input an "
        f"array (the same work per point): {statistics.median(ratio_noscalar):.2f}x (median of per-round ratios).  "
        f"Issue 25's target, within 2x of compile()'s one-thread call: {'met' if plain <= 2 else 'NOT met'} "
        f"({plain:.2f}x).",
        "",
        "## Agreement",
        "",
        f"- exported (`-O2 -fno-tree-vectorize`) vs the one-state call `f(*floats)` at {len(sample)} points: "
        f"{'the same bits' if same_bits else 'NOT the same bits'} (the same C statements, scalar libm).",
        f"- exported vs the array call (its SIMD loop calls libmvec, within 4 ulp of libm): max |diff| / the "
        f"output's largest |value| = {rel:.1e}.",
        f"- `-O2 -march=native -ffp-contract=off` vs `-O2 -fno-tree-vectorize`: "
        f"{'the same bits' if native_bits else 'different bits'}.",
        "",
        "Why the exported function is slower: it is scalar (one point at a time, libm's sin and cos), where "
        "compile()'s call evaluates 4 points per AVX2 vector with libmvec, and it recomputes per point what "
        "depends only on the constants, which compile() hoists out of the element loop when they are scalars.",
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
