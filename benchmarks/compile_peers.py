"""symcompile.compile against the tools a SymPy user would otherwise pick, on workloads nobody here wrote.

    python benchmarks/compile_peers.py [--workloads pendulum3 pendulum10 ...] [--sizes 10000 100000 1000000]
                                       [--repeats 5] [--max-output-gb 4.5] [--quick]

Workloads (benchmarks/compile_ports/workloads.py): PyDy's n-link pendulum on a cart
(n = 3, 10, 20; mass matrix + forcing), the chapter scene as plain expressions, the
108k-op polynomial of sympy#24673 (and, on request, sympy#24743's 2.6M-op sum).
Rows: lambdify (numpy, cse), lambdify + numba, ufuncify, SymEngine LLVM, JAX jit
(x64), CasADi (SX, gcc JIT, threaded map), symcompile on 1 and all threads.

Method: each row is built from scratch (its cold build: lambdify, numba's first
call, ufuncify's compile, Lambdify's set-up, JAX's trace+compile, CasADi's JIT,
symcompile's compile into an empty kernel cache) and must match lambdify first.
Warm calls are interleaved row by row, every timed call is followed by a 50 ms
pause, and each time is the median of --repeats.  Outputs go into one reused
buffer wherever the tool can write into one (JAX and "fresh outputs" allocate).
The write floor is that buffer's `fill` timed in the same rounds.  The one-state
regime calls each row with plain Python floats.  Writes
benchmarks/results/compile_peers.{md,json,png}; --quick is a smoke run (< 2 min).
"""

from __future__ import annotations

import _thread
import argparse
import os
import shutil
import signal
import statistics
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
CACHE_DIR = tempfile.mkdtemp(prefix="symcompile-bench-cache-")
os.environ["SYMCOMPILE_CACHE"] = CACHE_DIR  # before symcompile is imported: its builds here are cold

from benchmarks.compile_ports import native, report, rows  # noqa: E402
from benchmarks.compile_ports.rows import Peer, Unsupported  # noqa: E402
from benchmarks.compile_ports.workloads import BUILDERS, Workload, load  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
DEFAULT_WORKLOADS = ["pendulum3", "pendulum10", "pendulum20", "scene", "sympy24673"]
DEFAULT_SIZES = [10_000, 100_000, 1_000_000]
PAUSE_S = 0.05
TOO_SLOW_S = 30.0
LEAN_BYTES = 1e9  # above this output size rows are prepared one at a time (pendulum10 at 1e6: 4 GB a buffer)
CHECK_POINTS = 2_000
REL_FLOOR = 1e-9  # relative error is |y - ref| / max(|ref|, REL_FLOOR * max |ref| of that output)
FLIP_REL, FLIP_FRACTION = 1e-6, 0.002  # the gates per workload: Workload.pass_rel, .flip_rel
ONE_STATE_BATCH_S = 0.02
SYMCOMPILE = "symcompile (1 thread, all threads, fresh outputs)"

BUILDS: list[tuple[str, Callable[[Workload, int], list[Peer]]]] = [
    ("sympy.lambdify numpy, cse", lambda w, c: [rows.LambdifyNumpy(w)]),
    ("sympy.lambdify math, cse", lambda w, c: [rows.LambdifyMath(w)]),
    ("lambdify math, cse + numba.njit(parallel) prange", lambda w, c: [rows.LambdifyNumba(w, c)]),
    ("sympy ufuncify (numpy backend)", lambda w, c: [rows.Ufuncify(w)]),
    ("SymEngine Lambdify llvm, cse (per point)", lambda w, c: [native.SymEngineLLVM(w)]),
    ("JAX jit (x64, CPU)", lambda w, c: [native.JaxJit(w)]),
    ("CasADi SX, JIT (gcc), map thread", lambda w, c: [native.CasadiJit(w, c)]),
    (SYMCOMPILE, lambda w, c: native.symcompile_rows(w, c)),
]


def first_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0][:300] if text else ''}"


def kill_descendants() -> list[int]:
    """SIGKILL this process's own descendants (a compiler a stopped build left behind), by pid."""
    parents: dict[int, int] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            parents[int(stat.parent.name)] = int(fields[1])
        except (OSError, IndexError, ValueError):
            continue
    mine, grew = {os.getpid()}, True
    while grew:
        grew = False
        for pid, ppid in parents.items():
            if ppid in mine and pid not in mine:
                mine.add(pid)
                grew = True
    mine.discard(os.getpid())
    for pid in mine:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return sorted(mine)


def stop_build(fired: threading.Event) -> None:
    """The watchdog's action when a build overruns."""
    fired.set()
    kill_descendants()
    _thread.interrupt_main()


