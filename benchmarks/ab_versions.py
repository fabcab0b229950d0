"""Old against new symcompile side by side: the float64 path of compile_peers' symcompile rows, A/B.

    python benchmarks/ab_versions.py --old /tmp/ab-old --new /tmp/ab-new --rounds 9 [--cold-rounds 5]
                                     [--workloads pendulum10 pendulum20 scene trivial] [--quick]

`--old` and `--new` are checkouts (git worktrees) of two commits.  The workloads are built once, by the
new checkout's benchmarks/compile_ports/workloads.py, and handed to both sides as one serialised DAG
(rebuilt unevaluated and checked node for node), so both compile the very same expressions.  Each
round runs one subprocess per side, the order alternating, each with PYTHONPATH=<its checkout> and its
own SYMCOMPILE_CACHE (emptied before a cold round).  A subprocess compiles each kernel of the workload
(`compile(args, [M, F])` and `compile(args, exprs)`, the flat list compile_peers' array rows use) and
times: the cold build (compile() and the first calls, on an empty cache), the one-state call
`f(*floats)` (batches of calls), and `f(*arrays)` per size, threads 1 and 2, into a reused `out=` and
into fresh outputs.  Reported per row: the median over rounds of each side's value, min–max, new÷old
of the medians and the range of the per-round new÷old.  Values of old and new are compared (bit for
bit, else the max relative difference); a new kernel without special functions is checked to carry no
`symc_scipy_set` and not to import scipy.  Writes benchmarks/results/ab_versions.md; raw results go to
the work folder (--work, default /tmp/ab-work).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pickle
import platform
import shutil
import statistics
import subprocess
import sys
import time
from functools import partial
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
CHECK_POINTS = 2_000
ONE_STATE_BATCH_S = 0.05
ARRAY_BUDGET_S = 0.6  # timed calls per variant: as many as fit (3 to 15)
SIZES = {"pendulum10": [10_000, 1_000_000], "pendulum20": [10_000, 100_000], "scene": [10_000, 1_000_000],
         "trivial": [100, 10_000]}
WORKLOADS = ["pendulum10", "pendulum20", "scene", "trivial"]
SIZE_NOTE = {"pendulum20": "1e5 instead of 1e6: its 1806 outputs at 1e6 points are 14.4 GB (compile_peers skips it)",
             "trivial": "1e2 and 1e4: what a call costs besides the kernel (compile_peers' per-call overhead row)"}


# --- the workload as one serialised DAG ---------------------------------------------------------------
def _postorder(roots: list) -> list:
    """Each distinct node once, arguments first, without recursion."""
    seen: set = set()
    order: list = []
    stack = [(r, False) for r in reversed(roots)]
    while stack:
        node, expanded = stack.pop()
        if expanded:
            order.append(node)
        elif node not in seen:
            seen.add(node)
            stack.append((node, True))
            stack.extend((a, False) for a in reversed(node.args) if a not in seen)
    return order


def dump_dag(roots: list) -> tuple[list[tuple], list[int]]:
    """(nodes, root indices): every node as a tuple naming its class and its arguments' indices."""
    import sympy as sp

    index: dict = {}
    nodes: list[tuple] = []
    for node in _postorder(roots):
        if isinstance(node, sp.Dummy) or not isinstance(node, sp.Basic):
            raise TypeError(f"dump_dag: cannot serialise {type(node).__name__}: {node}")
        if isinstance(node, sp.Symbol):
            entry: tuple = ("S", node.name, tuple(sorted(node.assumptions0.items())))
        elif isinstance(node, sp.Integer):
            entry = ("I", int(node))
        elif isinstance(node, sp.Rational):
            entry = ("Q", int(node.p), int(node.q))
        elif isinstance(node, sp.Float):
            s, man, exp, bc = node._mpf_
            entry = ("F", (s, int(man), exp, bc), node._prec)
        elif not node.args:
            entry = ("K", type(node).__name__)
            if getattr(sp.S, entry[1]) != node:
                raise TypeError(f"dump_dag: atom {node!r} is not sympy.S.{entry[1]}")
        else:
            entry = ("A", type(node).__module__, type(node).__qualname__, tuple(index[a] for a in node.args))
        index[node] = len(nodes)
        nodes.append(entry)
    return nodes, [index[r] for r in roots]


