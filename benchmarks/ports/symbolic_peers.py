"""The front end's own expressions, evaluated by sympy.lambdify and by SymEngine.

Both peers take exactly the named assignments `derive_kernel` produces (the
regularized variant), so they compute the same composed expressions as the
compiled kernel; only the evaluator differs.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import sympy as sp

from symcompile.derive.chambers import derive_kernel
from symcompile.passes.cse import eliminate_dead
from symcompile.result import Render
from symcompile.variant import Variant

OUTPUTS = ("radiance_r", "radiance_g", "radiance_b", "pcode", "rcode", "t_primary", "t_reflected")
CHUNK = 65_536  # pixels per lambdify call: its numpy intermediates all stay alive at once


def _kernel(scene):
    # the plain derivation (prune=False): its checker is sin(πx)·sin(πy), which every peer can evaluate
    return eliminate_dead(derive_kernel(Variant(scene.model, scene.selftest, scene.depth), prune=False))


def _args(k):
    return [k.loop["col"], k.loop["row"], k.loop["n_cols"], k.loop["n_rows"], *k.params]


def named_outputs(k) -> dict:
    """The kernel's output values under the names the ports use (radiance_r … t_reflected)."""
    rgb, (pcode,), (rcode,), t = (k.output(n).values for n in ("radiance", "pcode", "rcode", "t"))
    return dict(zip(OUTPUTS, (*rgb, pcode, rcode, *t)))


class Lambdified:
    """sympy.lambdify(..., 'numpy') with the kernel's assignments as its cse."""

    def __init__(self, scene):
        start = time.perf_counter()
        k = _kernel(scene)
        pairs = [(a.lhs, a.rhs) for a in k.assignments]
        self.k = k
        self.fn = sp.lambdify(_args(k), [named_outputs(k)[n] for n in OUTPUTS], "numpy",
                              cse=lambda exprs: (pairs, list(exprs)))
        self.setup_s = time.perf_counter() - start

    def render(self, scene, width: int, height: int) -> Render:
        vals = scene.kernel_values()
        start = time.perf_counter()
        jj, ii = np.divmod(np.arange(width * height, dtype=np.float64), width)
        out = np.empty((width * height, len(OUTPUTS)))
        with warnings.catch_warnings():  # numpy.select evaluates every branch: expected warnings
            warnings.simplefilter("ignore", RuntimeWarning)
            for a in range(0, width * height, CHUNK):
                b = min(a + CHUNK, width * height)
                n = b - a
                params = [np.full(n, bool(vals[str(p)])) if p in self.k.flags else vals[str(p)]
                          for p in self.k.params]
                res = self.fn(ii[a:b], jj[a:b], float(width), float(height), *params)
                for c, r in enumerate(res):
                    out[a:b, c] = np.broadcast_to(r, (n,))
        seconds = time.perf_counter() - start
        out = out.reshape(height, width, len(OUTPUTS))
        return Render(out[..., :3].copy(), out[..., 3].astype(np.uint8), out[..., 4].astype(np.uint8),
                      out[..., 5:7].copy(), "lambdify", seconds)


class SymEngineLLVM:
    """symengine.Lambdify(backend='llvm', cse=True): one call per pixel, single-threaded.

    Truth values go to SymEngine as 0/1 numbers (and = product, or = 1 − Π(1 − x),
    not = 1 − x, a comparison = Piecewise((1, c), (0, True))): given as Booleans,
    SymEngine canonicalises them (a Not pushed through every And below it), which
    unshares the DAG and ran out of 8 GiB before Lambdify returned.
    """

    def __init__(self, scene):
        import symengine as se

        start = time.perf_counter()
        k = _kernel(scene)
        env: dict = {}
        ops = {sp.Add: se.Add, sp.Mul: se.Mul, sp.Pow: se.Pow, sp.Max: se.Max, sp.Min: se.Min, sp.sin: se.sin}
        relations = {sp.StrictLessThan: se.Lt, sp.LessThan: se.Le, sp.StrictGreaterThan: se.Gt,
                     sp.GreaterThan: se.Ge}
        one = se.Integer(1)

        def truth(c):  # a sympy truth value as a 0/1 SymEngine number
            if c is sp.true or c is sp.false:
                return one if c is sp.true else se.Integer(0)
            if isinstance(c, sp.Symbol):  # a flag (passed as 0.0/1.0) or a named truth value
                return env.get(c, se.Symbol(str(c)))
            if isinstance(c, sp.And):
                return se.Mul(*[truth(a) for a in c.args])
            if isinstance(c, sp.Or):
                return one - se.Mul(*[one - truth(a) for a in c.args])
            if isinstance(c, sp.Not):
                return one - truth(c.args[0])
            rel = relations[type(c)](conv(c.args[0]), conv(c.args[1]))
            return se.Piecewise((one, rel), (se.Integer(0), True))

        def conv(e):  # sympy → symengine, substituting named stages (symengine shares the subtrees)
            if isinstance(e, sp.Symbol):
                return env[e] if e in env else se.Symbol(str(e))
            if e.is_Number or e is sp.pi:
                return se.sympify(e)
            if isinstance(e, sp.Piecewise):
                return se.Piecewise(*[(conv(v), True if c is sp.true else se.Gt(truth(c), 0)) for v, c in e.args])
            return ops[type(e)](*[conv(a) for a in e.args])

        for a in k.assignments:
            env[a.lhs] = truth(a.rhs) if a.is_bool else conv(a.rhs)
        self.k = k
        self.fn = se.Lambdify([se.Symbol(str(s)) for s in _args(k)], [conv(named_outputs(k)[n]) for n in OUTPUTS],
                              backend="llvm", cse=True)
        self.setup_s = time.perf_counter() - start

    def render(self, scene, width: int, height: int) -> Render:
        vals = scene.kernel_values()
        pv = [vals[str(p)] for p in self.k.params]
        start = time.perf_counter()
        inputs = np.empty((height, width, 4 + len(pv)))
        jj, ii = np.mgrid[0:height, 0:width]
        inputs[..., 0], inputs[..., 1], inputs[..., 2], inputs[..., 3] = ii, jj, width, height
        inputs[..., 4:] = pv
        res = np.asarray(self.fn(inputs))  # Lambdify broadcasts over leading axes, point by point
        seconds = time.perf_counter() - start
        return Render(res[..., :3].copy(), res[..., 3].astype(np.uint8), res[..., 4].astype(np.uint8),
                      res[..., 5:7].copy(), "symengine", seconds)