def build_all(w: Workload, cores: int, limit_s: int) -> tuple[list[Peer], dict[str, str]]:
    """Every row built in turn.  One that takes longer than `limit_s` is stopped by a watchdog thread:
    it kills the compilers this process started (gcc under ufuncify or CasADi) and interrupts Python
    work (numba, JAX tracing); the row is reported as stopped."""
    peers: list[Peer] = []
    failed: dict[str, str] = {}
    for name, build in BUILDS:
        fired = threading.Event()
        start = time.perf_counter()
        dog = threading.Timer(limit_s, stop_build, args=(fired,))
        dog.start()
        try:
            built = build(w, cores)
        except KeyboardInterrupt:
            if not fired.is_set():
                raise
            failed[name] = f"build stopped after {time.perf_counter() - start:.0f} s (--build-limit {limit_s})"
        except Unsupported as err:
            failed[name] = str(err)
        except Exception as err:  # noqa: BLE001 - a peer that breaks is a row of the table, not a crash
            failed[name] = (f"build stopped after {time.perf_counter() - start:.0f} s (--build-limit {limit_s})"
                            if fired.is_set() else
                            f"build failed after {time.perf_counter() - start:.1f} s: {first_line(err)}")
        else:
            peers.extend(built)
            print(f"    {name}: built in {built[0].build_s:.2f} s", flush=True)
            continue
        finally:
            dog.cancel()
        print(f"    {name}: {failed[name]}", flush=True)
    return peers, failed


def chunked_reference(w: Workload, terms_per_chunk: int = 200) -> Callable[[list, int], np.ndarray]:
    """lambdify of the top-level sum in pieces, for an expression lambdify cannot take whole (sympy#24673)."""
    import sympy as sp

    parts = []
    for e in w.exprs:
        terms = e.args if isinstance(e, sp.Add) else (e,)
        parts.append([sp.lambdify(w.args, sp.Add(*terms[k:k + terms_per_chunk]), "numpy", cse=True)
                      for k in range(0, len(terms), terms_per_chunk)])

    def evaluate(values: list, n: int) -> np.ndarray:
        return np.stack([np.broadcast_to(sum(f(*values) for f in fs), (n,)) for fs in parts])
    return evaluate


def errors(got: np.ndarray, ref: np.ndarray, flip_rel: float = FLIP_REL) -> dict:
    """Max relative error over points that agree, how many points disagree (> FLIP_REL), NaN/inf mismatches."""
    both = np.isfinite(ref) & np.isfinite(got)
    same_nonfinite = (np.isnan(ref) & np.isnan(got)) | (~np.isfinite(ref) & (ref == got))
    mismatch = int(np.count_nonzero(~both & ~same_nonfinite))
    scale = np.max(np.abs(np.where(np.isfinite(ref), ref, 0.0)), axis=1, keepdims=True)
    with np.errstate(all="ignore"):
        rel = np.where(both, np.abs(got - ref) / np.maximum(np.abs(ref), np.maximum(REL_FLOOR * scale, 1e-300)),
                       0.0)
    flipped = np.any(rel > flip_rel, axis=0)
    kept = rel[:, ~flipped]
    return {"max_rel": float(kept.max()) if kept.size else 0.0, "flips": int(flipped.sum()),
            "nonfinite_mismatch": mismatch, "points": int(ref.shape[1])}


def check(w: Workload, peers: list[Peer], failed: dict[str, str]) -> tuple[list[Peer], str]:
    """Every row against lambdify (numpy, cse) at CHECK_POINTS points and at one state, before timing."""
    values = w.values(CHECK_POINTS, seed=1)
    lam = next((p for p in peers if isinstance(p, rows.LambdifyNumpy)), None)
    buf = np.empty(w_outputs(w) * CHECK_POINTS)
    if w.reference_exprs is not None:
        import sympy as sp

        ref = np.stack([np.broadcast_to(r, (CHECK_POINTS,)) for r in
                        sp.lambdify(w.args, w.reference_exprs, "numpy", cse=True)(*values)])
        how = f"sympy.lambdify numpy, cse, of the same functions in factored form: {w.reference_exprs}"
    elif lam is not None:
        prep = lam.prepare(values, CHECK_POINTS, buf)
        ref = np.array(lam.matrix(lam.run(prep), prep), copy=True)
        how = "sympy.lambdify numpy, cse"
    else:
        ref = chunked_reference(w)(values, CHECK_POINTS)
        how = (f"lambdify numpy, cse, of the sum in chunks of 200 terms (lambdify of the whole failed: "
               f"{failed.get('sympy.lambdify numpy, cse', '?')})")
    one = [float(np.ravel(v)[0]) for v in values]
    kept = []
    for p in peers:
        try:
            if p.arrays:
                prep = p.prepare(values, CHECK_POINTS, buf)
                p.check = errors(np.asarray(p.matrix(p.run(prep), prep), dtype=float), ref, w.flip_rel)
            else:
                p.check = None
            p.scalar_check = errors(p.scalar_vector(p.scalar(one))[:, None], ref[:, :1], w.flip_rel)
        except Exception as err:  # noqa: BLE001 - reported as the row's failure
            failed[p.name] = f"failed on its first call: {first_line(err)}"
            continue
        bad = [c for c in (p.check, p.scalar_check) if c is not None and
               (c["nonfinite_mismatch"] or c["flips"] > FLIP_FRACTION * c["points"] or c["max_rel"] > w.pass_rel)]
        if bad:
            failed[p.name] = (f"disagrees with the reference: max rel {bad[0]['max_rel']:.1e}, {bad[0]['flips']} "
                              f"points off by > {w.flip_rel:g}, {bad[0]['nonfinite_mismatch']} NaN/inf mismatches")
        else:
            kept.append(p)
    return kept, how