def load_dag(nodes: list[tuple]) -> list:
    """The nodes rebuilt without evaluation (Piecewise, relationals, Min, Max raw, as workloads.scene builds)."""
    import importlib

    import mpmath
    import sympy as sp

    raw = (sp.Piecewise, sp.functions.elementary.piecewise.ExprCondPair, sp.core.relational.Relational,
           sp.Min, sp.Max)
    out: list = []
    with sp.evaluate(False):
        for entry in nodes:
            kind = entry[0]
            if kind == "S":
                out.append(sp.Symbol(entry[1], **dict(entry[2])))
            elif kind == "I":
                out.append(sp.Integer(entry[1]))
            elif kind == "Q":
                out.append(sp.Rational(entry[1], entry[2]))
            elif kind == "F":
                s, man, exp, bc = entry[1]
                out.append(sp.Float._new((s, mpmath.libmp.MPZ(man), exp, bc), entry[2]))
            elif kind == "K":
                out.append(getattr(sp.S, entry[1]))
            else:
                cls = getattr(importlib.import_module(entry[1]), entry[2])
                args = [out[k] for k in entry[3]]
                out.append(sp.Basic.__new__(cls, *args) if issubclass(cls, raw) else cls(*args))
    return out


def fingerprint(nodes: list[tuple]) -> str:
    return hashlib.sha256(repr(nodes).encode()).hexdigest()[:16]


