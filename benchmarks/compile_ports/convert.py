"""SymPy → another tool's expression objects (CasADi SX, SymEngine), once per distinct node.

A walk over distinct nodes (never recursive, never a tree walk), so shared
subexpressions stay shared in the target and a deep expression does not hit
Python's recursion limit.  Named assignments are converted in order, each name
standing for its converted value.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from functools import reduce
from typing import Any

import sympy as sp

from benchmarks.compile_ports.workloads import Workload, _postorder

FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "log", "sqrt")
RELATIONS = {sp.StrictLessThan: "lt", sp.LessThan: "le", sp.StrictGreaterThan: "gt", sp.GreaterThan: "ge",
             sp.Equality: "eq", sp.Unequality: "ne"}


class Target:
    """How one tool spells each SymPy node; subclasses fill in the tool's objects."""

    def symbol(self, name: str) -> Any:
        raise NotImplementedError

    def number(self, value: float) -> Any:
        return value

    def constant(self, node: sp.Basic) -> Any:
        return self.number(float(node))

    def func(self, name: str, args: list) -> Any:
        raise NotImplementedError

    def pow(self, base: Any, exponent: sp.Expr, converted: Any) -> Any:
        if exponent == sp.Rational(1, 2):
            return self.func("sqrt", [base])
        if exponent == -1:
            return 1 / base
        if exponent.is_Integer:
            return base ** int(exponent)
        return base**converted

    def piecewise(self, pieces: list[tuple[Any, Any]]) -> Any:
        raise NotImplementedError

    def relation(self, op: str, a: Any, b: Any) -> Any:
        return {"lt": a < b, "le": a <= b, "gt": a > b, "ge": a >= b}[op] if op in ("lt", "le", "gt", "ge") \
            else self.func(op, [a, b])

    def logic(self, op: str, args: list) -> Any:
        raise NotImplementedError


def convert_nodes(roots: Iterable[sp.Basic], target: Target, env: dict[sp.Basic, Any]) -> list:
    """Each root converted; `env` (SymPy node → converted) is read and extended."""
    roots = list(roots)
    for node in _postorder(roots):
        if node in env:
            continue
        env[node] = _one(node, [env[a] for a in node.args], target)
    return [env[r] for r in roots]


def _one(node: sp.Basic, args: list, t: Target) -> Any:
    if isinstance(node, sp.Symbol):
        return t.symbol(str(node))
    if node is sp.true or node is sp.false:
        return node is sp.true
    if node.is_Number or node in (sp.pi, sp.E):
        return t.constant(node)
    if isinstance(node, sp.Add):
        return reduce(lambda a, b: a + b, args)
    if isinstance(node, sp.Mul):
        return reduce(lambda a, b: a * b, args)
    if isinstance(node, sp.Pow):
        return t.pow(args[0], node.exp, args[1])
    if isinstance(node, sp.functions.elementary.piecewise.ExprCondPair):
        return tuple(args)
    if isinstance(node, sp.Piecewise):
        return t.piecewise(args)
    if type(node) in RELATIONS:
        return t.relation(RELATIONS[type(node)], *args)
    if isinstance(node, (sp.And, sp.Or, sp.Not)):
        return t.logic(type(node).__name__.lower(), args)
    if isinstance(node, (sp.Max, sp.Min)):
        return reduce(lambda a, b: t.func(type(node).__name__.lower(), [a, b]), args)
    name = type(node).__name__.lower()
    if name in FUNCTIONS or name in ("abs", "atan2"):
        return t.func(name, args)
    raise TypeError(f"no translation for {type(node).__name__} ({node})")


def convert_workload(w: Workload, target: Target) -> tuple[list, list]:
    """(converted args, converted outputs): through the named assignments where the workload has them."""
    env: dict[sp.Basic, Any] = {}
    args = convert_nodes(w.args, target, env)
    if w.named is None:
        return args, convert_nodes(w.exprs, target, env)
    pairs, outputs = w.named
    for lhs, rhs in pairs:
        env[lhs] = convert_nodes([rhs], target, env)[0]
    return args, convert_nodes(outputs, target, env)


class CasadiTarget(Target):
    def __init__(self) -> None:
        import casadi

        self.ca = casadi

    def symbol(self, name: str) -> Any:
        return self.ca.SX.sym(name)

    def func(self, name: str, args: list) -> Any:
        ca = self.ca
        table: dict[str, Callable] = {"abs": ca.fabs, "max": ca.fmax, "min": ca.fmin, "atan2": ca.atan2,
                                      "eq": lambda a, b: a == b, "ne": lambda a, b: a != b}
        return (table.get(name) or getattr(ca, name))(*args)

    def piecewise(self, pieces: Sequence[tuple[Any, Any]]) -> Any:
        value = pieces[-1][0] if pieces[-1][1] is True else self.ca.SX(math.nan)  # numpy.select's default
        for v, c in reversed(pieces[:-1] if pieces[-1][1] is True else pieces):
            value = v if c is True else self.ca.if_else(c, v, value)
        return value

    def logic(self, op: str, args: list) -> Any:
        ca = self.ca
        if op == "not":
            return ca.logic_not(args[0])
        return reduce(ca.logic_and if op == "and" else ca.logic_or, args)


class SymEngineTarget(Target):
    def __init__(self) -> None:
        import symengine

        self.se = symengine

    def symbol(self, name: str) -> Any:
        return self.se.Symbol(name)

    def constant(self, node: sp.Basic) -> Any:
        return self.se.sympify(node)  # exact, as lambdify prints it

    def pow(self, base: Any, exponent: sp.Expr, converted: Any) -> Any:
        return self.se.Pow(base, self.se.sympify(exponent))  # exact exponents: SymEngine simplifies x**(1/2)

    def func(self, name: str, args: list) -> Any:
        se = self.se
        table: dict[str, Callable] = {"abs": se.Abs, "max": se.Max, "min": se.Min, "atan2": se.atan2,
                                      "eq": se.Eq, "ne": se.Ne}
        return (table.get(name) or getattr(se, name))(*args)

    def relation(self, op: str, a: Any, b: Any) -> Any:
        return {"lt": self.se.Lt, "le": self.se.Le, "gt": self.se.Gt, "ge": self.se.Ge, "eq": self.se.Eq,
                "ne": self.se.Ne}[op](a, b)

    def piecewise(self, pieces: Sequence[tuple[Any, Any]]) -> Any:
        return self.se.Piecewise(*[(v, True if c is True else c) for v, c in pieces])

    def logic(self, op: str, args: list) -> Any:
        return {"and": self.se.And, "or": self.se.Or, "not": self.se.Not}[op](*args)
