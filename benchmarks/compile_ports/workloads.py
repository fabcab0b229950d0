"""The expressions the compiler peers are timed on, as a SymPy user would hand them over.

Each workload is a list of SymPy expressions in plain Symbols, the symbols that vary
per point (the "state"), and fixed values for the rest (passed as scalars, so a
tool may hoist them).  Built once and pickled (built trees only: the scene is a
DAG whose unpickling would re-run SymPy's evaluation) because the PyDy models and
the issue-thread polynomial take tens of seconds to derive.
"""

from __future__ import annotations

import os
import pickle
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

CACHE = Path(os.environ.get("SYMCOMPILE_BENCH_WORKLOADS", Path(tempfile.gettempdir()) / "symcompile-bench-workloads"))


@dataclass
class Workload:
    name: str
    title: str
    source: str  # where the expression comes from (a thread, a package, this repository)
    args: list[sp.Symbol]
    exprs: list[sp.Expr]
    ranges: dict[sp.Symbol, tuple[float, float]]  # per-point args: uniform in [lo, hi)
    constants: dict[sp.Symbol, float] = field(default_factory=dict)  # the others: one scalar each
    integer_points: bool = False  # per-point values are whole numbers (pixel indices)
    is_dag: bool = False  # shares subtrees so heavily that a tree walk never ends
    # the same outputs as named assignments (pairs, outputs over the names), for front ends that walk trees
    named: tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]] | None = None
    # the same functions in a better-conditioned form, for the reference (else lambdify of exprs)
    reference_exprs: list[sp.Expr] | None = None
    # the same outputs as the model gives them (PyDy: the mass matrix and the forcing vector), for the
    # one-state call a user makes in an ODE right-hand side; flattened in order they are `exprs`
    matrices: list[sp.Matrix] | None = None
    pass_rel: float = 1e-8  # a row must agree with the reference this well before it is timed
    flip_rel: float = 1e-6  # a point off by more is counted apart (a branch taken the other way)

    @property
    def point_args(self) -> list[sp.Symbol]:
        return [a for a in self.args if a in self.ranges]

    def values(self, n: int, seed: int = 0) -> list[np.ndarray | float]:
        """One value per arg: an (n,) float64 array for a state symbol, a Python float for a constant."""
        rng = np.random.default_rng(seed)
        out: list[np.ndarray | float] = []
        for a in self.args:
            if a in self.ranges:
                lo, hi = self.ranges[a]
                v = rng.uniform(lo, hi, n)
                out.append(np.floor(v) if self.integer_points else v)
            else:
                out.append(float(self.constants[a]))
        return out

    def sizes(self) -> dict[str, int]:
        """Tree nodes (what a recursive printer walks) and distinct nodes (the DAG)."""
        tree: dict[sp.Basic, int] = {}
        for e in _postorder(self.exprs):
            tree[e] = 1 + sum(tree[a] for a in e.args)
        return {"tree_nodes": sum(tree[e] for e in self.exprs), "dag_nodes": len(tree)}


def _postorder(roots) -> list[sp.Basic]:
    """Each distinct node once, arguments first, without recursion."""
    seen: set[sp.Basic] = set()
    order: list[sp.Basic] = []
    stack = [(r, False) for r in reversed(list(roots))]
    while stack:
        node, expanded = stack.pop()
        if expanded:
            order.append(node)
        elif node not in seen:
            seen.add(node)
            stack.append((node, True))
            stack.extend((a, False) for a in reversed(node.args) if a not in seen)
    return order


def pendulum(n: int) -> Workload:
    """PyDy's n-link pendulum on a cart: the full mass matrix and forcing vector, q(t), u(t) → Symbols."""
    from pydy.models import n_link_pendulum_on_cart

    system = n_link_pendulum_on_cart(n, False, False)
    kane = system.eom_method
    q = [sp.Symbol(f"q{k}") for k in range(n + 1)]
    u = [sp.Symbol(f"u{k}") for k in range(n + 1)]
    plain = dict(zip(system.coordinates, q)) | dict(zip(system.speeds, u))
    matrices = [kane.mass_matrix_full.xreplace(plain), kane.forcing_full.xreplace(plain)]
    exprs = [*matrices[0], *matrices[1]]
    leftover = set().union(*(e.atoms(AppliedUndef, sp.Derivative) for e in exprs))
    if leftover:
        raise RuntimeError(f"pendulum({n}): functions of t left after the substitution: {sorted(map(str, leftover))}")
    consts = sorted(system.constants_symbols, key=str)
    rng = np.random.default_rng(n)
    constants = {c: 9.81 if str(c) == "g" else float(rng.uniform(0.5, 1.5)) for c in consts}
    ranges = {s: (-np.pi, np.pi) for s in q} | {s: (-1.0, 1.0) for s in u}
    return Workload(f"pendulum{n}", f"PyDy n_link_pendulum_on_cart({n}): mass matrix + forcing, "
                    f"{len(exprs)} outputs", "pydy.models.n_link_pendulum_on_cart(n, False, False)",
                    [*q, *u, *consts], exprs, ranges, constants, matrices=matrices)