def prepare(names: list[str], path: Path) -> None:
    """Build the workloads with this process's benchmarks/compile_ports and write them as DAGs (one pickle)."""
    from benchmarks.compile_ports.workloads import load

    done = {}
    for name in names:
        w = load(name)
        roots = [*w.args, *w.exprs]
        nodes, idx = dump_dag(roots)
        nargs = len(w.args)
        done[name] = {
            "title": w.title, "nodes": nodes, "fingerprint": fingerprint(nodes), "args": idx[:nargs],
            "exprs": idx[nargs:], "integer_points": w.integer_points, "sizes": w.sizes(),
            "ranges": {k: tuple(map(float, w.ranges[a])) for k, a in enumerate(w.args) if a in w.ranges},
            "constants": {k: float(w.constants[a]) for k, a in enumerate(w.args) if a not in w.ranges},
            "matrices": None if w.matrices is None else [m.shape for m in w.matrices]}
        if w.matrices is not None:
            flat = [e for m in w.matrices for e in m]
            if any(a is not b and a != b for a, b in zip(flat, w.exprs)) or len(flat) != len(w.exprs):
                raise AssertionError(f"{name}: the matrices flattened are not the workload's exprs")
        print(f"prepared {name}: {len(nodes)} nodes, fingerprint {done[name]['fingerprint']}", flush=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_bytes(pickle.dumps(done, protocol=4))
    os.replace(tmp, path)


class Loaded:
    """A prepared workload in a child: args, exprs, [M, F] matrices and values as Workload.values makes them."""

    def __init__(self, spec: dict) -> None:
        import sympy as sp

        built = load_dag(spec["nodes"])
        again, _ = dump_dag([built[k] for k in (*spec["args"], *spec["exprs"])])
        if fingerprint(again) != spec["fingerprint"]:
            raise AssertionError("the rebuilt workload differs from the prepared one")
        self.args = [built[k] for k in spec["args"]]
        self.exprs = [built[k] for k in spec["exprs"]]
        self.ranges, self.constants = spec["ranges"], spec["constants"]
        self.integer_points = spec["integer_points"]
        self.matrices = None
        if spec["matrices"]:
            self.matrices, at = [], 0
            for rows, cols in spec["matrices"]:
                self.matrices.append(sp.Matrix(rows, cols, self.exprs[at:at + rows * cols]))
                at += rows * cols

    def values(self, n: int, seed: int = 0) -> list:
        """As benchmarks/compile_ports/workloads.Workload.values (same generator, same order)."""
        import numpy as np

        rng = np.random.default_rng(seed)
        out: list = []
        for k in range(len(self.args)):
            if k in self.ranges:
                v = rng.uniform(*self.ranges[k], n)
                out.append(np.floor(v) if self.integer_points else v)
            else:
                out.append(self.constants[k])
        return out

    def floats(self) -> list[float]:
        import numpy as np

        return [float(np.ravel(v)[0]) for v in self.values(1)]


# --- the child: one side, one workload, one round -----------------------------------------------------
def _matrix(result: Any, n: int, shapes: list[tuple[int, int]] | None) -> Any:
    """The outputs as one (points, values) float array."""
    import numpy as np

    if shapes:
        return np.concatenate([np.asarray(r, dtype=float).reshape(n, -1) for r in result], axis=1)
    return np.stack([np.broadcast_to(np.asarray(r, dtype=float), (n,)) for r in result], axis=1)


def _outs(kernel: str, n: int, w: Loaded) -> tuple:
    """Preallocated outputs as compile_peers passes them: (n, r, c) arrays for [M, F], rows of one buffer for flat."""
    import numpy as np

    if kernel == "MF":
        return tuple(np.empty((n, r, c)) for r, c in (m.shape for m in w.matrices))
    buf = np.empty((len(w.exprs), n))
    return tuple(buf[k] for k in range(len(w.exprs)))


def _time_variant(call: Any, budget: float = ARRAY_BUDGET_S) -> list[float]:
    """One untimed call (it also sizes the run), then 3–15 timed ones (as many as fit in `budget`)."""
    start = time.perf_counter()
    call()
    first = time.perf_counter() - start
    times = []
    for _ in range(max(3, min(15, int(budget / max(first, 1e-9))))):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return times


def child(spec: dict) -> dict:
    """Build and time one workload's kernels with the symcompile on sys.path; returns the raw numbers."""
    import numpy as np
    import sympy as sp

    import symcompile

    if not Path(symcompile.__file__).resolve().is_relative_to(Path(spec["checkout"]).resolve()):
        raise AssertionError(f"symcompile from {symcompile.__file__}, not {spec['checkout']}")
    with open(spec["workloads"], "rb") as fh:
        w = Loaded(pickle.load(fh)[spec["workload"]])
    cache = Path(os.environ["SYMCOMPILE_CACHE"])
    res: dict = {"symcompile": symcompile.__file__, "numpy": np.__version__, "sympy": sp.__version__,
                 "python": platform.python_version(), "kernels": {}}
    floats = w.floats()
    for kernel in spec["kernels"]:
        expr = list(w.matrices) if kernel == "MF" else list(w.exprs)
        shapes = [m.shape for m in w.matrices] if kernel == "MF" else None
        r: dict = {}
        start = time.perf_counter()
        f = symcompile.compile(w.args, expr)
        r["compile_s"] = time.perf_counter() - start
        order = ["one_state", "arrays"] if kernel == "MF" else ["arrays", "one_state"]  # as compile_peers
        for what in order:
            start = time.perf_counter()
            f(*floats) if what == "one_state" else f(*w.values(2), threads=1)
            r[f"first_{what}_s"] = time.perf_counter() - start
        if spec["check"]:
            one = f(*floats)
            r["one_state_type"] = type(one).__name__
            np.save(Path(spec["check"]) / f"{kernel}-one.npy", np.concatenate([np.ravel(v) for v in one]))
            np.save(Path(spec["check"]) / f"{kernel}-arrays.npy",
                    _matrix(f(*w.values(CHECK_POINTS, seed=1), threads=1), CHECK_POINTS, shapes))
        # (a) one state: batches of calls, each about ONE_STATE_BATCH_S
        start = time.perf_counter()
        for _ in range(200):
            f(*floats)
        calls = max(200, int(ONE_STATE_BATCH_S / ((time.perf_counter() - start) / 200)))
        batches = []
        for _ in range(spec["batches"]):
            start = time.perf_counter()
            for _ in range(calls):
                f(*floats)
            batches.append((time.perf_counter() - start) / calls)
        r["one_state_us"] = statistics.median(batches) * 1e6
        r["one_state_calls"] = calls
        # (b) arrays: out= reused, then fresh outputs (the reused buffer freed first), threads interleaved
        for n in spec["sizes"]:
            values = w.values(n)
            outs = _outs(kernel, n, w)
            for t in spec["threads"]:
                r[f"{n}|{t}|out"] = statistics.median(_time_variant(partial(f, *values, threads=t, out=outs)))
            del outs
            for t in spec["threads"]:
                r[f"{n}|{t}|fresh"] = statistics.median(_time_variant(partial(f, *values, threads=t)))
        if spec["check"]:
            r["c_has_scipy_set"] = "symc_scipy_set" in f.c_source
        res["kernels"][kernel] = r
    libs = sorted(p for p in cache.glob("*.so") if p.is_file())
    res["libraries"] = {p.name: {"scipy_set": b"symc_scipy_set" in p.read_bytes(), "needed": _needed(p)}
                        for p in libs}
    res["scipy_imported"] = "scipy" in sys.modules
    return res


def _needed(path: Path) -> list[str]:
    """The shared libraries a kernel links (readelf -d NEEDED)."""
    done = subprocess.run(["readelf", "-d", str(path)], capture_output=True, text=True)
    return sorted(line.split("[", 1)[1].rstrip("]") for line in done.stdout.splitlines() if "(NEEDED)" in line)


# --- the parent -----------------------------------------------------------------------------------------
def run_child(mode: str, checkout: Path, spec: dict, work: Path, tag: str, cache: Path | None = None) -> dict:
    """This script in a subprocess with PYTHONPATH=checkout; its result comes back through a JSON file."""
    spec_path, out_path = work / f"{tag}.spec.json", work / f"{tag}.out.json"
    spec = {**spec, "checkout": str(checkout), "result": str(out_path)}
    spec_path.write_text(json.dumps(spec))
    out_path.unlink(missing_ok=True)
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    if cache is not None:
        env["SYMCOMPILE_CACHE"] = str(cache)
    done = subprocess.run([sys.executable, "-P", __file__, "--child", mode, "--spec", str(spec_path)],
                          env=env, capture_output=True, text=True, timeout=3600)
    if done.returncode != 0:
        raise RuntimeError(f"{tag}: exit {done.returncode}\n{done.stderr[-3000:]}")
    return json.loads(out_path.read_text()) if out_path.exists() else {}


def loadavg() -> tuple[float, float, float]:
    a, b, c = Path("/proc/loadavg").read_text().split()[:3]
    return float(a), float(b), float(c)


def git(checkout: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(checkout), *args], capture_output=True, text=True).stdout.strip()


