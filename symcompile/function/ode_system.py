"""The symbolic side of `ode_function`: check M·ẏ = F, name its inputs, and split off M's unit rows.

KanesMethod's `mass_matrix_full` is [[I, 0], [0, M_u]]: half its rows are the
kinematic equations q̇ = u, constant rows with one nonzero entry.  A row of M
that is constant with exactly one nonzero (finite) entry c at column j gives
ẏ_j = F_i / c directly, without the LU; the other rows form A·x = b over the
other columns, b carrying the unit rows' terms over (b_r = F_r − Σ M_rj ẏ_j).
This is exact algebra, correct for any M (a non-constant M has no unit rows
and A is all of M), and halves the size the C factorises for a mechanical
system.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import sympy as sp
from sympy.core.function import AppliedUndef

from symcompile.expressions.errors import CompileError


@dataclasses.dataclass(frozen=True)
class System:
    """M·ẏ = F checked and reduced: the kernel's inputs and outputs, and which state is which."""

    states: tuple  # as given (q(t), u(t) or Symbols), in y's order
    constants: tuple  # as given, in the call's order
    time: sp.Symbol | None
    has_time: bool  # the time is a kernel input (M or F depend on it explicitly)
    args: tuple[sp.Symbol, ...]  # the kernel's inputs: [t] + states + constants, as Symbols
    state_symbols: tuple[sp.Symbol, ...]  # the Symbols standing for the states in `args`
    known_rows: tuple[int, ...]  # M's unit rows ...
    known: tuple[int, ...]  # ... and the state whose derivative each gives (G[i] = F[row] / M[row, state])
    rest_rows: tuple[int, ...]  # the rows of A, b
    rest: tuple[int, ...]  # the state of each of A's columns
    outputs: tuple[sp.Matrix, ...]  # [G], A, b: those that are not empty, in that order


def check_system(M: Any, F: Any, states: Any, constants: Any, time: Any = None) -> System:
    """The system of `ode_function`'s arguments, or a CompileError naming the parameter and the rule."""
    states = _entries(states, "states")
    constants = _entries(constants, "constants", empty_ok=True)
    if not states:
        raise CompileError("states: must name at least one state")
    time = _time(states, time)
    for k, s in enumerate(states):
        if not (isinstance(s, sp.Symbol) or _function_of(s, time) or _derivative_of(s, time)):
            raise CompileError(f"states[{k}]: must be a dynamicsymbol such as q(t) (a function of the time alone), "
                               f"its time derivative (LagrangesMethod's speeds) or a Symbol, got "
                               f"{type(s).__name__} {s}")
    for k, c in enumerate(constants):
        if not (isinstance(c, sp.Symbol) or _function_of(c, time) or isinstance(c, sp.Derivative)):
            raise CompileError(f"constants[{k}]: must be a Symbol, or a specified input such as f(t) or its "
                               f"Derivative (a value per call), got {type(c).__name__} {c}")
    seen: dict = {}
    for where, items in (("states", states), ("constants", constants)):
        for k, s in enumerate(items):
            if s == time:
                raise CompileError(f"{where}[{k}]: {s} is the time; the call passes it as t")
            if s in seen:
                raise CompileError(f"{where}[{k}]: {s} appears twice (also as {seen[s]}); each must be distinct")
            seen[s] = f"{where}[{k}]"
    n = len(states)
    M = _matrix(M, "M", "a square sympy Matrix (the mass matrix)")
    if M.shape != (n, n):
        rule = "square" if M.rows != M.cols else f"{n}×{n}, one row and column per state"
        raise CompileError(f"M: must be {rule}; got shape {M.shape} for {n} states")
    F = _matrix(F, "F", "a column sympy Matrix (the forcing)")
    if F.shape != (n, 1):
        raise CompileError(f"F: must be a column of {n} entries, one per state; got shape {F.shape}")
    for name, matrix in (("M", M), ("F", F)):
        for d in sorted(matrix.atoms(sp.Derivative) - set(states) - set(constants), key=str):
            raise CompileError(f"{name}: {d} is neither a state nor a constant; M and F are functions of the "
                               "states (KanesMethod's mass_matrix_full and forcing_full are)")
    state_symbols = tuple(s if isinstance(s, sp.Symbol) else sp.Dummy(f"y{k}") for k, s in enumerate(states))
    constant_symbols = tuple(c if isinstance(c, sp.Symbol) else sp.Dummy(f"c{k}") for k, c in enumerate(constants))
    swap = {s: y for s, y in zip(states + constants, state_symbols + constant_symbols) if s is not y}
    M, F = M.xreplace(swap), F.xreplace(swap)
    for name, matrix in (("M", M), ("F", F)):
        for f in sorted(matrix.atoms(AppliedUndef), key=str):
            raise CompileError(f"{name}: {f} is neither a state nor a constant; pass a specified input in "
                               "constants (a value per call) or substitute its expression in the time")
    allowed = set(state_symbols) | set(constant_symbols) | ({time} if time is not None else set())
    for name, matrix in (("M", M), ("F", F)):
        for x in sorted(matrix.free_symbols - allowed, key=str):
            raise CompileError(f"{name}: the free symbol {x} is neither a state, a constant nor the time; "
                               "add it to constants (or, if it is the time, pass time=)")
    has_time = time is not None and time in (M.free_symbols | F.free_symbols)
    known_rows, known, rest_rows, rest, outputs = _reduce(M, F)
    return System(tuple(states), tuple(constants), time, has_time,
                  ((time,) if has_time else ()) + state_symbols + constant_symbols, state_symbols,
                  known_rows, known, rest_rows, rest, outputs)