def issue24673() -> Workload:
    """The 108k-op polynomial of sympy#24673 (lambdify: RecursionError).

    https://github.com/sympy/sympy/issues/24673 builds `((expr1*expr2)**3).expand()`;
    the same polynomial comes out of Poly arithmetic in a quarter of the time (checked
    equal with `==` once), so that is how it is rebuilt here.
    """
    a, b, c, x, y, z = sp.symbols("a, b, c, x, y, z")
    expr1 = a * x**2 + a * x**5 + b * sp.sqrt(y) + b * y**4 + c * z + c * (x - y - z) ** 3
    expr2 = c * x**2 + a * x**5 + b * sp.sqrt(y) + b * y**4 + c * z + c * (x - y - z) ** 3
    expr3 = (sp.Poly(expr1 * expr2, a, b, c, x, y, z, sp.sqrt(y)) ** 3).as_expr()
    args = [a, b, c, x, y, z]
    # Expanded, the 10,358 terms cancel where expr1*expr2 is near 0: summed in double in any order they
    # lose up to ~1e-3 relative there against the factored form (SymEngine: 2.9e-3 in a smoke
    # run).  So the reference is the factored form (the same polynomial), the error column says how close
    # each tool gets, and the gate only catches a wrong port.
    return Workload("sympy24673", "sympy#24673: ((expr1*expr2)**3).expand(), 108k ops, 1 output",
                    "https://github.com/sympy/sympy/issues/24673", args, [expr3],
                    {s: (0.5, 1.5) for s in args}, reference_exprs=[(expr1 * expr2) ** 3],
                    pass_rel=1e-2, flip_rel=1e-1)


def issue24743() -> Workload:
    """sympy#24743's 2.6M-op expression: sum(M_full @ F_full) of n_link_pendulum_on_cart(25).

    https://github.com/sympy/sympy/issues/24743 (lambdify with cse took 1 min 28 s).
    The thread uses sympy.physics.mechanics.models' pendulum with a cart force.
    """
    from sympy.physics.mechanics import dynamicsymbols, find_dynamicsymbols
    from sympy.physics.mechanics.models import n_link_pendulum_on_cart

    kane = n_link_pendulum_on_cart(25)
    f = sum((kane.mass_matrix_full @ kane.forcing_full)[:])
    dyn = sorted(find_dynamicsymbols(f), key=str)
    plain = {d: sp.Symbol(str(d.func)) for d in dyn}
    expr = f.xreplace(plain)
    consts = sorted(expr.free_symbols - set(plain.values()) - {dynamicsymbols._t}, key=str)
    rng = np.random.default_rng(25)
    constants = {c: 9.81 if str(c) == "g" else float(rng.uniform(0.5, 1.5)) for c in consts}
    states = [plain[d] for d in dyn]
    ranges = {s: (-1.0, 1.0) for s in states}
    return Workload("sympy24743", "sympy#24743: sum(M_full @ F_full), 25-link pendulum, 2.6M ops, 1 output",
                    "https://github.com/sympy/sympy/issues/24743", [*states, *consts], [expr], ranges, constants)


def scene() -> Workload:
    """The chapter scene's seven outputs as plain expressions in (i, j, W, H, scene numbers).

    The named assignments come from benchmarks/ports/symbolic_peers.py (the regularised
    kernel the lambdify/SymEngine peers of the renderer take).  The flags get the default
    scene's truth values and every truth value becomes a 0/1 number, as SymEngineLLVM
    there does (and = product, or = 1 - prod(1 - t), not = 1 - t, a comparison =
    Piecewise((1, c), (0, True))): SymPy's And/Or order their arguments by counting the
    nodes of the whole tree, which never ends here.  Every name is then substituted by its
    value: the outputs share subtrees so heavily that a tree walk would visit ~5.5e9
    nodes, so the DAG is assembled unevaluated (SymPy's constructors inspect whole
    conditions) — the same expressions, not re-simplified.  Tools whose SymPy front end
    walks trees (lambdify's cse, SymEngine's and CasADi's converters here) take the named
    assignments instead (`Workload.named`).
    """
    from benchmarks.ports.symbolic_peers import OUTPUTS, _args, _kernel, named_outputs
    from symcompile import Scene

    sc = Scene()
    kernel, values = _kernel(sc), sc.kernel_values()
    flags = {f: sp.true if values[str(f)] else sp.false for f in kernel.flags}
    named = [(a.lhs, _truth(a.rhs.xreplace(flags)) if a.is_bool else _numeric(a.rhs.xreplace(flags)))
             for a in kernel.assignments]
    memo: dict[sp.Basic, sp.Basic] = {}
    for lhs, rhs in named:
        memo[lhs] = _compose(rhs, memo)
    exprs = [memo[named_outputs(kernel)[n]] for n in OUTPUTS]
    args = [a for a in _args(kernel) if a not in kernel.flags]
    width = height = 1024
    points = {kernel.loop["col"]: (0.0, float(width)), kernel.loop["row"]: (0.0, float(height))}
    constants = {kernel.loop["n_cols"]: float(width), kernel.loop["n_rows"]: float(height)}
    constants |= {p: float(values[str(p)]) for p in args if p not in points and p not in constants}
    return Workload("scene", "the chapter scene (depth 1, blinn) as plain expressions, 7 outputs",
                    "this repository: derive_kernel via benchmarks/ports/symbolic_peers.py", args, exprs,
                    points, constants, integer_points=True, is_dag=True,
                    named=(named, [named_outputs(kernel)[n] for n in OUTPUTS]))