def compare(old: Path, new: Path) -> dict:
    """Bit-identical fraction and max relative difference of two saved outputs."""
    import numpy as np

    a, b = np.load(old), np.load(new)
    if a.shape != b.shape:
        return {"shape": f"{a.shape} vs {b.shape}"}
    same = (a.view(np.int64) == b.view(np.int64)) | (np.isnan(a) & np.isnan(b))
    with np.errstate(all="ignore"):
        rel = np.where(same, 0.0, np.abs(a - b) / np.maximum(np.abs(a), 1e-300))
    return {"values": int(a.size), "bit_identical": int(same.sum()),
            "max_rel": float(np.nanmax(rel)) if a.size else 0.0,
            "nan_mismatch": int((np.isnan(a) != np.isnan(b)).sum())}


def cpu() -> tuple[str, str]:
    text = Path("/proc/cpuinfo").read_text()
    info = dict(line.split(":", 1) for line in text.splitlines()[:40] if ":" in line)
    model = next((v.strip() for k, v in info.items() if k.strip() == "model name"), platform.machine())
    flags = next((v.split() for k, v in info.items() if k.strip() == "flags"), [])
    simd = [f for f in flags if f == "avx2" or f.startswith("avx512")]
    return model, " ".join(simd) or "neither avx2 nor avx512"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", type=Path)
    parser.add_argument("--new", type=Path)
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--cold-rounds", type=int, default=None, help="rounds that start on an empty cache "
                        "(default: all); the others reuse the cache the last cold round filled")
    parser.add_argument("--workloads", nargs="+", default=WORKLOADS)
    parser.add_argument("--batches", type=int, default=7, help="one-state batches per child")
    parser.add_argument("--work", type=Path, default=Path("/tmp/ab-work"))
    parser.add_argument("--results", type=Path, default=RESULTS / "ab_versions.md", help="the report's path")
    parser.add_argument("--quick", action="store_true", help="smoke run: small sizes, 1 round")
    parser.add_argument("--child", choices=["prepare", "run"], help=argparse.SUPPRESS)
    parser.add_argument("--spec", type=Path, help=argparse.SUPPRESS)
    opts = parser.parse_args()
    if opts.child:
        spec = json.loads(opts.spec.read_text())
        if opts.child == "prepare":
            sys.path.insert(0, spec["checkout"])
            prepare(spec["names"], Path(spec["path"]))
            return
        result = child(spec)
        tmp = Path(spec["result"] + ".tmp")
        tmp.write_text(json.dumps(result))
        os.replace(tmp, spec["result"])
        return
    if opts.old is None or opts.new is None:
        parser.error("--old and --new are required")
    run(opts)


