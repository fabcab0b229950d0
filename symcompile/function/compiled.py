"""`compile(args, expr)`: a user's SymPy expressions as a threaded, SIMD, cached numpy callable.

The driver reads like the pipeline: `inspect` (check, type, digest) →
`lower` (shallow named assignments) → the one pipeline with the function
options (dead code → joint cse → forward-mode derivatives for `wrt=` →
first-use order; then hoisting for the call's pattern of scalar / per-row /
per-element arguments; `emit/function_kernel.py`) → the one C emitter → the one
store and JIT (`jit/store.py`) → the loop runner.  Everything after `inspect`
is done lazily, once per argument pattern, and its C is recorded on disk under
the input's digest: a second process that compiles the same expressions loads
the built library without touching sympy again.
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import sympy as sp

from symcompile.emit.abi import TABLE_STORES
from symcompile.emit.function_record import FIELDS, Census
from symcompile.emit.reals import F32, F64, REALS, Real
from symcompile.emit.streams import fresh_outputs
from symcompile.expressions.conventions import pack, unpack
from symcompile.expressions.errors import ImplementedCall
from symcompile.expressions.front import Signature, inspect
from symcompile.function.arguments import (
    ComplexArgument,
    Prepared,
    check_out,
    flat_list,
    flatten,
    prepare,
    real_of,
    uniform,
)
from symcompile.function.complex_call import call_complex, complex_value
from symcompile.function.one_state import OneState, one_number, scalar_if_0d
from symcompile.function.staged import StagedFunction, implemented_calls, refuse_wrt
from symcompile.ir import Kernel
from symcompile.jit import store
from symcompile.jit.build import Library
from symcompile.locks import ProcessLock
from symcompile.memory import check_call_memory
from symcompile.runtime.calls import Call, check_threads, scaled_by_work
from symcompile.runtime.point import AS_LIST, point_call, spec

FUNCTIONS = store.Kind("functions", "symcompile.emit.function_kernel", FIELDS)
LOW_OPT_STATEMENTS = 20_000  # beyond this, -O1: a 60k-statement chain built in 5.5 s (-O2: 9.1 s) and ran as fast
# values of many-valued outputs (matrices), each stored by its own line: beyond this, -O1 too.  The 20-link
# pendulum's [M, F] (1806 values) built in 11 s at -O1, 37 s at -O2, 53 s at -O3, and ran as fast (1e4 points,
# 2 threads: 15.2 / 15.1 / 15.0 ms); one-value outputs go through tables (emit/emitter.py) and do not count
LOW_OPT_UNROLLED = 1000
KEPT_SHAPES = 8  # broadcast shapes whose output shapes a function remembers


class CompiledFunction:
    """A compiled SymPy expression (or list, or Matrix): call it on numbers or numpy arrays."""

    def __init__(self, sig: Signature):
        self.signature = sig
        self.args = sig.args
        self.wrt = tuple(sig.args[k] for k in sig.wrt)
        self.name = f"fn_{sig.digest[:12]}"
        self._lock = ProcessLock()  # a child forked while another thread builds must not inherit it held
        self._optimised: dict[tuple[bool, ...], Kernel] = {}  # per complex mask (() when no argument is complex)
        self._libraries: dict[tuple, Library] = {}  # per (complex mask, pattern, real type): `_key`
        self._sharing: dict[tuple, tuple[int, int]] = {}  # (tile, minimum for threads) per `_key`
        self._census: Census | None = None
        self._names = sig.names or tuple(str(a) for a in sig.args)
        self._layout = sig.layout  # () when every parameter is one Symbol
        self._repack: Any = None  # the fast one-state call's flat tuple → the result's containers
        self._float_types = [float] * len(sig.args)
        self._point: OneState | None = None
        self._fast_spec: tuple | None = None  # runtime/point.py: set once the one-state kernel is loaded
        self._fast_call: Any = None
        self._direct: tuple | None = None  # `_fast_spec` where the values need no flattening: tried first
        self._uses: tuple[bool, ...] | None = None  # `_used`: found on the first call with a float32
        self._shapes_of: dict[tuple[int, ...], list] = {}  # `_output_shapes` per broadcast shape

    def __reduce__(self) -> tuple:
        """Pickled as its checked signature: a worker process re-creates it once (its cache finds the C)."""
        return function_from_signature, (self.signature,)

    def __repr__(self) -> str:
        shapes, kind = self.signature.shapes, self.signature.kind
        out = ("one expression" if kind == "expr" else f"a list of {len(shapes)}" if kind == "list"
               else f"a {shapes[0][0]}x{shapes[0][1]} Matrix")
        wrt = f", wrt=({', '.join(map(str, self.wrt))})" if self.wrt else ""
        wrt += ", order=2" if self.signature.order == 2 else ""
        return f"<symcompile.compile of {out} in ({', '.join(map(str, self.args))}){wrt}>"

    # --- the pipeline ----------------------------------------------------------------
    def optimised(self, mask: tuple[bool, ...] = ()) -> Kernel:
        """The kernel before hoisting: lowered, through the pattern-free passes (built once per complex mask:
        which arguments are complex)."""
        with self._lock:
            if mask not in self._optimised:
                from symcompile.emit import function_kernel  # the generator: only when C is generated

                self._optimised[mask] = function_kernel.optimised(self.signature, self.name, mask)
            return self._optimised[mask]

    def specialised(self, pattern: tuple[int, ...], mask: tuple[bool, ...] = ()) -> Kernel:
        """The kernel for one pattern of argument levels (0 scalar, 1 per row, 2 per element), hoisted."""
        from symcompile.emit import function_kernel

        return function_kernel.specialised(self.signature, self.optimised(mask), pattern, mask)

    def _source(self, pattern: tuple[int, ...], mask: tuple[bool, ...] = (),
                real: Real = F64) -> tuple[str, str, store.Generator]:
        """The store's name, key and generator of a pattern's C (a complex mask tags it `c<mask>_`, a float32
        kernel `f32_`)."""
        tag = ("" if real is F64 else f"{real.name}_") + \
            (f"c{''.join('1' if c else '0' for c in mask)}_" if any(mask) else "") + _pattern_tag(pattern)
        return (f"{self.name}_{tag}", f"{self.signature.digest} {tag}",
                lambda: self._generate(pattern, mask, real))

    def _generate(self, pattern: tuple[int, ...], mask: tuple[bool, ...], real: Real) -> tuple[str, dict[str, Any]]:
        """The C of a pattern: what the store calls when no record of it is cached.  The generator is imported
        here, so a process whose records are cached never imports the emitter (~0.1 s)."""
        from symcompile.emit import function_kernel

        return function_kernel.generate(self.signature, self.optimised(mask), pattern, mask, real)

    def source(self, pattern: tuple[int, ...] | None = None, mask: tuple[bool, ...] = (), dtype: Any = None) -> str:
        """The generated C of a pattern (default: every argument an array varying per element); with a complex
        `mask` (which arguments are complex) the pattern has a level for each part of those; `dtype` float32: the
        float32 kernel's (docs/compile.md, "dtypes")."""
        n = len(self.args) + sum(mask)
        kernels = {np.dtype(r.numpy): r for r in REALS.values()}
        if dtype is not None and np.dtype(dtype) not in kernels:
            raise ValueError(f"dtype: kernels are float64 or float32, got {np.dtype(dtype)}")
        real = F64 if dtype is None else kernels[np.dtype(dtype)]
        return store.source(FUNCTIONS, *self._source((2,) * n if pattern is None else pattern, mask, real)).c

    @property
    def c_source(self) -> str:
        return self.source()

    @property
    def census(self) -> Census:
        if self._census is None:
            census = store.source(FUNCTIONS, *self._source((2,) * len(self.args))).meta["census"]
            self._census = Census(**{k: tuple(v) if isinstance(v, list) else v for k, v in census.items()})
        return self._census

    @staticmethod
    def _key(pattern: tuple[int, ...], mask: tuple[bool, ...], real: Real) -> tuple:
        key = (mask, pattern) if mask else pattern
        return key if real is F64 else (real.name, key)

    def library(self, pattern: tuple[int, ...], mask: tuple[bool, ...] = (), real: Real = F64) -> Library:
        """The kernel of one pattern (and complex mask, and real type), built on first use."""
        key = self._key(pattern, mask, real)
        lib = self._libraries.get(key)
        if lib is None:
            lib, statements = store.built(FUNCTIONS, *self._source(pattern, mask, real), _loaded, _flags)
            # work per element: its assignments and the values it stores (how threads share it out)
            self._sharing[key] = scaled_by_work(statements + sum(o[2] for o in lib.info["outputs"]))
            self._libraries[key] = lib
        return lib

    def export_c(self, directory: str | os.PathLike, name: str, dtype: Any = None) -> tuple[Path, Path]:
        """Write `name.h` and `name.c` into `directory`: this function as C99 that links libm only, for a
        program without Python (docs/compile.md, "Standalone C: export_c"); `dtype=np.float32`: in float32,
        the statements of the float32 kernel; returns the two paths."""
        from symcompile.function.export import export_c  # the export's module only when it is used

        return export_c(self, directory, name, dtype)

    # --- calling ---------------------------------------------------------------------
    def __call__(self, *values: Any, threads: int | None = None, out: Any = None) -> Any:
        spec = self._direct
        if spec is not None and out is None and threads is None:  # one state of numbers, in C: first, alone
            result = self._fast_call(spec, values)
            if result is not NotImplemented:  # a value the C call does not take: the general path
                repack = self._repack
                return result if repack is None else repack(result)
        return self._call(values, threads, out)

    def _call(self, values: tuple, threads: int | None, out: Any) -> Any:
        if self._layout:
            if any(hasattr(v, "__dask_graph__") for v in values):
                raise ValueError("arguments: dask arrays are taken by functions of plain Symbols only (args here "
                                 "nests sequences, matrices or indexed bases); pass their entries as Symbols")
            values = tuple(flatten(self._layout, values, len(self.args)))
        if out is None:  # one state of numbers (an ODE integrator's call, f(*y)): in C where it can be
            if threads is not None:
                check_threads(threads)  # one element runs on one thread, but a bad value is still named
            if self._point is None and len(values) == len(self.args) and all(map(one_number, values)):
                self._point_call()
            if self._fast_spec is not None:
                result = self._fast_call(self._fast_spec, values)
                if result is NotImplemented and self._single_point(values):
                    result = self._fast_call(self._fast_spec, values)  # now with the float32 kernel
                if result is not NotImplemented:
                    return result if self._repack is None else self._repack(result)
            elif self._point is not None and list(map(type, values)) == self._float_types:
                return self._point(values)  # derivatives, which the C call does not package
        if len(values) != len(self.args):
            raise ValueError(f"arguments: takes {len(self.args)} values ({', '.join(self._names)}), "
                             f"got {len(values)}")
        # the common batch first (float64 arrays of one shape, floats): no dask, complex or dtype tests
        prep = None if self.signature.imaginary else uniform(values)
        if prep is None:
            prep = self._prepare(values, threads, out)
            if not isinstance(prep, Prepared):
                return prep  # the result of the dask or the complex path
        threads = check_threads(threads)
        shapes = self._output_shapes(prep.shape)
        if out is None:
            check_call_memory(prep.shape, math.prod(prep.shape) * self._point_bytes)
            arrays = fresh_outputs(shapes, many=len(shapes) > TABLE_STORES, dtype=prep.real.dtype)
        else:
            arrays = check_out(out, shapes, self._out_structure(), prep, self.signature.structure, self._flat_out)
        self._run(prep, arrays, threads)
        return self._package(arrays, one_state=not prep.shape) if out is None else out

    def _prepare(self, values: tuple, threads: int | None, out: Any) -> Any:
        """The arguments checked and laid out; or, for dask or complex values, the result of their path."""
        if any(hasattr(v, "__dask_graph__") for v in values):
            if self.signature.imaginary or any(complex_value(v) for v in values):
                raise ValueError("arguments: complex values are not taken with dask arrays yet; call the function "
                                 "on numpy arrays (docs/compile.md, \"Complex numbers\")")
            from symcompile.function.on_dask import call_on_dask  # dask is an extra: imported only here

            return call_on_dask(self, values, threads=threads, out=out)
        if self.signature.imaginary:
            return call_complex(self, values, threads, out)
        try:
            return prepare(values, self._names, used=self._used, uniform_tried=True)
        except ComplexArgument:  # found where the arguments are converted: real calls pay nothing for it
            return call_complex(self, values, threads, out)

    def _run(self, prep: Prepared, arrays: list[np.ndarray], threads: int, mask: tuple[bool, ...] = ()) -> None:
        """The kernel of the call's pattern (complex mask, real type) over its rows and columns, shared out."""
        if not prep.size:
            return
        key = self._key(prep.pattern, mask, prep.real)
        lib = self._libraries.get(key) or self.library(prep.pattern, mask, prep.real)
        tile, min_parallel = self._sharing[key]
        Call(lib, prep.scalars, prep.arrays, prep.strides, arrays).run(
            prep.n_rows, prep.n_cols, (0, prep.n_rows, 0, prep.n_cols), threads, tile, min_parallel)

    def _point_call(self) -> OneState | None:
        """The lean path for all-float arguments (None when an output holds truth values, or may be complex)."""
        if any(self.signature.bools) or self.signature.imaginary:
            return None
        self._point = point = OneState(self)
        if point.layout is not None:
            structure, layout = self.signature.structure, point.layout
            if structure is not None:  # lambdify's containers: a flat list made in C, a nesting from its tuple
                if structure[0] == "list" and all(isinstance(p, int) for p in structure[1]):
                    layout |= AS_LIST
                else:
                    self._repack = functools.partial(pack, structure)
            self._fast_call = point_call()
            self._fast_spec = spec(point.library, len(self.args), point.shapes, layout)
            self._direct = None if self._layout else self._fast_spec
        return point

    def _single_point(self, values: tuple) -> bool:
        """For a one-state call with a float32 among its numbers: the float32 one-state kernel and what the
        expressions read, in the C call's spec (runtime/point.py); False if there is no float32 (or the
        one-state path takes no array kernel: truth values, derivatives)."""
        _, n, _, layout, shapes, single, read = self._fast_spec
        if single or not any(isinstance(v, np.float32) or type(v) is np.ndarray and v.dtype == np.float32
                             for v in values):
            return False  # no float32, or the C call has all it needs: another reason (the general path's)
        try:
            real = real_of(values, [np.asarray(v) for v in values], self._used)
        except (TypeError, ValueError):
            return False  # a value the general path names
        if real is F64 and read is not None:
            return False
        self._fast_spec = spec(self._point.library, n, list(shapes), layout,
                               self.library((0,) * n, (), F32) if real is F32 else None, self._used())
        self._direct = None if self._layout else self._fast_spec
        return True

    def _used(self) -> tuple[bool, ...]:
        """Per argument, whether the expressions read it: numpy's promotion sees those only (`real_of`)."""
        if self._uses is None:
            seen: set[sp.Basic] = set()
            stack = list(self.signature.roots)
            while stack:  # the DAG, each node once (free_symbols walks the tree: exponential on shared nodes)
                e = stack.pop()
                if e not in seen:
                    seen.add(e)
                    stack.extend(e.args)
            self._uses = tuple(a in seen for a in self.args)
        return self._uses

    @functools.cached_property
    def _point_bytes(self) -> int:
        """The outputs' bytes per point of the broadcast shape (summed once: 100 µs for 506 outputs)."""
        return sum(math.prod(s) * (1 if b else 8) for s, b in self._output_shapes(()))

    def _output_shapes(self, shape: tuple[int, ...]) -> list[tuple[tuple[int, ...], bool]]:
        """(shape, is a truth value) of every output array for arguments broadcast to `shape` (remembered
        for a few shapes: a frame loop calls with one shape); the list is shared, never changed."""
        known = self._shapes_of.get(shape)
        if known is None:
            known = self._shapes_for(shape)
            if len(self._shapes_of) < KEPT_SHAPES:
                self._shapes_of[shape] = known
        return known

    def _shapes_for(self, shape: tuple[int, ...]) -> list[tuple[tuple[int, ...], bool]]:
        sig = self.signature
        values = [(shape + s, b) for s, b in zip(sig.shapes, sig.bools)]
        k = len(sig.wrt)
        jacs = [(shape + s + (k,), False) for s in sig.shapes] if sig.wrt else []
        hessians = [(shape + s + (k, k), False) for s in sig.shapes] if sig.order == 2 else []
        return values + jacs + hessians

    def _out_structure(self) -> str:
        return self._structure_text

    @functools.cached_property
    def _structure_text(self) -> str:
        return self.signature.kind + ("+jac" if self.signature.wrt else "") + \
            ("+hess" if self.signature.order == 2 else "")

    @functools.cached_property
    def _flat_result(self) -> bool:
        """Whether the result is one flat list of arrays (lambdify's list of expressions): `_package`'s shortcut."""
        structure = self.signature.structure
        return structure is not None and structure[0] == "list" and all(isinstance(p, int) for p in structure[1])

    @functools.cached_property
    def _flat_out(self) -> bool:
        """Whether `out=` is one flat list of arrays (lambdify's list of expressions): `check_out`'s shortcut."""
        return flat_list(self.signature.structure)

    def _package(self, arrays: list[np.ndarray], one_state: bool = False) -> Any:
        """The result's structure; in a one-state call a scalar output is a numpy scalar, as numpy's 0-d results."""
        sig = self.signature
        n = len(sig.shapes)
        values = arrays[:n]
        if one_state:
            values = [scalar_if_0d(v) for v in values]
        if self._flat_result:
            packed = list  # a flat list: pack's recursion cost 48 µs for 506 outputs
        elif sig.structure is not None:
            packed = functools.partial(pack, sig.structure)
        else:
            packed = (lambda xs: tuple(xs)) if sig.kind == "list" else (lambda xs: xs[0])  # noqa: E731
        if not sig.wrt:
            return packed(values)
        # (values, jac) or, with order=2, (values, jac, hessian): each in the result's containers
        return (packed(values), *(packed(arrays[start:start + n]) for start in range(n, len(arrays), n)))

    def _flat_values(self, part: Any) -> list[np.ndarray]:
        """The output arrays of one part of a result (its values or its jacobians), in output order."""
        if self.signature.structure is not None:
            return unpack(self.signature.structure, part)
        return list(part) if self.signature.kind == "list" else [part]