def _truth(c: sp.Basic) -> sp.Expr:
    """A small SymPy truth value (over names) as a 0/1 number."""
    if c is sp.true or c is sp.false:
        return sp.Integer(1 if c is sp.true else 0)
    if isinstance(c, sp.Symbol):  # a named truth value, itself already 0/1
        return c
    if isinstance(c, sp.And):
        return sp.Mul(*[_truth(a) for a in c.args])
    if isinstance(c, sp.Or):
        return 1 - sp.Mul(*[1 - _truth(a) for a in c.args])
    if isinstance(c, sp.Not):
        return 1 - _truth(c.args[0])
    if isinstance(c, sp.core.relational.Relational):
        return _piecewise([(sp.Integer(1), c.func(_numeric(c.lhs), _numeric(c.rhs))), (sp.Integer(0), sp.true)])
    raise TypeError(f"scene: unexpected truth value {type(c).__name__}: {c}")


def _numeric(e: sp.Basic) -> sp.Basic:
    """A small numeric SymPy expression with its Piecewise conditions over 0/1 names."""
    if isinstance(e, sp.Piecewise):
        pieces = []
        for value, cond in e.args:
            if cond is sp.true or isinstance(cond, sp.core.relational.Relational):
                test = cond if cond is sp.true else cond.func(_numeric(cond.lhs), _numeric(cond.rhs))
            else:
                test = sp.Gt(_truth(cond), 0)
            pieces.append((_numeric(value), test))
        return _piecewise(pieces)
    if not e.args:
        return e
    return e.func(*[_numeric(a) for a in e.args])


def _piecewise(pieces: list[tuple[sp.Basic, sp.Basic]]) -> sp.Piecewise:
    """A Piecewise built as given: SymPy's constructor folds a condition that holds a Piecewise into ITE."""
    pairs = [sp.Basic.__new__(sp.functions.elementary.piecewise.ExprCondPair, v, c) for v, c in pieces]
    return sp.Basic.__new__(sp.Piecewise, *pairs)


def _compose(expr: sp.Basic, memo: dict[sp.Basic, sp.Basic]) -> sp.Basic:
    """`expr` with every node in `memo` replaced, rebuilt without recursion.

    Piecewise, its pairs, relationals, Min and Max are built raw (`Basic.__new__`): their
    constructors look through the whole condition or sort their arguments by tree size.
    """
    raw = (sp.Piecewise, sp.functions.elementary.piecewise.ExprCondPair, sp.core.relational.Relational,
           sp.Min, sp.Max)
    for node in _postorder([expr]):
        if node in memo:
            continue
        args = [memo.get(a, a) for a in node.args]
        if all(x is y for x, y in zip(args, node.args)):
            memo[node] = node
        elif isinstance(node, raw):
            memo[node] = sp.Basic.__new__(type(node), *args)
        else:
            with sp.evaluate(False):
                memo[node] = node.func(*args)
    return memo[expr]


def trivial() -> Workload:
    """x*y + 1: what is left of a call when the kernel does nothing (per-call overhead)."""
    x, y = sp.symbols("x y")
    return Workload("trivial", "x*y + 1 (per-call overhead)", "this benchmark", [x, y], [x * y + 1],
                    {x: (0.0, 1.0), y: (0.0, 1.0)})


BUILDERS: dict[str, Callable[[], Workload]] = {
    "pendulum3": lambda: pendulum(3), "pendulum10": lambda: pendulum(10), "pendulum20": lambda: pendulum(20),
    "scene": scene, "sympy24673": issue24673, "sympy24743": issue24743, "trivial": trivial}
PICKLE_FORMAT = 4  # bump when a builder or Workload changes: a pickle keeps the fields it was made with
PICKLED = {"pendulum3", "pendulum10", "pendulum20", "sympy24673", "sympy24743"}


def load(name: str) -> Workload:
    """The named workload, from the pickle cache when it was built before with this SymPy."""
    if name not in BUILDERS:
        raise ValueError(f"workload: {name!r} is not one of {', '.join(BUILDERS)}")
    if name not in PICKLED:
        return BUILDERS[name]()
    from importlib import metadata

    path = CACHE / f"{name}-v{PICKLE_FORMAT}-sympy{sp.__version__}-pydy{metadata.version('pydy')}.pickle"
    if path.exists():
        return pickle.loads(path.read_bytes())
    w = BUILDERS[name]()
    CACHE.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_bytes(pickle.dumps(w))
    os.replace(tmp, path)
    return w