def run(opts: argparse.Namespace) -> None:
    """Prepare the workloads, run the interleaved rounds, write the report."""
    began, wall = time.strftime("%Y-%m-%d %H:%M:%S"), time.perf_counter()
    sides = {"old": opts.old.resolve(), "new": opts.new.resolve()}
    commits = {s: git(p, "rev-parse", "--short=12", "HEAD") for s, p in sides.items()}
    work = opts.work
    work.mkdir(parents=True, exist_ok=True)
    rounds = 1 if opts.quick else opts.rounds
    cold_rounds = rounds if opts.cold_rounds is None else min(opts.cold_rounds, rounds)
    for checkout in sides.values():  # bytecode up front: neither side's timings byte-compile source
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(checkout / "symcompile")], check=True)
    wl_path = work / f"workloads-{commits['new']}.pickle"
    if not wl_path.exists():
        run_child("prepare", sides["new"], {"names": opts.workloads, "path": str(wl_path)}, work, "prepare")
    with open(wl_path, "rb") as fh:
        prepared = pickle.load(fh)
    missing = [n for n in opts.workloads if n not in prepared]
    if missing:
        wl_path.unlink()
        raise SystemExit(f"{wl_path} lacks {missing}: run again (it is rebuilt)")
    raw: dict = {"rounds": [], "checks": {}}
    for name in opts.workloads:
        kernels = ["MF", "flat"] if prepared[name]["matrices"] else ["flat"]
        sizes = [1_000, 10_000] if opts.quick else SIZES.get(name, [10_000, 1_000_000])
        for r in range(rounds):
            order = ["old", "new"] if r % 2 == 0 else ["new", "old"]
            for side in order:
                cache = work / f"ab-cache-{side}"
                cold = r < cold_rounds
                if cold:
                    shutil.rmtree(cache, ignore_errors=True)
                check = None
                if r == 0:
                    check = work / f"check-{name}-{side}"
                    shutil.rmtree(check, ignore_errors=True)
                    check.mkdir()
                load = loadavg()
                start = time.perf_counter()
                spec = {"workload": name, "workloads": str(wl_path), "kernels": kernels, "sizes": sizes,
                        "threads": [1, 2], "batches": opts.batches, "check": str(check) if check else None}
                res = run_child("run", sides[side], spec, work, f"{name}-{side}", cache)
                res.update(workload=name, side=side, round=r, cold=cold, load_before=load, load_after=loadavg(),
                           child_s=time.perf_counter() - start)
                raw["rounds"].append(res)
                print(f"{name} round {r + 1}/{rounds} {side}: {res['child_s']:.1f} s, load {load[0]:.2f}",
                      flush=True)
        for kernel in kernels:
            raw["checks"][f"{name}/{kernel}"] = {
                what: compare(work / f"check-{name}-old" / f"{kernel}-{what}.npy",
                              work / f"check-{name}-new" / f"{kernel}-{what}.npy") for what in ("one", "arrays")}
    raw["elapsed_s"] = time.perf_counter() - wall
    (work / f"{opts.results.stem}.json").write_text(json.dumps(raw, indent=1, default=str))
    text = report(opts, raw, prepared, sides, commits, began, cold_rounds, rounds)
    target = opts.results
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, target)
    print(text)


def command(opts: argparse.Namespace) -> str:
    """The command line that made the report."""
    parts = ["python benchmarks/ab_versions.py", f"--old {opts.old} --new {opts.new} --rounds {opts.rounds}"]
    if opts.cold_rounds is not None:
        parts.append(f"--cold-rounds {opts.cold_rounds}")
    if opts.workloads != WORKLOADS:
        parts.append(f"--workloads {' '.join(opts.workloads)}")
    return " ".join(parts + (["--quick"] if opts.quick else []))