def w_outputs(w: Workload) -> int:
    return len(w.exprs)


def measure(w: Workload, peers: list[Peer], sizes: list[int], repeats: int, max_bytes: float) -> dict:
    """Interleaved warm runs per size; returns the write floor per size."""
    floor: dict[int, dict] = {}
    for p in peers:
        p.times, p.first_call, p.skipped = {}, {}, {}
    for n in sizes:
        nbytes = w_outputs(w) * n * 8
        arrays = [p for p in peers if p.arrays]
        if nbytes > max_bytes:
            for p in arrays:
                p.skipped[n] = f"output alone {nbytes / 1e9:.1f} GB (> --max-output-gb)"
            continue
        active = []
        for p in arrays:
            done = [m for m in p.times if m < n]
            if done:
                m = max(done)
                predicted = statistics.median(p.times[m]) * n / m
                if predicted > TOO_SLOW_S:
                    p.skipped[n] = f"~{predicted:.0f} s predicted from {m} points (> {TOO_SLOW_S:.0f} s)"
                    continue
            active.append(p)
        values = w.values(n, seed=2)
        buf = np.empty(w_outputs(w) * n)
        buf.fill(0.0)  # pages touched once: the reused buffer is resident
        # a big output: each row's inputs (and any buffer of its own) are prepared just before its run and
        # dropped after it, so only one row's working set lives beside the reused buffer at a time
        lean = nbytes > LEAN_BYTES
        prepared = {}
        for p in list(active):
            if lean:
                print(f"      {n} points, warm-up: {p.name} …", flush=True)
            try:
                ready = p.prepare(values, n, buf)
                start = time.perf_counter()
                p.run(ready)  # untimed warm-up: a JIT that specialises on the size pays here
                p.first_call[n] = time.perf_counter() - start
                if not lean:
                    prepared[p.name] = ready
                del ready
            except Exception as err:  # noqa: BLE001 - e.g. out of memory at this size: reported, not fatal
                p.skipped[n] = f"failed at this size: {first_line(err)}"
                active.remove(p)
            time.sleep(PAUSE_S)
        fills = []
        for _ in range(repeats):
            start = time.perf_counter()
            buf.fill(1.0)
            fills.append(time.perf_counter() - start)
            time.sleep(PAUSE_S)
            for p in active:
                if p.times.get(n) and p.times[n][-1] > TOO_SLOW_S:
                    continue  # one over-long run is measurement enough
                ready = prepared[p.name] if not lean else p.prepare(values, n, buf)
                start = time.perf_counter()
                result = p.run(ready)
                p.times.setdefault(n, []).append(time.perf_counter() - start)
                del result, ready
                time.sleep(PAUSE_S)
        floor[n] = {"bytes": nbytes, "fill_s": fills}
        del prepared, buf, values
        print(f"    {n} points done", flush=True)
    return floor


def one_state(peers: list[Peer], w: Workload, repeats: int) -> None:
    """µs per call with plain Python floats, batches interleaved across rows."""
    floats = [float(np.ravel(v)[0]) for v in w.values(1, seed=3)]
    batch = {}
    for p in peers:
        p.one_state_s = []
        for _ in range(2):  # warm-up (JAX compiles for scalars)
            start = time.perf_counter()
            p.scalar(floats)
            dt = time.perf_counter() - start
        batch[p.name] = max(1, min(200_000, int(ONE_STATE_BATCH_S / max(dt, 1e-7))))
    for _ in range(repeats):
        for p in peers:
            k = batch[p.name]
            start = time.perf_counter()
            for _ in range(k):
                p.scalar(floats)
            p.one_state_s.append((time.perf_counter() - start) / k)
            time.sleep(PAUSE_S)


