"""The kernel as data: an ordered list of named sympy assignments.

Every pipeline stage speaks this one type.  The front end appends assignments
through a `Builder`, naming intermediates instead of composing one monolithic
tree (sympy is slow on deep compositions, and named stages keep the generated
C readable); the passes rewrite the list; the emitter prints it.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterator

import sympy as sp
from sympy.logic.boolalg import Boolean, BooleanAtom


@dataclasses.dataclass(frozen=True)
class Assignment:
    """`lhs = rhs`; `is_bool` marks a C `int` truth value rather than a double."""

    lhs: sp.Symbol
    rhs: sp.Basic
    is_bool: bool = False
    stage: str = "pixel"  # loop level it is computed at: "image", "row" or "pixel"
    # a truth value that every use of this value is selected by: where it is false for a
    # whole block of pixels, the emitted code may skip the computation altogether
    guard: sp.Symbol | None = None


@dataclasses.dataclass
class Kernel:
    """A whole-image kernel: parameters, pixel inputs, assignments, outputs.

    `params` are scene numbers read once per call (in this order from the
    parameter vector); `flags` are those params that the C code treats as
    booleans.  `inputs` are the pixel column `i` and row `j`, plus the image
    width `W` and height `H` as doubles.  `outputs` map output names
    (radiance_r/g/b, pcode, rcode) to the symbols that hold them.
    """

    name: str
    params: list[sp.Symbol]
    flags: set[sp.Symbol]
    inputs: dict[str, sp.Symbol]
    assignments: list[Assignment]
    outputs: dict[str, sp.Symbol]

    @property
    def bool_symbols(self) -> set[sp.Symbol]:
        return set(self.flags) | {a.lhs for a in self.assignments if a.is_bool}


class Builder:
    """Appends named assignments; returns the symbol to use downstream."""

    def __init__(self) -> None:
        self.assignments: list[Assignment] = []
        self._names: set[str] = set()
        self._guard: sp.Symbol | None = None

    @contextlib.contextmanager
    def guard(self, cond: sp.Basic) -> Iterator[None]:
        """Assignments made inside are only used where `cond` (a named truth value) holds."""
        if not isinstance(cond, sp.Symbol):
            raise ValueError("a guard must be a named truth value")
        outer, self._guard = self._guard, cond
        try:
            yield
        finally:
            self._guard = outer

    def _symbol(self, name: str) -> sp.Symbol:
        if name in self._names:
            raise ValueError(f"intermediate {name!r} assigned twice")
        self._names.add(name)
        return sp.Symbol(name)

    def let(self, name: str, expr: sp.Basic) -> sp.Basic:
        """Name a real-valued intermediate (atoms are passed through unnamed)."""
        expr = sp.sympify(expr)
        if expr.is_Atom:
            return expr
        sym = self._symbol(name)
        self.assignments.append(Assignment(sym, expr, is_bool=False, guard=self._guard))
        return sym

    def let_bool(self, name: str, cond: Boolean) -> Boolean:
        """Name a truth value (constant truths and bare symbols pass through)."""
        if isinstance(cond, (BooleanAtom, sp.Symbol)):
            return cond
        sym = self._symbol(name)
        self.assignments.append(Assignment(sym, cond, is_bool=True, guard=self._guard))
        return sym

    def let_vec(self, name: str, vec: tuple[sp.Basic, ...], axes: str = "xyz") -> tuple[sp.Basic, ...]:
        return tuple(self.let(f"{name}_{axis}", c) for axis, c in zip(axes, vec))