def _stats(xs: list[float]) -> tuple[float, float, float]:
    return statistics.median(xs), min(xs), max(xs)


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def report(opts: argparse.Namespace, raw: dict, prepared: dict, sides: dict, commits: dict, began: str,
           cold_rounds: int, rounds: int) -> str:
    """The markdown report: machine, versions, per-workload table of old/new medians and ratios, checks."""
    model, simd = cpu()
    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    first = raw["rounds"][0]
    loads = [x["load_before"][0] for x in raw["rounds"]] + [x["load_after"][0] for x in raw["rounds"]]
    lines = [
        "# A/B: old against new symcompile on the float64 path (issue 24, \"no loss\")", "",
        f"Machine: {model}; {os.cpu_count()} CPUs (shared with other work); SIMD flags: {simd}; "
        f"{platform.platform()}; {gcc}.  ",
        f"Versions: python {first['python']}, numpy {first['numpy']}, sympy {first['sympy']}.  ",
        f"Old: `{commits['old']}` {git(sides['old'], 'log', '-1', '--format=%s')[:90]}…  ",
        f"New: `{commits['new']}` {git(sides['new'], 'log', '-1', '--format=%s')[:90]}…  ",
        f"Command: `{command(opts)}`; started {began}, {raw['elapsed_s'] / 60:.1f} min.  ",
        f"1-minute load average sampled before and after every subprocess: median {statistics.median(loads):.2f}, "
        f"min {min(loads):.2f}, max {max(loads):.2f}.", "",
        f"Method: {rounds} rounds per workload, one subprocess per side per round, the order alternating "
        f"(old first in even rounds); each subprocess has PYTHONPATH=<its checkout> and its own SYMCOMPILE_CACHE; "
        f"the first {cold_rounds} rounds start on an empty cache (cold build = compile() + the first calls, "
        "runtime extensions included), later rounds reuse it.  Each checkout's symcompile is byte-compiled "
        "(compileall) before the rounds, so no timing includes compiling Python source (a lazy import inside "
        "compile() would: PYTHONDONTWRITEBYTECODE may be set).  One state: `f(*floats)` (the first point's "
        f"values as Python floats) in {opts.batches} batches of ~{ONE_STATE_BATCH_S * 1e3:.0f} ms, median batch per "
        "subprocess, timed after the kernel's first calls and the value checks (arrays of points included), as a "
        "process that has called it on arrays is.  Arrays: one untimed call, then 3–15 timed (median per "
        "subprocess); threads 1 and 2 "
        "interleaved; `out=` a preallocated tuple (compile_peers' layout), fresh = `out=None` (the reused "
        "buffer freed first).  Each cell: the median over rounds of the per-subprocess values (min–max "
        "beside it); new÷old = ratio of the medians (< 1: new faster); per-round = the range of new÷old of "
        "the old/new pair of each round.  Kernels: `[M, F]` = compile(args, [M, F]) (PyDy's mass matrix and "
        "forcing), `flat` = compile(args, exprs), the flat list compile_peers' array rows use.", ""]
    for name in opts.workloads:
        p = prepared[name]
        runs = [x for x in raw["rounds"] if x["workload"] == name]
        n_points = len(p["ranges"])
        lines += [f"## {p['title']}", "",
                  f"{len(p['args'])} args ({n_points} per point), {len(p['exprs'])} outputs, "
                  f"{p['sizes']['dag_nodes']:,} distinct nodes; DAG fingerprint {p['fingerprint']} (both sides "
                  "rebuilt it node for node)." + (f" Sizes: {SIZE_NOTE[name]}." if name in SIZE_NOTE else ""), "",
                  "| kernel | row | unit | old median (min–max) | new median (min–max) | new÷old | per-round new÷old |",
                  "|---|---|---|---:|---:|---:|---:|"]
        kernels = list(runs[0]["kernels"])
        for kernel in kernels:
            label = "[M, F]" if kernel == "MF" else "flat"
            keys = [("one_state_us", "one state f(*floats)", "µs", 1.0)]
            keys += [(k, f"1e{len(k.split('|')[0]) - 1} pts, {k.split('|')[1]} thr, "
                      f"{'out= reused' if k.endswith('out') else 'fresh outputs'}", "ms", 1e3)
                     for k in runs[0]["kernels"][kernel] if k.count("|") == 2]
            keys += [(k, f"cold: {k[:-2].replace('_', ' ')}", "s", 1.0)
                     for k in ("compile_s", "first_one_state_s", "first_arrays_s")]
            keys.append(("cold_total", "cold build total", "s", 1.0))
            for key, row, unit, scale in keys:
                by_round: dict[int, dict[str, float]] = {}
                for x in runs:
                    if key.startswith(("compile", "first", "cold")) and not x["cold"]:
                        continue
                    k = x["kernels"][kernel]
                    v = (k["compile_s"] + k["first_one_state_s"] + k["first_arrays_s"]) if key == "cold_total" \
                        else k[key]
                    by_round.setdefault(x["round"], {})[x["side"]] = v * scale
                old = [v["old"] for v in by_round.values()]
                new = [v["new"] for v in by_round.values()]
                ratios = [v["new"] / v["old"] for v in by_round.values()]
                (mo, lo, ho), (mn, ln, hn) = _stats(old), _stats(new)
                lines.append(f"| {label} | {row} | {unit} | {_fmt(mo)} ({_fmt(lo)}–{_fmt(ho)}) | {_fmt(mn)} "
                             f"({_fmt(ln)}–{_fmt(hn)}) | **{mn / mo:.3f}** | {min(ratios):.3f}–{max(ratios):.3f} |")
        lines += ["", "Values, old against new (one state: the first point; arrays: "
                  f"{CHECK_POINTS} points, seed 1):", ""]
        for kernel in kernels:
            for what, c in raw["checks"][f"{name}/{kernel}"].items():
                if "shape" in c:
                    lines.append(f"- {kernel} {what}: shapes differ: {c['shape']}")
                    continue
                lines.append(f"- {kernel} {what}: {c['bit_identical']:,} of {c['values']:,} values bit-identical, "
                             f"max relative difference {c['max_rel']:.3g}, NaN mismatches {c['nan_mismatch']}")
        checked = {x["side"]: x for x in runs if x["round"] == 0}
        for kernel in kernels:
            types = {s: checked[s]["kernels"][kernel].get("one_state_type") for s in ("old", "new")}
            lines.append(f"- {kernel} one-state container: old `{types['old']}`, new `{types['new']}`; new "
                         f"`symc_scipy_set` in f.c_source: {checked['new']['kernels'][kernel].get('c_has_scipy_set')}")
        libs = {s: checked[s]["libraries"] for s in ("old", "new")}
        kernels_same = sorted(k for k in libs["new"] if k.startswith("_symc_fn_") and k in libs["old"])
        only_new = sorted(k for k in libs["new"] if k not in libs["old"])
        needed = {s: sorted({d for v in libs[s].values() for d in v["needed"]}) for s in libs}
        lines += [
            f"- scipy imported by the new subprocess (compile, calls): {checked['new']['scipy_imported']} "
            f"(old: {checked['old']['scipy_imported']}); `symc_scipy_set` in any new library: "
            f"{any(v['scipy_set'] for v in libs['new'].values())}",
            f"- libraries in the cache: old {len(libs['old'])}, new {len(libs['new'])}; kernel libraries with the "
            f"same cache key (same C, flags, compiler) on both sides: {len(kernels_same)} of "
            f"{sum(k.startswith('_symc_fn_') for k in libs['new'])}; only in new: "
            f"{', '.join(only_new) or 'none'}",
            f"- shared libraries linked (readelf NEEDED, all cache libraries): old {', '.join(needed['old'])}; "
            f"new {', '.join(needed['new'])}", ""]
    lines += ["Load average (1 min) before each subprocess, by workload and round (old/new):", ""]
    for name in opts.workloads:
        runs = [x for x in raw["rounds"] if x["workload"] == name]
        cells = [f"{x['side'][0]}{x['round'] + 1} {x['load_before'][0]:.2f}" for x in runs]
        lines.append(f"- {name}: " + ", ".join(cells))
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
