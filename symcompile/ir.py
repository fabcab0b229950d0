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
    level: int = 2  # loop level it is computed at: an index into LEVELS
    # a truth value that every use of this value is selected by: where it is false for a
    # whole block of pixels, the emitted code may skip the computation altogether
    guard: sp.Symbol | None = None


# The loop nest every kernel runs in: once per call, once per row, once per element
# (a pixel of an image; a point of a compiled function's broadcast arguments).
LEVELS = ("call", "row", "element")
# The loop's own values a kernel may use, and the level each varies at.
LOOP_VALUES = {"n_rows": 0, "n_cols": 0, "row": 1, "col": 2}
DTYPES = ("f64", "u8")


@dataclasses.dataclass(frozen=True)
class Output:
    """One output array: `values` of each element, stored interleaved.

    A pixel's radiance is one Output of three values (r, g, b); a matrix
    expression's entries are one Output of m·n values.  `u8` stores the
    (small, whole, non-negative) values truncated to bytes: chamber codes, truth
    values.  An `optional` output's pointer may be NULL: nothing is stored then.
    """

    name: str
    values: tuple[sp.Basic, ...]
    dtype: str = "f64"
    optional: bool = False

    def __post_init__(self) -> None:
        if self.dtype not in DTYPES:
            raise ValueError(f"dtype: must be one of {DTYPES}, got {self.dtype!r}")


@dataclasses.dataclass
class Kernel:
    """A loop kernel: inputs by level, named assignments, output arrays.

    `params` are numbers read once per call (in this order from the scalar
    vector); `flags` are those params that the C code treats as booleans.
    `arrays` are inputs read from arrays, each with the level it varies at
    (1: one value per row, 2: one per element).  `loop` names the symbols that
    stand for the loop's own values (`LOOP_VALUES`: the element's row and
    column index and the extents, as doubles).
    """

    name: str
    params: list[sp.Symbol]
    flags: set[sp.Symbol]
    loop: dict[str, sp.Symbol]
    assignments: list[Assignment]
    outputs: list[Output]
    arrays: list[tuple[sp.Symbol, int]] = dataclasses.field(default_factory=list)

    def __post_init__(self) -> None:
        unknown = set(self.loop) - set(LOOP_VALUES)
        if unknown:
            raise ValueError(f"loop: unknown loop values {sorted(unknown)}")
        if any(level not in (1, 2) for _, level in self.arrays):
            raise ValueError("arrays: an array input varies per row (1) or per element (2)")

    @property
    def bool_symbols(self) -> set[sp.Symbol]:
        return set(self.flags) | {a.lhs for a in self.assignments if a.is_bool}

    def input_levels(self) -> dict[sp.Symbol, int]:
        """The level every input symbol varies at (params: 0)."""
        levels = {p: 0 for p in self.params}
        levels.update({sym: LOOP_VALUES[name] for name, sym in self.loop.items()})
        levels.update(dict(self.arrays))
        return levels

    def output_values(self) -> list[sp.Basic]:
        return [v for out in self.outputs for v in out.values]

    def output(self, name: str) -> Output:
        for out in self.outputs:
            if out.name == name:
                return out
        raise KeyError(name)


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
