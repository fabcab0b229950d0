"""`ode_function(M, F, states, constants)`: the right-hand side of M(y)·ẏ = F(y) for scipy.integrate.

One compiled kernel (compile() of the reduced system's [G, A, b], function/ode_system.py) and one C
call per state (runtime/ode.py): evaluate, factor by LU with partial pivoting, solve.  PyDy's
generated function evaluates M and F in C but solves in numpy per call, which for one state costs
several times the evaluation.  A state where M is singular or anything is not finite raises a
ValueError naming the time and the state: an integrator never continues from garbage.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from symcompile.function.compiled import CompiledFunction, compile
from symcompile.function.ode_system import System, check_system
from symcompile.locks import ProcessLock
from symcompile.runtime import ode as native


class OdeFunction:
    """`rhs(t, y, *constants)`: ẏ of M(y)·ẏ = F(y), as scipy.integrate.solve_ivp calls it.

    `y` is one state (n,) or a stack of columns (n, k) (solve_ivp's `vectorized=True`); the constants
    are their values in order, or one sequence or array of them (solve_ivp's `args=(p,)`), or a
    mapping from each constant to its value.  `rhs.jac(t, y, *constants)` is ∂ẏ/∂y (n, n) when built
    with `jac=True` (else None: solve_ivp's finite differences).
    """

    def __init__(self, system: System, jac: bool, given: tuple = ()):
        self.system, self._given = system, given
        self.states, self.constants, self.time = system.states, system.constants, system.time
        self.n, self.unit_rows = len(system.states), len(system.known)
        self._lock = ProcessLock()
        self._value_fn: CompiledFunction = compile(list(system.args), list(system.outputs))
        self._jac_fn: CompiledFunction | None = (
            compile(list(system.args), list(system.outputs), wrt=list(system.state_symbols)) if jac else None)
        self._value_plan: Any = None  # None until the first call builds the kernel (the C call then says so)
        self._jac_plan: Any = None
        self._rhs = self._jac = _not_built  # the C extension too is built on the first call
        self.jac = self._jacobian if jac else None

    def __repr__(self) -> str:
        return (f"<symcompile.ode_function of {self.n} states, {len(self.constants)} constants "
                f"({self.unit_rows} unit rows of M solved directly){', jac' if self.jac else ''}>")

    def __reduce__(self) -> tuple:
        """Pickled as what `ode_function` was given: a worker process checks it again (its cache finds the C)."""
        return _rebuilt, self._given

    def __call__(self, t: Any, y: Any, *constants: Any) -> np.ndarray:
        result = self._rhs(self._value_plan, t, y, constants)
        return result if type(result) is np.ndarray else self._slow(False, result, t, y, constants)

    def _jacobian(self, t: Any, y: Any, *constants: Any) -> np.ndarray:
        """∂ẏ/∂y = A⁻¹(∂b/∂y − (∂A/∂y)·x) at one state, (n, n): solve_ivp's `jac` for implicit methods."""
        result = self._jac(self._jac_plan, t, y, constants)
        return result if type(result) is np.ndarray else self._slow(True, result, t, y, constants)

    def _slow(self, derivatives: bool, result: Any, t: Any, y: Any, constants: tuple) -> np.ndarray:
        """After the C call declined (no plan yet, or values not plain floats) or failed: build, convert,
        call again; raise a failure as a ValueError naming the time and the state."""
        if result is NotImplemented:
            plan = self._plan(derivatives)
            t, y, constants = self._normal(t, y, constants, columns=not derivatives)
            result = (self._jac if derivatives else self._rhs)(plan, t, y, constants)
        if type(result) is tuple:
            raise self._failure(result, t, y)
        return result

    def _plan(self, derivatives: bool) -> Any:
        """The C call's plan of the value kernel or the derivative kernel, built on first use."""
        with self._lock:
            plan = self._jac_plan if derivatives else self._value_plan
            if plan is None:
                fn = self._jac_fn if derivatives else self._value_fn
                assert fn is not None, "jac() is set only when the derivative kernel was compiled"
                s = self.system
                plan = native.plan(fn.library((0,) * len(s.args)), s.has_time, self.n, len(s.constants), s.known,
                                   s.rest, derivatives)
                self._rhs, self._jac = native.rhs_call(), native.jac_call()
                if derivatives:
                    self._jac_plan = plan
                else:
                    self._value_plan = plan
            return plan

    # --- the slow path: checks, conversions, messages ------------------------------------
    def _normal(self, t: Any, y: Any, constants: tuple, columns: bool) -> tuple[float, np.ndarray, tuple]:
        """(t, y, constants) in the form the C call takes, or a ValueError naming the parameter."""
        return _time_value(t), self._state_values(y, columns), (self._constant_values(constants),)

    def _state_values(self, y: Any, columns: bool) -> np.ndarray:
        a = _real_array(y, "y")
        shapes = f"({self.n},) or ({self.n}, k)" if columns else f"({self.n},)"
        if a.ndim not in ((1, 2) if columns else (1,)) or a.shape[0] != self.n:
            raise ValueError(f"y: must have shape {shapes}, one row per state ({_names(self.states)}); "
                             f"got shape {a.shape}")
        return np.ascontiguousarray(a, dtype=np.float64)

    def _constant_values(self, given: tuple) -> np.ndarray:
        nc = len(self.constants)
        if len(given) == 1 and isinstance(given[0], Mapping):  # PyDy's dictionary form
            values = given[0]
            missing = [str(c) for c in self.constants if c not in values]
            extra = [str(k) for k in values if k not in self.constants]
            if missing or extra:
                raise ValueError(f"constants: a mapping must give exactly the constants ({_names(self.constants)})"
                                 f"{'; missing ' + ', '.join(missing) if missing else ''}"
                                 f"{'; not constants: ' + ', '.join(extra) if extra else ''}")
            given = tuple(values[c] for c in self.constants)
        elif len(given) == 1 and np.ndim(given[0]) == 1:  # one sequence or array of them (solve_ivp's args=(p,))
            given = given[0]
        values = _real_array(given, "constants") if len(given) else np.empty(0)
        if values.shape != (nc,):
            got = f"{values.shape[0]} values" if values.ndim == 1 else f"values of shape {values.shape}"
            raise ValueError(f"constants: takes {nc} values ({_names(self.constants)}), as {nc} numbers, one "
                             f"sequence or array of them, or a mapping from each constant; got {got}")
        return np.ascontiguousarray(values, dtype=np.float64)

    def _failure(self, failure: tuple, t: float, y: np.ndarray) -> ValueError:
        """The ValueError of a failed state: the time, the state by name, and what failed where."""
        what, column, index, value = failure
        s, m = self.system, len(self.system.rest)
        state = np.asarray(y, dtype=float)
        state = state[:, column] if state.ndim == 2 else state
        at = (f"at t = {float(t)!r}{f' (column {column} of y)' if np.ndim(y) == 2 else ''}, "
              f"y = [{', '.join(f'{q}={float(v)!r}' for q, v in zip(self.states, state))}]")
        kind = native.FAILURES[what]
        if kind == "G":
            row, j = s.known_rows[index], s.known[index]
            why = f"F[{row}] is {value!r} (ẏ[{j}] = F[{row}]/M[{row}, {j}]): not finite"
        elif kind == "A":
            r, c = divmod(index, m)
            why = f"M[{s.rest_rows[r]}, {s.rest[c]}] is {value!r}: not finite"
        elif kind == "b":
            why = f"F[{s.rest_rows[index]}] is {value!r}: not finite"
        elif kind == "singular":
            why = (f"M is singular: pivot {index + 1} of the LU of its {m}×{m} block {_rows(s)} is {value!r}, "
                   f"at most {m}·2⁻⁵² times the largest entry of its row (docs/ode.md, Singular M)")
        elif kind == "ydot":
            why = f"ẏ[{index}] is {value!r}: the solve overflowed (M nearly singular, or F huge)"
        else:
            i, j = divmod(index, self.n)
            why = f"the Jacobian's entry ∂ẏ[{i}]/∂y[{j}] is {value!r}: not finite"
        return ValueError(f"ode_function: {at}: {why}")


def ode_function(M: Any, F: Any, states: Any, constants: Any = (), *, time: Any = None,
                 jac: bool = False) -> OdeFunction:
    """The right-hand side of M(y)·ẏ = F(y) as `rhs(t, y, *constants)`, for scipy.integrate.solve_ivp.

    `M` (n×n) and `F` (n×1) as KanesMethod/LagrangesMethod give them (`mass_matrix_full`,
    `forcing_full`); `states` their q(t), u(t) (or Symbols), in y's order; `constants` the other
    Symbols (or specified inputs f(t), a value per call).  One C call per state evaluates M and F
    and solves by LU with partial pivoting; `jac=True` adds `rhs.jac`.  docs/ode.md is the reference.
    """
    if not isinstance(jac, bool):
        raise ValueError(f"jac: must be True or False, got {type(jac).__name__}")
    return OdeFunction(check_system(M, F, states, constants, time), jac, (M, F, states, constants, time, jac))


def _rebuilt(M: Any, F: Any, states: Any, constants: Any, time: Any, jac: bool) -> OdeFunction:
    return ode_function(M, F, states, constants, time=time, jac=jac)


def _not_built(plan: Any, t: Any, y: Any, constants: tuple) -> Any:
    """The C call before the first call has built it: declines, so the slow path builds it."""
    return NotImplemented


def _time_value(t: Any) -> float:
    a = _real_array(t, "t")
    if a.ndim != 0:
        raise ValueError(f"t: must be one real number (the time), got shape {a.shape}")
    return float(a)


def _real_array(value: Any, name: str) -> np.ndarray:
    """`value` as a real numpy array, or a ValueError naming `name` (complex, strings, objects are not)."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: must be real numbers, got {type(value).__name__} ({err})") from None
    if a.dtype.kind not in "biuf":
        raise ValueError(f"{name}: must be real numbers, got {type(value).__name__} of dtype {a.dtype}")
    return a


def _names(items: tuple, limit: int = 6) -> str:
    shown = ", ".join(map(str, items[:limit]))
    return shown + (f", … {len(items)} in all" if len(items) > limit else "")


def _rows(s: System) -> str:
    """Which rows of M the factorised block is (all of them when M has no unit rows)."""
    return "(all of M)" if not s.known else f"(rows {', '.join(map(str, s.rest_rows))} of M)"