def _reduce(M: sp.Matrix, F: sp.Matrix) -> tuple:
    """M's unit rows (module docstring) and the outputs [G], A, b of the rest."""
    n = M.rows
    known_rows: list[int] = []
    known: list[int] = []
    for i in range(n):
        row = list(M.row(i))
        nonzero = [(j, e) for j, e in enumerate(row) if not _zero(e)]
        if len(nonzero) == 1 and all(e.is_Number for e in row) and nonzero[0][1].is_finite \
                and nonzero[0][0] not in known:
            known_rows.append(i)
            known.append(nonzero[0][0])
    rest_rows = [i for i in range(n) if i not in known_rows]
    rest = [j for j in range(n) if j not in known]
    g = [F[i, 0] / M[i, j] for i, j in zip(known_rows, known)]
    a = M.extract(rest_rows, rest) if rest else None
    b = [F[r, 0] - sum((M[r, j] * gj for j, gj in zip(known, g) if not _zero(M[r, j])), sp.S.Zero)
         for r in rest_rows]
    outputs = ((sp.Matrix(g),) if g else ()) + ((a, sp.Matrix(b)) if rest else ())
    return tuple(known_rows), tuple(known), tuple(rest_rows), tuple(rest), outputs


def _zero(e: sp.Basic) -> bool:
    """A literal zero, Integer or Float (sympy 1.13 no longer has Float(0.0) == 0); no simplification."""
    return bool(e.is_Number and e.is_zero)


def _entries(items: Any, name: str, empty_ok: bool = False) -> list:
    """A sequence or sympy Matrix of entries as a list (a Matrix read row by row, as KanesMethod's q, u)."""
    if isinstance(items, sp.MatrixBase):
        return list(items)
    if isinstance(items, (str, bytes)) or not isinstance(items, Sequence):
        raise CompileError(f"{name}: must be a sequence (or a sympy Matrix) of "
                           f"{'states' if name == 'states' else 'constants'}, got {type(items).__name__}")
    return list(items)


def _time(states: list, time: Any) -> sp.Symbol | None:
    """The time: `time=` if given, else the one argument of the states that are functions q(t)."""
    if time is not None:
        if not isinstance(time, sp.Symbol):
            raise CompileError(f"time: must be a Symbol, got {type(time).__name__} {time}")
        return time
    functions = [s.expr if isinstance(s, sp.Derivative) else s for s in states]
    found = sorted({f.args[0] for f in functions if isinstance(f, AppliedUndef) and len(f.args) == 1
                    and isinstance(f.args[0], sp.Symbol)}, key=str)
    if len(found) > 1:
        raise CompileError(f"states: must be functions of one time, got functions of {', '.join(map(str, found))}")
    return found[0] if found else None


def _function_of(item: Any, time: sp.Symbol | None) -> bool:
    return isinstance(item, AppliedUndef) and time is not None and item.args == (time,)


def _derivative_of(item: Any, time: sp.Symbol | None) -> bool:
    """A time derivative of a function of the time, as q'(t) (LagrangesMethod's generalized speeds)."""
    return isinstance(item, sp.Derivative) and _function_of(item.expr, time) and set(item.variables) == {time}


def _matrix(value: Any, name: str, what: str) -> sp.Matrix:
    """A sympy Matrix of `value` (a Matrix, or nested sequences of expressions), else a CompileError."""
    if isinstance(value, sp.MatrixBase):
        return sp.Matrix(value)
    if isinstance(value, Sequence) and not isinstance(value, (str, bytes)):
        rows = [list(r) if isinstance(r, Sequence) and not isinstance(r, (str, bytes)) else [r] for r in value]
        if rows and len({len(r) for r in rows}) == 1:
            try:
                return sp.Matrix([[sp.sympify(e, strict=True) for e in r] for r in rows])
            except sp.SympifyError as err:
                raise CompileError(f"{name}: must be {what}; an entry is not an expression ({err})") from None
    raise CompileError(f"{name}: must be {what}, got {type(value).__name__}")