def run_workload(name: str, sizes: list[int], repeats: int, cores: int, max_bytes: float, limit_s: int) -> dict:
    print(f"{name}: building the workload …", flush=True)
    start = time.perf_counter()
    w = load(name)
    info = {"name": w.name, "title": w.title, "source": w.source, "args": len(w.args),
            "pass_rel": w.pass_rel, "flip_rel": w.flip_rel,
            "point_args": len(w.point_args), "outputs": len(w.exprs), "load_s": time.perf_counter() - start,
            **w.sizes()}
    print(f"  {info['outputs']} outputs, {info['args']} args; building rows …", flush=True)
    peers, failed = build_all(w, cores, limit_s)
    peers, reference = check(w, peers, failed)
    print("  one state …", flush=True)
    one_state(peers, w, repeats)
    print("  throughput …", flush=True)
    floor = measure(w, peers, sizes, repeats, max_bytes)
    cached = None
    if any(isinstance(p, native.Symcompile) for p in peers):
        cached = native.symcompile_cached_build(name)
    return {"info": info, "reference": reference, "failed": failed, "floor": floor, "cached_build": cached,
            "rows": [report.row_record(p) for p in peers]}


def overhead(cores: int, repeats: int, limit_s: int) -> dict:
    """Per-call cost on x*y + 1: the wrapper, not the kernel."""
    print("trivial x*y + 1: per-call overhead …", flush=True)
    w = load("trivial")
    peers, failed = build_all(w, cores, limit_s)
    peers, _ = check(w, peers, failed)
    one_state(peers, w, repeats)
    return {"failed": failed, "rows": {p.name: statistics.median(p.one_state_s) for p in peers}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workloads", nargs="+", choices=[k for k in BUILDERS if k != "trivial"])
    parser.add_argument("--sizes", type=int, nargs="+")
    parser.add_argument("--repeats", type=int)
    parser.add_argument("--max-output-gb", type=float, default=4.5,
                        help="skip a size whose output array alone is larger (default 4.5)")
    parser.add_argument("--build-limit", type=int, default=600, help="seconds one row may take to build (600)")
    parser.add_argument("--results", default="compile_peers", metavar="STEM",
                        help="write benchmarks/results/STEM.{md,json,png} (default compile_peers)")
    parser.add_argument("--quick", action="store_true", help="smoke run: pendulum3 at 1e3 and 1e4 points, 3 repeats")
    args = parser.parse_args()
    workloads = args.workloads or (["pendulum3"] if args.quick else DEFAULT_WORKLOADS)
    sizes = sorted(args.sizes or ([1_000, 10_000] if args.quick else DEFAULT_SIZES))
    repeats = args.repeats or (3 if args.quick else 5)
    if repeats < 1 or any(n < 1 for n in sizes) or args.max_output_gb <= 0 or args.build_limit < 1:
        parser.error("--sizes, --repeats, --max-output-gb and --build-limit must be positive")
    if not args.results or "/" in args.results or args.results.startswith("."):
        parser.error(f"--results: a file name stem without folders, got {args.results!r}")
    cores = len(os.sched_getaffinity(0))
    started = time.perf_counter()
    payload = {"machine": report.machine(), "command": " ".join(["python", "benchmarks/compile_peers.py",
                                                                  *sys.argv[1:]]),
               "sizes": sizes, "repeats": repeats, "threads": cores, "quick": args.quick,
               "pause_s": PAUSE_S, "build_limit_s": args.build_limit, "rel_floor": REL_FLOOR,
               "workloads": {}, "workload_errors": {}}
    try:
        payload["overhead"] = overhead(cores, repeats, args.build_limit)
        for name in workloads:
            try:
                payload["workloads"][name] = run_workload(name, sizes, repeats, cores, args.max_output_gb * 1e9,
                                                          args.build_limit)
            except Exception as err:  # noqa: BLE001 - one broken workload is reported, the others still run
                traceback.print_exc()
                payload["workload_errors"][name] = f"{type(err).__name__}: {first_line(err)}"
            payload["wall_s"] = time.perf_counter() - started
            payload["bars"] = report.bars(payload)
            report.write(payload, RESULTS, args.results)  # after every workload: a later failure loses nothing measured
    finally:
        shutil.rmtree(CACHE_DIR, ignore_errors=True)
    print(report.markdown(payload))
    return 0


if __name__ == "__main__":
    sys.exit(main())
