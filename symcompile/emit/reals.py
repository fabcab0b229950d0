"""The kernel's real type: float64 (`F64`, C's double) or float32 (`F32`, C's float).

One kernel computes in one real type: its arrays, per-call and per-row values,
element vectors (`vd`, of `Real.lanes_per_avx` lanes in one AVX register: twice
as many floats as doubles) and outputs.  The hand-written C of emit/csrc/ is
written once, with placeholders `@name@` for what differs between the two
(`Real.typed` fills them in: for F64 the text is the C that is pasted into
every double kernel, byte for byte); the printers print literals and libm's
names through `Real.literal` and `Real.libm`.

The float32 kernel rounds every number of the expressions to float32 as numpy
does when it evaluates them on float32 arrays (`np.float32(c)`: a Python float
is a "weak" scalar, NEP 50), calls libm's float functions (`sinf`, …) and
libmvec's float forms (`_ZGVdN8v_sinf`), and computes every operation in
float32; scipy.special's functions are computed by their double loops and
rounded, which is what scipy's own float32 loops do.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np


@dataclasses.dataclass(frozen=True)
class Real:
    name: str  # "f64" / "f32": in kernels' names, keys and symc_info
    c: str  # the C type
    numpy: str  # the numpy dtype's name
    suffix: str  # libm's names and C's literals: sin / sinf, 1.0 / 1.0f
    placeholders: tuple[tuple[str, str], ...]  # `@name@` → text in the C of emit/csrc/

    @property
    def dtype(self) -> np.dtype:
        return np.dtype(self.numpy)

    def typed(self, text: str) -> str:
        """The C of emit/csrc/ for this real type: every `@name@` filled in (an unknown one is an error)."""
        table = dict(self.placeholders)

        def fill(m: re.Match) -> str:
            return table[m.group(1)]

        return _PLACEHOLDER.sub(fill, text)

    def libm(self, name: str) -> str:
        """libm's function of this type (`sin` / `sinf`)."""
        return name + self.suffix

    def literal(self, value: float) -> str:
        """A C literal of exactly `value` rounded to this type, as numpy rounds a Python float into an array
        of it (np.float32(value)); ±HUGE_VAL(F) beyond the range, NAN for NaN."""
        if math.isnan(value):
            return "NAN"
        if self is F64:
            if math.isinf(value):
                return "HUGE_VAL" if value > 0 else "(-HUGE_VAL)"
            return repr(value)
        with np.errstate(over="ignore"):  # beyond float32's range: inf, as numpy's cast
            rounded = float(np.float32(value)) if math.isfinite(value) else value
        if math.isinf(rounded):
            return "HUGE_VALF" if rounded > 0 else "(-HUGE_VALF)"
        # numpy's shortest text of the float32 (Dragon4): C's strtof reads it back as that very float
        text = np.format_float_positional(np.float32(rounded), unique=True, trim="0") \
            if 1e-5 <= abs(rounded) < 1e16 or rounded == 0 else \
            np.format_float_scientific(np.float32(rounded), unique=True, trim="0")
        return f"{text}f"


_PLACEHOLDER = re.compile(r"@([a-z0-9_]+)@")

F64 = Real("f64", "double", "float64", "", (
    ("real", "double"), ("f", ""), ("mask", "int64_t"), ("reg", "symc_v4df"), ("half", "vd4"),
    ("avx", "4"), ("avx2", "8"), ("p", "pd"), ("m512", "__m512d"), ("bits", "64"),
    ("lo", "0, 1, 2, 3"), ("hi", "4, 5, 6, 7"), ("join", "0, 1, 2, 3, 4, 5, 6, 7"),
    ("sign", "(-0x7fffffffffffffffLL - 1)"), ("huge", "HUGE_VAL")))
F32 = Real("f32", "float", "float32", "f", (
    ("real", "float"), ("f", "f"), ("mask", "int32_t"), ("reg", "symc_v8sf"), ("half", "vf8"),
    ("avx", "8"), ("avx2", "16"), ("p", "ps"), ("m512", "__m512"), ("bits", "32"),
    ("lo", "0, 1, 2, 3, 4, 5, 6, 7"), ("hi", "8, 9, 10, 11, 12, 13, 14, 15"),
    ("join", "0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15"),
    ("sign", "(-0x7fffffff - 1)"), ("huge", "HUGE_VALF")))
REALS = {r.name: r for r in (F64, F32)}
