"""The real or imaginary part of a complex ufunc loop's result, as a real-valued IR function.

Complex values are computed as pairs of reals (passes/complex_parts.py): the
arithmetic in vector lanes, a transcendental through the very ufunc loop numpy
or scipy.special runs for complex arguments (`mathfunctions.COMPLEX`), once per
part.  `complex_call(("numpy", "exp", "D->D", 0), 0)(a, b)` is Re exp(a + bi)
as numpy computes it; its arguments are the loop's inputs in order, a complex
one (`D`) as its two parts, a real one (`d`) as itself.  The printers emit it as
a helper that packs the lanes, calls the loop and unpacks the part
(emit/printer.py, emit/vector.py).
"""

from __future__ import annotations

import functools

import sympy as sp

PARTS = ("re", "im")
Loop = tuple[str, str, str, int]  # (module, ufunc, loop types "dD->D", output)


class ComplexCallBase(sp.Function):
    """One part of one output of a complex ufunc loop, of its inputs' parts (module docstring).

    Named `…Base`: sympy's printers skip a Function subclass's own `_print_` method unless its class name
    ends so (or is the leaf's), and every loop's part is a class of its own (`complex_call`)."""

    loop: Loop = ("", "", "", 0)
    part: int = 0

    @classmethod
    def eval(cls, *args):
        return None  # never evaluated: it is the loop's value, not SymPy's


ComplexCall = ComplexCallBase


def arity(loop: Loop) -> int:
    """The number of real arguments: two per complex input, one per real one."""
    return sum(2 if t == "D" else 1 for t in loop[2].split("->")[0])


def call_name(loop: Loop, part: int) -> str:
    """`cx_<np|sp>_<ufunc>_<output>_<re|im>`: the name of `complex_call(loop, part)`, without making the class
    (the printers name 88 helpers when they are imported: making their classes took ~22 ms)."""
    if part not in (0, 1):
        raise ValueError(f"part: must be 0 (real) or 1 (imaginary), got {part!r}")
    module, ufunc, _, output = loop
    return f"cx_{'np' if module == 'numpy' else 'sp'}_{ufunc.lstrip('_')}_{output}_{PARTS[part]}"


@functools.cache
def complex_call(loop: Loop, part: int) -> type[ComplexCallBase]:
    """The IR function for part `part` (0 real, 1 imaginary) of `loop`'s output `loop[3]`."""
    return type(call_name(loop, part), (ComplexCallBase,), {"loop": loop, "part": part, "nargs": arity(loop)})
