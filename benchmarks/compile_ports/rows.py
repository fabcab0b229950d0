"""The peers built on sympy.lambdify and autowrap: lambdify (numpy, math), lambdify + numba, ufuncify.

Every peer is built from scratch by `build_*` (timed as its cold build) and then
called as `run(prepare(values, n, buf))`: `prepare` (untimed) puts the inputs in
the tool's own layout and binds the output to the shared, reused buffer where the
tool can write into one; `run` is what the clock sees.  `matrix` gives the result
as (outputs, points) for the check against lambdify; `scalar` is one call with
plain Python floats (the ODE-integration regime).
"""

from __future__ import annotations

import inspect
import time
from typing import Any

import numpy as np
import sympy as sp

from benchmarks.compile_ports.workloads import Workload

LAMBDIFY_WORKING_SET = 256 << 20  # bytes of numpy temporaries per lambdify chunk
UFUNC_MAXARGS = 32  # sympy.utilities.autowrap.ufuncify's hard limit (NumPy's NPY_MAXARGS), sympy#9593


class Unsupported(Exception):
    """The tool cannot take this workload; the message says why (reported in the table)."""


class Peer:
    name = ""
    threads = "1"
    layout = "outputs"  # the buffer as (outputs, points); "points": (points, outputs)
    arrays = True  # takes arrays of points (lambdify "math" does not)

    def __init__(self, w: Workload) -> None:
        self.w, self.nout, self.build_s = w, len(w.exprs), 0.0
        self.notes: list[str] = []
        self.check: dict | None = None  # errors against the reference over many points, and at one state
        self.scalar_check: dict | None = None
        self.times: dict[int, list[float]] = {}
        self.first_call: dict[int, float] = {}
        self.skipped: dict[int, str] = {}
        self.one_state_s: list[float] = []

    def view(self, buf: np.ndarray, n: int) -> np.ndarray:
        flat = buf[: self.nout * n]
        return flat.reshape(self.nout, n) if self.layout == "outputs" else flat.reshape(n, self.nout)

    def prepare(self, values: list, n: int, buf: np.ndarray) -> Any:
        return values, n, self.view(buf, n)

    def run(self, prepared: Any) -> Any:
        raise NotImplementedError

    def matrix(self, result: Any, prepared: Any) -> np.ndarray:
        out = prepared[2]
        return out if self.layout == "outputs" else out.T

    def scalar(self, floats: list[float]) -> Any:
        raise NotImplementedError

    def scalar_vector(self, result: Any) -> np.ndarray:
        return np.array([float(r) for r in result])


def lambdified(w: Workload, module: str, as_tuple: bool = False):
    """sympy.lambdify(..., cse=True); a workload with named assignments passes them as the cse."""
    if w.named is not None:
        pairs, outputs = w.named
        wrap = tuple if as_tuple else list
        return sp.lambdify(w.args, wrap(outputs), module, cse=lambda e: (pairs, wrap(e)))
    return sp.lambdify(w.args, tuple(w.exprs) if as_tuple else w.exprs, module, cse=True)


