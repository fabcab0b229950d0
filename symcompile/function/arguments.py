"""A compiled function's call arguments: checked, broadcast, and laid out for the loop.

numpy's broadcast shape S becomes the loop's rows × columns: the last axis is
the columns (elements, SIMD), every other axis flattened into rows.  Each
argument then varies at one of three levels, which pick the kernel variant:
a scalar (one value: read once per call, and whatever depends only on scalars
computed once), one value per row (constant along the last axis: computed per
row), or one per element.  An argument is passed without a copy where its
layout allows (a full C-contiguous array, or a last-axis vector broadcast over
the rows with row stride 0); any other broadcast is made contiguous first.

The kernel's real type follows numpy's promotion (NEP 50, numpy 2's) of the
arguments the expressions use (`real_of`): float32 arrays, numpy float32
scalars and 0-d arrays, with Python numbers ("weak": rounded to float32),
float16 arrays and numpy scalars of a kind numpy promotes to float32 (np.int16,
np.uint8, np.bool_), give a float32 kernel; anything numpy promotes to float64
(a float64 array, numpy scalar or 0-d array, np.int64) gives float64, and so
do integer and bool arrays, which compile() computes in float64 (numpy would
compute x + 1 in their integers), and Python numbers alone.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from symcompile.emit.reals import F32, F64, Real
from symcompile.expressions.conventions import unpack
from symcompile.runtime import call_arrays

_REAL_KINDS = "biuf"
MAX_DIMENSIONS = 32  # numpy's broadcasting (np.broadcast_shapes) takes at most 32 arguments' dimensions


@dataclasses.dataclass
class Prepared:
    shape: tuple[int, ...]  # the broadcast shape
    pattern: tuple[int, ...]  # each argument's level: 0 scalar, 1 per row, 2 per element
    scalars: np.ndarray  # the level-0 values, in argument order
    arrays: list[np.ndarray]  # the level-1 and level-2 data, in argument order
    strides: list[int]  # their row strides (elements)
    n_rows: int
    n_cols: int
    users: list[np.ndarray]  # the caller's own arrays (for the out= overlap check)
    real: Real = F64  # the kernel's real type, by numpy's promotion of the arguments (`real_of`)

    @property
    def size(self) -> int:
        return self.n_rows * self.n_cols if all(self.shape) or not self.shape else 0


class ComplexArgument(ValueError):
    """A complex value met while converting real arguments: the call takes the complex path
    (function/complex_call.py) instead."""


def _as_real(value: Any, name: str) -> np.ndarray:
    if isinstance(value, (str, bytes)) or value is None:
        raise ValueError(f"{name}: must be a real number or an array of them, got {type(value).__name__}")
    if isinstance(value, np.ma.MaskedArray):
        raise ValueError(f"{name}: a masked array's mask would be ignored; pass value.filled(np.nan) (or its .data)")
    if type(value) is int and not -(1 << 63) <= value < 1 << 63:  # numpy would hold it as an object
        try:
            value = float(value)  # correctly rounded, as numpy's int64 → float64 is within its range
        except OverflowError:
            raise ValueError(f"{name}: the integer {str(value)[:30]}… lies beyond float64's range (±1.8e308)") \
                from None
    try:
        a = np.asarray(value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: must be a real number or an array of them ({err})") from None
    if a.ndim > MAX_DIMENSIONS:
        raise ValueError(f"{name}: has {a.ndim} dimensions; at most {MAX_DIMENSIONS} are supported (numpy's "
                         "broadcasting limit for the kernels' arguments)")
    if a.dtype.kind == "c":
        raise ComplexArgument(f"{name}: a complex value where real parts were expected (got {a.dtype})")
    if a.dtype.kind not in _REAL_KINDS:
        if not isinstance(value, np.ndarray) and a.ndim == 0:  # 10**400, Fraction, Decimal, a sympy number
            raise ValueError(f"{name}: must be a real number (float, int within float64's range, numpy) or an "
                             f"array of them, got {type(value).__name__} {str(value)[:40]}")
        raise ValueError(f"{name}: must be real numbers, got an array of dtype {a.dtype}")
    return a


def uniform(values: Sequence[Any]) -> Prepared | None:
    """The common batch: float64 C-contiguous arrays of one shape and plain floats, nothing to broadcast
    or copy (the general path's conversions and numpy's broadcast_shapes cost ~20 µs a call)."""
    shape, pattern, arrays, scalars = None, [], [], []
    for v in values:
        if type(v) is np.ndarray:
            if shape is None:
                shape = v.shape
            if v.shape != shape or v.dtype != np.float64 or not v.flags.c_contiguous:
                return None
            pattern.append(2)
            arrays.append(v)
        elif type(v) is float or type(v) is np.float64:
            pattern.append(0)
            scalars.append(v)
        else:
            return None
    # one element (or none) is a scalar, a last axis of one a value per row: the general path's
    # levels (the per-row code, not the vector code, computes those, and the bits must not depend
    # on which path the arguments took)
    if not shape or shape[-1] < 2 or arrays[0].size < 2:
        return None
    n_cols = shape[-1]
    return Prepared(shape, tuple(pattern), np.array(scalars, dtype=np.float64), [a.reshape(-1) for a in arrays],
                    [n_cols] * len(arrays), arrays[0].size // n_cols, n_cols, arrays)


_WEAK = (float, int, bool)  # Python numbers: numpy's "weak" scalars, which take an array's float32 (NEP 50)


_FLOAT64 = np.dtype(np.float64)


def real_of(values: Sequence[Any], arrays: Sequence[np.ndarray], used: Callable[[], Sequence[bool]] | None = None) \
        -> Real:
    """The kernel's real type for these arguments (`values` as given, `arrays` as numpy holds them): float32
    where numpy's promotion of those the expressions use (`used()`, asked only when a float32 is there) is
    float32 — Python numbers weak, an integer or bool array as float64 — else float64 (module docstring)."""
    if not any(a.dtype == np.float32 for a in arrays):  # a promotion to float32 needs a float32 (fast path)
        return F64
    mask = used() if used is not None else (True,) * len(arrays)
    typed = [v if type(v) in _WEAK else _FLOAT64 if a.ndim and a.dtype.kind in "biu" else a.dtype
             for v, a, u in zip(values, arrays, mask) if u]
    return F32 if typed and np.result_type(*typed) == np.float32 else F64


def prepare(values: Sequence[Any], names: Sequence[str], promote: bool = True,
            used: Callable[[], Sequence[bool]] | None = None, uniform_tried: bool = False) -> Prepared:
    """Check every argument (naming the bad one) and lay them out for the kernel; `promote`: the kernel's
    real type by numpy's promotion of the arguments `used()` says the expressions use (`real_of`), else
    float64 (the complex call's parts); `uniform_tried`: the caller found `uniform` did not take them."""
    if all(type(v) is float for v in values):  # the one-state call: nothing to inspect
        return Prepared((), (0,) * len(values), np.array(values, dtype=np.float64), [], [], 1, 1, [])
    same = uniform(values) if values and not uniform_tried else None
    if same is not None:
        return same
    converted = [_as_real(v, n) for v, n in zip(values, names)]
    real = real_of(values, converted, used) if promote else F64
    dtype = real.dtype
    try:
        shape = np.broadcast_shapes(*(a.shape for a in converted))
    except ValueError:
        listed = ", ".join(f"{n} {a.shape}" for n, a in zip(names, converted))
        raise ValueError(f"arguments: shapes do not broadcast: {listed}") from None
    n_cols = shape[-1] if shape else 1
    n_rows = math.prod(shape[:-1]) if shape else 1
    pattern, scalars, arrays, strides = [], [], [], []
    for a in converted:
        if a.size == 1:
            pattern.append(0)
            scalars.append(float(a.reshape(-1)[0]))
            continue
        padded = (1,) * (len(shape) - a.ndim) + a.shape
        a = a.reshape(padded)
        if padded[-1] == 1:  # constant along the last axis: one value per row
            if padded[:-1] != shape[:-1] or a.dtype != dtype or not a.flags.c_contiguous:
                a = np.ascontiguousarray(np.broadcast_to(a, shape[:-1] + (1,)), dtype=dtype)
            pattern.append(1)
            arrays.append(a.reshape(-1))
            strides.append(1)
        elif all(d == 1 for d in padded[:-1]):  # one row, broadcast over all rows
            pattern.append(2)
            arrays.append(np.ascontiguousarray(a.reshape(-1), dtype=dtype))
            strides.append(0)
        else:
            if padded != shape or a.dtype != dtype or not a.flags.c_contiguous:
                a = np.ascontiguousarray(np.broadcast_to(a, shape), dtype=dtype)
            pattern.append(2)
            arrays.append(a.reshape(-1))
            strides.append(n_cols)
    return Prepared(tuple(shape), tuple(pattern), np.array(scalars, dtype=np.float64), arrays, strides,
                    n_rows, n_cols, [a for a in converted if a.size > 1], real)


def _check_overlaps(outputs: list[np.ndarray], users: list[np.ndarray]) -> None:
    """No two outputs, and no output and argument, may share memory: sorted extents, O(n log n), in C.

    (np.may_share_memory pair by pair was quadratic: 506 outputs cost ~0.1 s a call;
    sorted in Python, numpy's byte_bounds still cost ~5 µs an array.)  The extents are
    the bytes an array may touch, as np.may_share_memory's: exact for the C-contiguous
    outputs, an argument's may cover bytes it skips (a strided view).
    """
    clash = call_arrays.module().overlaps(tuple(outputs), tuple(users))
    if clash is None:
        return
    m, n = clash
    if n < 0:
        raise ValueError(f"out: array {m} shares memory with an argument; pass a separate output array")
    raise ValueError(f"out: arrays {m} and {n} share memory; each output needs its own array")


def flat_list(nesting: object) -> bool:
    """Whether a result's containers (`expressions/conventions.py`) are one flat list of arrays."""
    return nesting is not None and all(isinstance(p, int) for p in nesting[1]) and nesting[0] != "dict"


def check_out(out: Any, shapes: list[tuple[tuple[int, ...], bool]], structure: str,
              prep: Prepared, nesting: object = None, flat: bool | None = None) -> list[np.ndarray]:
    """`out=` as the list of arrays the kernel writes, each checked (shape, dtype, layout, overlap);
    `nesting` is the result's containers where they nest (`expressions/conventions.py`), `flat` whether
    they are one flat list (`flat_list(nesting)`, which a caller may have worked out once)."""
    kind, *derivatives = structure.split("+")
    parts = 1 + len(derivatives)  # values, jacobians, Hessians
    n_values = len(shapes) // parts
    plain = flat_list(nesting) if flat is None else flat

    def arrays_of(part: Any, count: int, where: str) -> list[Any]:
        if nesting is not None and not plain:  # (a flat list is list(part): 506 outputs cost 181 µs unpacked)
            return unpack(nesting, part, where)
        if kind == "list":
            if not isinstance(part, (tuple, list)) or len(part) != count:
                raise ValueError(f"{where}: must be a tuple of {count} arrays, one per expression")
            return list(part)
        return [part]

    if derivatives:
        what = "a pair (values, jac)" if parts == 2 else "a triple (values, jac, hessian)"
        if not isinstance(out, (tuple, list)) or len(out) != parts:
            raise ValueError(f"out: with wrt= it must be {what} of what the call returns")
        arrays = [a for k in range(parts) for a in arrays_of(out[k], n_values, f"out[{k}]")]
    else:
        arrays = arrays_of(out, n_values, "out")
    # shape, dtype and layout of every array in C (~2 µs an array in Python); the message here
    number = call_arrays.FLOAT32 if prep.real is F32 else call_arrays.FLOAT64
    n = call_arrays.module().first_unfit(tuple(arrays), tuple(s for s, _ in shapes),
                                         tuple(call_arrays.BOOL if b else number for _, b in shapes))
    if n >= 0:
        a, (shape, is_bool) = arrays[n], shapes[n]
        dtype = np.dtype(bool) if is_bool else prep.real.dtype
        rule = "" if is_bool or not isinstance(a, np.ndarray) or a.dtype == dtype else (
            f"; the results are {dtype} by numpy's promotion of the arguments (float32 ones give float32: "
            "docs/compile.md, \"dtypes\")")
        raise ValueError(f"out: array {n} must be a writable C-contiguous {dtype} array of shape {shape}, "
                         f"{call_arrays.unfit(a, shape, dtype)}{rule}")
    _check_overlaps(arrays, prep.users)
    return arrays


def flatten(layout: tuple, values: Sequence[Any], n_inputs: int) -> list[Any]:
    """The call's values (lambdify's conventions: nested sequences, matrices, indexed bases) as one value per
    kernel input, by the signature's layout (`expressions/conventions.py`)."""
    if len(values) != len(layout):
        raise ValueError(f"arguments: takes {len(layout)} values, got {len(values)}")
    flat: list[Any] = [None] * n_inputs
    for n, (entry, value) in enumerate(zip(layout, values)):
        _fill(entry, value, f"argument {n}", flat)
    return flat


def _fill(entry: tuple, value: Any, where: str, flat: list[Any]) -> None:
    kind = entry[0]
    if kind == "s":
        flat[entry[1]] = value
    elif kind == "n":
        parts = entry[1]
        if isinstance(value, (list, tuple)):
            items = value
        elif isinstance(value, np.ndarray) and value.ndim >= 1:
            items = list(value)  # unpacked along the first axis, as Python unpacks it (lambdify's rule)
        else:
            raise ValueError(f"{where}: must be a sequence of {len(parts)} values (args nests it so), got "
                             f"{type(value).__name__}")
        if len(items) != len(parts):
            raise ValueError(f"{where}: must hold {len(parts)} values (args nests it so), got {len(items)}")
        for k, (part, item) in enumerate(zip(parts, items)):
            _fill(part, item, f"{where}[{k}]", flat)
    elif kind == "m":
        (m, n), inputs, name = entry[1], entry[2], entry[3]
        a = _as_real(value, f"{where} ({name})")
        if a.ndim >= 2 and a.shape[-2:] == (m, n):
            for k, index in enumerate(inputs):
                flat[index] = a[..., k // n, k % n]
        elif a.ndim == 1 and a.shape[0] == m * n:  # lambdify's flat sequence of the entries
            for k, index in enumerate(inputs):
                flat[index] = a[k]
        else:
            raise ValueError(f"{where} ({name}): must be an array whose trailing shape is ({m}, {n}) (leading axes "
                             f"a batch), or {m * n} values in a row; got shape {a.shape}")
    else:  # "i": an indexed base
        rank, pairs, shape, name = entry[1], entry[2], entry[3], entry[4]
        a = _as_real(value, f"{where} ({name})")
        if a.ndim < rank or shape is not None and a.shape[a.ndim - rank:] != shape:
            wanted = f"trailing shape {shape}" if shape is not None else f"at least {rank} dimensions"
            raise ValueError(f"{where} ({name}): must be an array of {wanted} (the indexed axes; leading axes a "
                             f"batch), got shape {a.shape}")
        axes = a.shape[a.ndim - rank:]
        for index, k in pairs:
            if any(not -d <= i < d for i, d in zip(index, axes)):
                raise ValueError(f"{where} ({name}): the expressions read {name}{list(index)}, beyond its indexed "
                                 f"shape {axes}")
            flat[k] = a[(Ellipsis, *index)]
