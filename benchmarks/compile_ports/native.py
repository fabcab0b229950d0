"""The peers with a compiler of their own: SymEngine LLVM, JAX jit, CasADi JIT, and symcompile.

Same protocol as benchmarks/compile_ports/rows.py (build = cold set-up, prepare
untimed, run timed).  symcompile's rows are written against the API pinned in
issue 13 (`compile(args, exprs)`, `f(*values, threads=, out=)`); where
`symcompile.compile` does not exist yet they are reported "not available".
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.compile_ports.convert import CasadiTarget, SymEngineTarget, convert_workload
from benchmarks.compile_ports.report import MATRICES_ROW, symc_name
from benchmarks.compile_ports.rows import Peer, Unsupported, lambdified
from benchmarks.compile_ports.workloads import Workload

ROOT = Path(__file__).resolve().parents[2]
CASADI_FLAGS = ["-O3", "-march=native"]  # no -ffast-math: NaN/inf semantics stay
CASADI_CHUNK = 65_536  # points per CasADi map: its memory grows with the map's n


def _columns(w: Workload, values: list, n: int, which: list) -> np.ndarray:
    """The values of `which` args as one C-contiguous (n, len(which)) array (scalars repeated)."""
    index = {a: k for k, a in enumerate(w.args)}
    x = np.empty((n, len(which)))
    for c, a in enumerate(which):
        x[:, c] = values[index[a]]
    return x


class SymEngineLLVM(Peer):
    name = "SymEngine Lambdify llvm, cse (per point)"
    layout = "points"

    def __init__(self, w: Workload) -> None:
        import symengine as se

        super().__init__(w)
        if not se.have_llvm:
            raise Unsupported("this symengine was built without LLVM (symengine.have_llvm is False)")
        start = time.perf_counter()
        args, outs = convert_workload(w, SymEngineTarget())
        self.fn = se.Lambdify(args, outs, backend="llvm", cse=True)
        self.build_s = time.perf_counter() - start
        self.notes.append("inputs as one (N, nargs) array, constants repeated per row")

    def prepare(self, values: list, n: int, buf: np.ndarray) -> Any:
        return _columns(self.w, values, n, self.w.args), n, self.view(buf, n)

    def run(self, prepared: Any) -> Any:
        x, n, out = prepared
        self.fn(x, out=out)
        return out

    def scalar(self, floats: list[float]) -> Any:
        return self.fn(floats)

    def scalar_vector(self, result: Any) -> np.ndarray:
        return np.asarray(result, dtype=float).ravel()


class JaxJit(Peer):
    """lambdify(..., "jax", cse=True) under jax.jit, x64; inputs already on the device."""

    name = "JAX jit (x64, CPU)"
    threads = "XLA"

    def __init__(self, w: Workload) -> None:
        import jax

        jax.config.update("jax_enable_x64", True)  # before any array is made
        super().__init__(w)
        self.jax = jax
        start = time.perf_counter()
        self.fn = jax.jit(lambdified(w, "jax"))
        jax.block_until_ready(self.fn(*[jax.device_put(v) if isinstance(v, np.ndarray) else v
                                        for v in w.values(2)]))  # trace + compile on the first call
        self.build_s = time.perf_counter() - start
        self.notes.append("re-traces and compiles for each new number of points (untimed warm-up)")

    def prepare(self, values: list, n: int, buf: np.ndarray) -> Any:
        return [self.jax.device_put(v) if isinstance(v, np.ndarray) else v for v in values], n, None

    def run(self, prepared: Any) -> Any:
        return self.jax.block_until_ready(self.fn(*prepared[0]))

    def matrix(self, result: Any, prepared: Any) -> np.ndarray:
        n = prepared[1]
        return np.stack([np.broadcast_to(np.asarray(r, dtype=float), (n,)) for r in result])

    def scalar(self, floats: list[float]) -> Any:
        return self.jax.block_until_ready(self.fn(*floats))


class CasadiJit(Peer):
    """An SX Function JIT-compiled by gcc, mapped over the points on threads, through FunctionBuffer."""

    layout = "points"

    def __init__(self, w: Workload, threads: int) -> None:
        import casadi as ca

        super().__init__(w)
        self.ca, self.nthreads = ca, threads
        self.name, self.threads = "CasADi SX, JIT (gcc), map thread", str(threads)
        start = time.perf_counter()
        args, outs = convert_workload(w, CasadiTarget())
        sym = dict(zip(w.args, args))
        self.consts = [a for a in w.args if a not in w.ranges]
        inputs = [ca.vertcat(*[sym[a] for a in w.point_args])]
        if self.consts:
            inputs.append(ca.vertcat(*[sym[a] for a in self.consts]))
        out = ca.vertcat(*[o if isinstance(o, ca.SX) else ca.SX(float(o)) for o in outs])
        scratch = tempfile.mkdtemp(prefix="casadi-jit-")  # CasADi writes its C and objects to the cwd else
        atexit.register(shutil.rmtree, scratch, True)
        opts = {"jit": True, "compiler": "shell", "jit_cleanup": False,
                "jit_options": {"compiler": "gcc", "flags": CASADI_FLAGS, "verbose": False, "cleanup": False,
                                "directory": scratch + os.sep}}
        self.fn = ca.Function("f", inputs, [out], opts)
        self.build_s = time.perf_counter() - start
        self._one: tuple | None = None
        self.notes.append(f"JIT flags {' '.join(CASADI_FLAGS)}; FunctionBuffer on numpy arrays, constants "
                          f"repeated per point; maps of at most {CASADI_CHUNK} points")

    def prepare(self, values: list, n: int, buf: np.ndarray) -> Any:
        # map(n, "thread", k) needs every input per point: with reduce_in (constants once) CasADi 3.8's
        # thread map ran 30x slower than serial here at 1e4 points and aborted the process at 1e5.
        # A map's own memory grows with its n (pendulum10 at 1e6 points went past 19 GB before its first
        # evaluation), so points go through maps of at most CASADI_CHUNK points, one buffer per chunk.
        x = _columns(self.w, values, n, self.w.point_args)  # C (n, k) = CasADi's column-major (k, n)
        p = _columns(self.w, values, n, self.consts)
        out = self.view(buf, n)
        maps: dict[int, Any] = {}
        chunks = []
        for a in range(0, n, CASADI_CHUNK):
            b = min(n, a + CASADI_CHUNK)
            if b - a not in maps:
                maps[b - a] = self.fn.map(b - a, "thread", self.nthreads)
            fb, evaluate = maps[b - a].buffer()
            fb.set_arg(0, memoryview(x[a:b].reshape(-1)))
            if self.consts:
                fb.set_arg(1, memoryview(p[a:b].reshape(-1)))
            fb.set_res(0, memoryview(out[a:b].reshape(-1)))
            chunks.append((fb, evaluate))
        return (chunks, maps, x, p), n, out

    def run(self, prepared: Any) -> Any:
        (chunks, *_), _, out = prepared
        for fb, evaluate in chunks:
            evaluate()
            if fb.ret() != 0:
                raise RuntimeError(f"CasADi evaluation returned {fb.ret()}")
        return out

    def scalar(self, floats: list[float]) -> Any:
        """One state through FunctionBuffer ("evaluating with minimal overhead"): F(x, p) costs ~50 µs more."""
        if self._one is None:
            x1, p1, o1 = np.empty(len(self.w.point_args)), np.empty(len(self.consts)), np.empty(self.nout)
            fb, evaluate = self.fn.buffer()
            fb.set_arg(0, memoryview(x1))
            if self.consts:
                fb.set_arg(1, memoryview(p1))
            fb.set_res(0, memoryview(o1))
            self._one = (fb, evaluate, x1, p1, o1)
        fb, evaluate, x1, p1, o1 = self._one
        x1[:] = [f for f, a in zip(floats, self.w.args) if a in self.w.ranges]
        if self.consts:
            p1[:] = [f for f, a in zip(floats, self.w.args) if a not in self.w.ranges]
        evaluate()
        return o1.copy()


class Symcompile(Peer):
    def __init__(self, w: Workload, fn: Any, build_s: float, threads: int, reuse: bool) -> None:
        super().__init__(w)
        self.fn, self.build_s, self.nthreads, self.reuse = fn, build_s, threads, reuse
        self.threads = str(threads)
        self.name = symc_name(threads, reuse)

    def prepare(self, values: list, n: int, buf: np.ndarray) -> Any:
        out = self.view(buf, n)
        return values, n, (tuple(out[k] for k in range(self.nout)) if self.reuse else None), out

    def run(self, prepared: Any) -> Any:
        values, _, outs, _ = prepared
        return self.fn(*values, threads=self.nthreads, out=outs)

    def matrix(self, result: Any, prepared: Any) -> np.ndarray:
        n = prepared[1]
        return np.stack([np.broadcast_to(np.asarray(r, dtype=float), (n,)) for r in result])

    def scalar(self, floats: list[float]) -> Any:
        return self.fn(*floats, threads=self.nthreads)


class SymcompileMatrices(Peer):
    """Compiled from the model's own matrices: what an ODE right-hand side and a batch solve ask for.

    One state: the flat list of a workload comes back as one numpy scalar per output (506 for the
    10-link pendulum: ~30 µs of packaging alone); `compile(args, [M, F])` returns the two arrays.
    Many: (points, n, n) and (points, n, 1) arrays, points first as numpy.linalg.solve takes them
    (numba's row writes the same point-major layout), in the reused buffer.
    """

    name = MATRICES_ROW

    def __init__(self, w: Workload, fn: Any, build_s: float, threads: int) -> None:
        super().__init__(w)
        self.fn, self.build_s, self.nthreads, self.threads = fn, build_s, threads, str(threads)

    def prepare(self, values: list, n: int, buf: np.ndarray) -> Any:
        # the two arrays are the reused buffer's first n·rows·cols values and the next: resident, as every
        # row's outputs (a big size prepares each run afresh)
        outs, at = [], 0
        for m in self.w.matrices:
            outs.append(buf[at:at + n * m.rows * m.cols].reshape(n, m.rows, m.cols))
            at += n * m.rows * m.cols
        return values, n, tuple(outs)

    def run(self, prepared: Any) -> Any:
        values, _, outs = prepared
        return self.fn(*values, threads=self.nthreads, out=outs)

    def matrix(self, result: Any, prepared: Any) -> np.ndarray:
        n = prepared[1]
        return np.concatenate([o.reshape(n, -1) for o in prepared[2]], axis=1).T

    def scalar(self, floats: list[float]) -> Any:
        return self.fn(*floats)

    def scalar_vector(self, result: Any) -> np.ndarray:
        return np.concatenate([np.ravel(r) for r in result])


def symcompile_rows(w: Workload, cores: int) -> list[Peer]:
    """One cold compile (fresh kernel cache), shared by the 1-thread, all-threads and fresh-output rows."""
    try:
        from symcompile import compile as symcompile_compile
    except ImportError as err:
        raise Unsupported(f"not available: symcompile.compile cannot be imported ({err})") from None
    start = time.perf_counter()
    fn = symcompile_compile(w.args, list(w.exprs))
    compiled = time.perf_counter() - start
    fn(*w.values(2), threads=1)  # a lazy JIT pays here
    build_s = time.perf_counter() - start
    rows = [Symcompile(w, fn, build_s, 1, True), Symcompile(w, fn, build_s, cores, True),
            Symcompile(w, fn, build_s, cores, False)]
    census = getattr(fn, "census", None)
    rows[0].notes.append(f"compile() {compiled:.2f} s + first call {build_s - compiled:.2f} s")
    if census is not None:
        rows[0].notes.append(f"census: {census}")
    if w.matrices is not None:
        start = time.perf_counter()
        fn = symcompile_compile(w.args, list(w.matrices))
        fn(*(float(np.ravel(v)[0]) for v in w.values(1)))
        one_state = time.perf_counter() - start
        fn(*w.values(2), threads=1)  # the kernel for arrays of points: a second build
        shapes = " and ".join(f"{m.rows}x{m.cols}" for m in w.matrices)
        rows.append(SymcompileMatrices(w, fn, time.perf_counter() - start, cores))
        rows[-1].notes.append(f"compile(args, [{shapes} Matrix]): returns the {len(w.matrices)} arrays; cold build: "
                              f"compile() and the one-state kernel {one_state:.2f} s, then the kernel for arrays")
    return rows


CACHED_CHILD = """
import json, sys, time
sys.path.insert(0, sys.argv[1])
from benchmarks.compile_ports.workloads import load
w = load(sys.argv[2])
from symcompile import compile
start = time.perf_counter()
f = compile(w.args, list(w.exprs))
compiled = time.perf_counter()
f(*w.values(2), threads=1)
print(json.dumps({"compile_s": compiled - start, "first_call_s": time.perf_counter() - compiled}))
"""


def symcompile_cached_build(name: str) -> dict:
    """compile() in a new process whose kernel cache this run already filled (issue 13: ≤ 0.1 s)."""
    out = subprocess.run([sys.executable, "-c", CACHED_CHILD, str(ROOT), name], capture_output=True, text=True,
                         env=dict(os.environ), timeout=900)
    if out.returncode != 0:
        return {"error": out.stderr.strip().splitlines()[-1] if out.stderr.strip() else f"exit {out.returncode}"}
    return json.loads(out.stdout.strip().splitlines()[-1])