class LambdifyNumpy(Peer):
    name = "sympy.lambdify numpy, cse"

    def __init__(self, w: Workload) -> None:
        super().__init__(w)
        start = time.perf_counter()
        self.fn = lambdified(w, "numpy")
        self.build_s = time.perf_counter() - start
        lines = len(inspect.getsource(self.fn).splitlines())
        # every cse temporary of a call stays alive until it returns: bound the working set
        self.chunk = int(min(65_536, max(1_024, LAMBDIFY_WORKING_SET // (8 * (lines + self.nout)))))
        self.notes.append(f"called in chunks of {self.chunk} points (its {lines} temporaries stay alive per call)")

    def run(self, prepared: Any) -> Any:
        values, n, out = prepared
        with np.errstate(all="ignore"):  # numpy.select evaluates every branch; checked against the oracle
            for a in range(0, n, self.chunk):
                b = min(n, a + self.chunk)
                part = [v[a:b] if isinstance(v, np.ndarray) else v for v in values]
                for k, r in enumerate(self.fn(*part)):
                    out[k, a:b] = r
        return out

    def scalar(self, floats: list[float]) -> Any:
        with np.errstate(all="ignore"):
            return self.fn(*floats)


class LambdifyMath(Peer):
    name = "sympy.lambdify math, cse"
    arrays = False

    def __init__(self, w: Workload) -> None:
        super().__init__(w)
        start = time.perf_counter()
        self.fn = lambdified(w, "math")
        self.build_s = time.perf_counter() - start

    def scalar(self, floats: list[float]) -> Any:
        return self.fn(*floats)


class LambdifyNumba(Peer):
    """lambdify(..., "math", cse=True) under numba.njit, called per point from a prange loop."""

    layout = "points"

    def __init__(self, w: Workload, threads: int) -> None:
        import numba

        super().__init__(w)
        self.name, self.threads = "lambdify math, cse + numba.njit(parallel) prange", str(threads)
        numba.set_num_threads(threads)
        start = time.perf_counter()
        self.fn = numba.njit(lambdified(w, "math", as_tuple=True))
        names = [f"a{k}" for k in range(len(w.args))]
        call = ", ".join(f"{nm}[p]" if a in w.ranges else nm for nm, a in zip(names, w.args))
        # the stores live in their own (serial) function: unrolled in the prange body, numba's parfor
        # passes took ~8 minutes on the 10-link pendulum's 506 outputs
        stores = "\n".join(f"    out[p, {k}] = r[{k}]" for k in range(self.nout))  # a mixed int/float tuple
        src = (f"def store(out, p, r):\n{stores}\n\n"
               f"def driver(out, {', '.join(names)}):\n    for p in numba.prange(out.shape[0]):\n"
               f"        store(out, p, fn({call}))\n")
        namespace: dict[str, Any] = {"numba": numba, "fn": self.fn}
        exec(compile(src, f"<numba driver for {w.name}>", "exec"), namespace)
        namespace["store"] = numba.njit(namespace["store"])
        self.driver = numba.njit(parallel=True)(namespace["driver"])
        tiny = w.values(2)
        self.driver(np.empty((2, self.nout)), *tiny)  # numba compiles on the first call: part of the build
        self.fn(*[float(np.ravel(v)[0]) for v in tiny])
        self.build_s = time.perf_counter() - start

    def run(self, prepared: Any) -> Any:
        values, n, out = prepared
        self.driver(out, *values)
        return out

    def scalar(self, floats: list[float]) -> Any:
        return self.fn(*floats)


class Ufuncify(Peer):
    """sympy.utilities.autowrap.ufuncify, backend numpy: outputs split over ufuncs of ≤ 32 arguments."""

    name = "sympy ufuncify (numpy backend)"

    def __init__(self, w: Workload) -> None:
        from sympy.utilities.autowrap import ufuncify

        super().__init__(w)
        nargs = len(w.args)
        if w.is_dag and nargs + 1 <= UFUNC_MAXARGS:
            raise Unsupported("ufuncify prints the expression tree without cse: it never ends on this DAG")
        if nargs + 1 > UFUNC_MAXARGS:
            raise Unsupported(f"sympy#9593: ufuncify takes at most {UFUNC_MAXARGS} arguments in + out "
                              f"(NumPy's NPY_MAXARGS, hard-coded in sympy); this workload has {nargs} inputs")
        per = UFUNC_MAXARGS - nargs
        start = time.perf_counter()
        self.parts = []
        for k0 in range(0, self.nout, per):
            k1 = min(self.nout, k0 + per)
            self.parts.append((ufuncify(w.args, w.exprs[k0:k1], backend="numpy"), k0, k1))
        self.build_s = time.perf_counter() - start
        if len(self.parts) > 1:
            self.notes.append(f"{len(self.parts)} ufuncs of ≤ {per} outputs each ({nargs} inputs + outputs ≤ 32)")
        self.notes.append("no cse: ufuncify's code printer has none")

    def run(self, prepared: Any) -> Any:
        values, n, out = prepared
        with np.errstate(all="ignore"):
            for u, k0, k1 in self.parts:
                u(*values, out=tuple(out[k] for k in range(k0, k1)) if k1 - k0 > 1 else out[k0])
        return out

    def scalar(self, floats: list[float]) -> Any:
        res: list = []
        for u, k0, k1 in self.parts:
            r = u(*floats)
            res.extend(r if k1 - k0 > 1 else [r])
        return res
