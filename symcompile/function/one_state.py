"""The one-state call: one point of every argument in, in C where it can be (an ODE integrator's call).

What it skips is what a general call spends its microseconds on: numpy
conversion and broadcasting of every argument, a buffer and a pointer per
output, thread hand-off (one element is never shared out).  The C call
(`runtime/point.py`) takes Python and numpy numbers and packages the results;
`OneState` is the Python fallback for what it does not package (derivatives).
"""

from __future__ import annotations

import itertools
import math
import struct
from typing import Any, Protocol

import numpy as np

from symcompile.expressions.front import Signature
from symcompile.jit.build import Library
from symcompile.runtime.calls import check_status
from symcompile.runtime.point import ARRAYS, ONE_ARRAY, SCALARS


class Compiled(Protocol):
    """What the one-state call reads of a CompiledFunction (compiled.py, which imports this module)."""

    args: tuple
    signature: Signature

    def library(self, pattern: tuple[int, ...]) -> Library: ...

    def _output_shapes(self, shape: tuple[int, ...]) -> list[tuple[tuple[int, ...], bool]]: ...

    def _package(self, arrays: list[np.ndarray], one_state: bool = False) -> Any: ...


def one_number(value: Any) -> bool:
    """A value the one-state C call may take (runtime/csrc/point_call.h decides, and refuses complex ones)."""
    return isinstance(value, (float, int, np.generic)) or (type(value) is np.ndarray and value.ndim == 0)


def scalar_if_0d(a: np.ndarray) -> Any:
    """A 0-d result as a numpy scalar (np.float64, np.bool_), as numpy's functions return; others as they are."""
    return a[()] if a.ndim == 0 else a


class OneState:
    """One state, Python floats in: packed by struct, all outputs in one buffer, `symc_point`."""

    def __init__(self, fn: Compiled):
        n = len(fn.args)
        self.library = lib = fn.library((0,) * n)
        self.ffi, self.entry = lib.ffi, lib.lib.symc_point
        self.pack = struct.Struct(f"{n}d").pack
        shapes = [s for s, _ in fn._output_shapes(())]
        sizes = [math.prod(s) for s in shapes]
        self.whole = shapes[0] if len(shapes) == 1 else (sum(sizes),)
        offsets = itertools.accumulate(sizes, initial=0)
        self.parts = None if len(shapes) == 1 else [
            (slice(off, off + size), shape) for off, size, shape in zip(offsets, sizes, shapes)]
        # a list of scalar expressions: numpy scalars, as numpy's own functions return for 0-d results
        # (506 0-d views cost ~350 µs, iterating the buffer ~30 µs)
        self.scalars_only = self.parts is not None and all(shape == () for shape in shapes)
        one_array = fn.signature.kind != "list" and not fn.signature.wrt
        plain_list = fn.signature.kind == "list" and not fn.signature.wrt
        # None: the one buffer is the result; a plain list is a tuple (no per-call closures)
        self.package = None if one_array else tuple if plain_list and fn.signature.structure is None else fn._package
        # the same results from runtime/point.py's C call (None: derivatives, which it does not package)
        self.shapes = shapes
        self.layout = ONE_ARRAY if one_array else (SCALARS if self.scalars_only else ARRAYS) if plain_list else None

    def __call__(self, values: tuple[float, ...]) -> Any:
        buf = np.empty(self.whole)
        status = self.entry(self.pack(*values), self.ffi.from_buffer("double[]", buf))
        if status:
            check_status(status, self.library.info)
        if self.parts is None:
            value = scalar_if_0d(buf)
            return value if self.package is None else self.package([value])
        if self.scalars_only:
            return self.package(list(buf))
        parts = [buf[part].reshape(shape) for part, shape in self.parts]
        return self.package([scalar_if_0d(p) for p in parts])
