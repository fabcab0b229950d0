"""A compiled function's call where values are complex: parts in, complex128 out, no copies of the results.

The kernel computes complex values as pairs of reals (passes/complex_parts.py):
a complex argument is passed as its real and imaginary parts (two real
inputs), and a complex output is written as interleaved (re, im) doubles —
the memory of a complex128 array, which the call allocates and hands the kernel
as its float64 view.  Which outputs are complex the built library says (an
output of twice its values).  As numpy: complex arrays in give complex128
results; real values into expressions with `I` too, where the value is complex.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from symcompile.emit.streams import fresh_outputs
from symcompile.expressions.conventions import unpack
from symcompile.expressions.front import Signature
from symcompile.function.arguments import Prepared, check_out, prepare
from symcompile.jit.build import Library
from symcompile.memory import check_call_memory
from symcompile.runtime.calls import check_threads


class Compiled(Protocol):
    """What the complex call reads of a CompiledFunction (compiled.py, which imports this module)."""

    signature: Signature
    _names: tuple[str, ...]

    def library(self, pattern: tuple[int, ...], mask: tuple[bool, ...] = ()) -> Library: ...

    def _output_shapes(self, shape: tuple[int, ...]) -> list[tuple[tuple[int, ...], bool]]: ...

    def _out_structure(self) -> str: ...

    def _run(self, prep: Prepared, arrays: list[np.ndarray], threads: int, mask: tuple[bool, ...] = ()) -> None: ...

    def _package(self, arrays: list[np.ndarray], one_state: bool = False) -> Any: ...


def complex_value(value: Any) -> bool:
    """Whether a call's value is complex (a Python complex, a complex numpy scalar or array, a list of them)."""
    if type(value) is complex:
        return True
    dtype = getattr(value, "dtype", None)
    if dtype is not None:
        return getattr(dtype, "kind", "") == "c"
    if isinstance(value, (list, tuple)):
        try:
            return np.asarray(value).dtype.kind == "c"
        except (TypeError, ValueError):
            return False  # prepare() names what is wrong with it
    return False


def _parts(values: tuple, names: tuple[str, ...]) -> tuple[list, list[str], tuple[bool, ...]]:
    parts, part_names, mask = [], [], []
    for value, name in zip(values, names):
        if complex_value(value):
            a = np.asarray(value)
            if a.dtype != np.complex128:
                a = a.astype(np.complex128)  # complex64 (or clongdouble) computed in complex128, as float32 in float64
            parts += [a.real, a.imag]
            part_names += [f"{name} (real part)", f"{name} (imaginary part)"]
            mask.append(True)
        else:
            parts.append(value)
            part_names.append(name)
            mask.append(False)
    return parts, part_names, tuple(mask) if any(mask) else ()


def complex_outputs(fn: Compiled, lib: Library) -> list[bool]:
    """Per output, whether the library writes it as (re, im) pairs: twice the values of its shape."""
    counts = [o[2] for o in lib.info["outputs"]]
    return [count == 2 * math.prod(shape) for count, shape in zip(counts, fn.signature.shapes)]


def _as_parts(out: Any) -> Any:
    """`out=` with each complex128 array as its float64 (…, 2) view (what the kernel writes)."""
    if isinstance(out, (list, tuple)):
        return type(out)(_as_parts(o) for o in out)
    if isinstance(out, np.ndarray) and out.dtype == np.complex128 and out.flags.c_contiguous:
        return _float_view(out)
    return out


def _float_view(a: np.ndarray) -> np.ndarray:
    """A C-contiguous complex128 array's memory as float64 (…, 2): its parts interleaved (a 0-d one too)."""
    return a.reshape(-1).view(np.float64).reshape(a.shape + (2,))


def _flat(fn: Compiled, out: Any) -> list:
    """`out=`'s arrays in output order, as far as its structure is right (check_out names what is wrong)."""
    sig = fn.signature
    if sig.structure is not None:
        try:
            return unpack(sig.structure, out)
        except ValueError:
            return []
    if sig.kind == "list":
        return list(out) if isinstance(out, (list, tuple)) else []
    return [out]


def call_complex(fn: Compiled, values: tuple, threads: int | None, out: Any) -> Any:
    """`fn(*values)` with complex values (module docstring)."""
    if fn.signature.wrt:
        raise ValueError("arguments: complex values have no derivatives here (the function was compiled with "
                         "wrt=); call it with real values, or compile it without wrt=")
    parts, names, mask = _parts(values, fn._names)
    prep = prepare(parts, names, promote=False)  # complex values are computed in complex128 (float64 parts)
    threads = check_threads(threads)
    lib = fn.library(prep.pattern, mask)  # built first: it says which outputs are complex
    flags = complex_outputs(fn, lib)
    shapes = fn._output_shapes(prep.shape)
    kernel_shapes = [(s + (2,), False) if c else (s, b) for (s, b), c in zip(shapes, flags)]
    if out is None:
        check_call_memory(prep.shape, sum(math.prod(s) * (1 if b else 8) for s, b in kernel_shapes))
        results = [np.empty(s, np.complex128) if c else None for (s, _), c in zip(shapes, flags)]
        plain = fresh_outputs([ks for ks, c in zip(kernel_shapes, flags) if not c], many=False)
        it = iter(plain)
        buffers = [_float_view(r) if c else next(it) for r, c in zip(results, flags)]
        results = [r if c else b for r, b, c in zip(results, buffers, flags)]
    else:
        given = _flat(fn, out)
        for n, (a, (shape, _), c) in enumerate(zip(given, shapes, flags)):
            if c and not (isinstance(a, np.ndarray) and a.dtype == np.complex128 and a.shape == shape
                          and a.flags.c_contiguous and a.flags.writeable):
                raise ValueError(f"out: array {n} must be a writable C-contiguous complex128 array of shape {shape} "
                                 "(that output is complex)")
        buffers = check_out(_as_parts(out), kernel_shapes, fn._out_structure(), prep, fn.signature.structure)
    fn._run(prep, buffers, threads, mask)
    return out if out is not None else fn._package(results, one_state=not prep.shape)