def _flags(source: store.Source) -> tuple[str, ...]:
    huge = source.meta["statements"] > LOW_OPT_STATEMENTS or source.meta["unrolled"] > LOW_OPT_UNROLLED
    return ("-O1",) if huge else ()


def _loaded(lib: Library, source: store.Source) -> tuple[Library, int]:
    return lib, source.meta["statements"]


_unpickled: dict[tuple, CompiledFunction] = {}
_unpickled_lock = ProcessLock()
UNPICKLED_KEPT = 64  # functions a worker process keeps, each with its loaded libraries


def function_from_signature(signature: Signature) -> CompiledFunction:
    """The CompiledFunction of a pickled Signature, one per process: a worker's tasks share its libraries."""
    key = (signature.digest, tuple(map(str, signature.args)), signature.layout, signature.structure)
    with _unpickled_lock:
        fn = _unpickled.get(key)
        if fn is None:
            if len(_unpickled) >= UNPICKLED_KEPT:
                _unpickled.pop(next(iter(_unpickled)))
            fn = _unpickled[key] = CompiledFunction(signature)
        return fn


def compile(args: Sequence[sp.Symbol], expr: Any, wrt: Sequence[sp.Symbol] | None = None,
            order: int = 1) -> CompiledFunction | StagedFunction:
    """Compile SymPy expressions of `args` into a fast numpy callable.

    `args` and `expr` as lambdify takes them (docs/compile.md): symbols, nested
    sequences, matrix symbols, indexed bases, f(t); an expression, a Matrix, or
    nested lists/tuples of them.  The result `f(*values, threads=None, out=None)`
    broadcasts numpy arrays and scalars (an `implemented_function`'s `_imp_` is
    called on whole arrays between kernels: function/staged.py); with
    `wrt=(x, y, …)` it returns `(values, jac)`, `jac` carrying a trailing axis
    of len(wrt), and with `order=2` `(values, jac, hessian)`, the Hessian two
    (forward over forward on the DAG).  Raises `CompileError` (a ValueError) naming
    what it cannot compile.  Nothing is built until the first call.
    """
    try:
        return CompiledFunction(inspect(args, expr, wrt, order))
    except ImplementedCall:  # an implemented_function: staged around its Python calls
        calls = implemented_calls(expr)
        if wrt is not None:
            raise refuse_wrt(calls) from None
        return StagedFunction(args, expr, calls, lambda a, e: CompiledFunction(inspect(a, e)))


def _pattern_tag(pattern: tuple[int, ...]) -> str:
    """A pattern of argument levels in a file name: a digit per argument, hashed beyond 32 (a name may
    hold 255 bytes; 149 arguments overflowed it)."""
    digits = "".join(map(str, pattern)) or "none"
    return digits if len(digits) <= 32 else "h" + hashlib.sha256(digits.encode()).hexdigest()[:16]
