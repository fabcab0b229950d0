"""A user's SymPy expressions → checked signature → the IR of named assignments.

Two passes over the expression DAG, both with an explicit stack (no recursion:
a chain a hundred thousand deep is fine, where sympy's own printers and
`lambdify` hit Python's recursion limit):

- `inspect` checks every node against what symcompile compiles, types the
  outputs (numbers or truth values), counts tree ops and computes a structural
  digest of the whole input — the key under which a generated kernel is cached,
  so a second process skips the sympy work entirely;
- `lower` rebuilds every distinct node as a shallow assignment over named
  operands (`v0 = in0*in1`, …), merging equal nodes as it goes (value
  numbering by construction), splitting very wide sums and products, and
  rewriting the functions C lacks (cot, sec, acoth, factorial, polygamma, …) into those it has.

Which functions are compiled, and how, is the one table's (symcompile/mathfunctions.py).
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections.abc import Sequence

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.logic.boolalg import BooleanAtom
from sympy.matrices.expressions.matexpr import MatrixElement

from symcompile import mathfunctions
from symcompile.ir import Assignment, Kernel, Output
from symcompile.mathfunctions import REFUSED, SCIPY_EXTRA, TABLE


class CompileError(ValueError):
    """An expression or argument symcompile cannot compile; the message names it and the rule."""


SUPPORTED = ("+ - * /, integer/rational/symbolic powers, sqrt, cbrt, " + ", ".join(mathfunctions.supported_names())
             + ", Min, Max, Piecewise, relationals (<, <=, >, >=, ==, !=), And, Or, Not, ITE, and numeric constants "
             "(Integer, Rational, Float, pi, E, EulerGamma, ..., oo, nan)")
_ARITHMETIC = (sp.Add, sp.Mul, sp.Pow, sp.Max, sp.Min)
_RELATIONAL = (sp.StrictLessThan, sp.LessThan, sp.StrictGreaterThan, sp.GreaterThan, sp.Equality, sp.Unequality)
_LOGIC = (sp.And, sp.Or, sp.Not, sp.ITE)
WIDEST = 64  # a sum or product of more terms is split into partial sums (C compilers choke on huge lines)


@dataclasses.dataclass(frozen=True)
class Signature:
    """What was asked for, checked: arguments, outputs, and the digest that identifies it."""

    args: tuple[sp.Symbol, ...]
    roots: tuple[sp.Basic, ...]  # the output expressions, flattened (a Matrix row-major)
    kind: str  # "expr", "list" (of expressions and Matrices) or "matrix"
    shapes: tuple[tuple[int, ...], ...]  # per output: () for an expression, (m, n) for a Matrix
    bools: tuple[bool, ...]  # per output: truth values (a bool array) rather than numbers
    wrt: tuple[int, ...]  # indices into args
    digest: str
    tree_ops: tuple[int, ...]  # per root: ops of the fully composed tree
    nodes: int  # distinct nodes in the DAG


def _short(expr: sp.Basic) -> str:
    text = str(expr) if _small(expr) else f"{type(expr).__name__}(…)"
    return text if len(text) <= 60 else text[:57] + "…"


def _small(expr: sp.Basic) -> bool:
    stack, seen = [expr], 0
    while stack and seen < 40:
        seen += 1
        stack.extend(stack.pop().args)
    return not stack


def _check_args(args: object) -> tuple[sp.Symbol, ...]:
    if isinstance(args, sp.Symbol):  # lambdify(x, expr): one argument (a Dummy too), called f(value)
        return (args,)
    if isinstance(args, (str, bytes)) or not isinstance(args, Sequence):
        raise CompileError(f"args: must be a sympy Symbol or a sequence of them, got {type(args).__name__}")
    checked = []
    for n, a in enumerate(args):
        if not isinstance(a, sp.Symbol):
            raise CompileError(f"args[{n}]: must be a sympy Symbol, got {type(a).__name__} {a!s:.40}"
                               + (" (a MatrixSymbol: pass its entries as Symbols)"
                                  if isinstance(a, sp.MatrixSymbol) else ""))
        if a in checked:
            raise CompileError(f"args: {a} appears twice; every argument must be a distinct Symbol")
        checked.append(a)
    return tuple(checked)


def _roots(expr: object) -> tuple[tuple[sp.Basic, ...], str, tuple[tuple[int, ...], ...]]:
    def scalar(value: object, where: str) -> sp.Basic:
        if isinstance(value, (str, bytes)):
            raise CompileError(f"{where}: must be a sympy expression, got a string {value!r:.40}")
        if isinstance(value, (sp.MatrixBase, sp.MatrixExpr, list, tuple)):
            raise CompileError(f"{where}: must be a scalar expression, got {type(value).__name__}")
        try:
            return sp.sympify(value, strict=True)
        except (sp.SympifyError, TypeError):
            raise CompileError(f"{where}: must be a sympy expression, got {type(value).__name__}") from None

    def one(value: object, where: str) -> tuple[tuple[sp.Basic, ...], tuple[int, ...]]:
        if isinstance(value, sp.MatrixExpr) and not isinstance(value, sp.MatrixBase):
            raise CompileError(f"{where}: a matrix expression ({type(value).__name__}) is not supported; "
                               "pass an explicit sympy Matrix")
        if isinstance(value, sp.MatrixBase):
            if 0 in value.shape:
                raise CompileError(f"{where}: the matrix is empty (shape {value.shape})")
            return tuple(scalar(v, f"{where}[{n}]") for n, v in enumerate(value)), tuple(value.shape)
        return (scalar(value, where),), ()

    if isinstance(expr, (list, tuple)):
        if not expr:
            raise CompileError("expr: an empty list has nothing to compile")
        parts = [one(v, f"expr[{n}]") for n, v in enumerate(expr)]
        return tuple(r for roots, _ in parts for r in roots), "list", tuple(shape for _, shape in parts)
    roots, shape = one(expr, "expr")
    return roots, "matrix" if shape else "expr", (shape,)


def _children(node: sp.Basic) -> tuple[sp.Basic, ...]:
    if isinstance(node, sp.Piecewise):
        return tuple(part for pair in node.args for part in pair.args)
    return node.args


def _atom_digest(node: sp.Basic, position: dict[sp.Symbol, int]) -> tuple[bytes, bool]:
    """(digest bytes, is a truth value) of a leaf, or raise CompileError naming why it is refused."""
    if isinstance(node, sp.Symbol):
        if node not in position:
            raise CompileError(f"expr: the free symbol {node} is not in args")
        return f"arg {position[node]}".encode(), False
    if node is sp.I:
        raise CompileError(f"expr: the imaginary unit I is not supported (real arithmetic only); "
                           f"symcompile compiles: {SUPPORTED}")
    if node is sp.zoo:
        raise CompileError("expr: complex infinity (zoo) is not supported: it has no real value")
    if isinstance(node, BooleanAtom):
        return f"bool {bool(node)}".encode(), True
    if isinstance(node, sp.Float):
        return f"float {node._mpf_}".encode(), False
    if isinstance(node, (sp.Integer, sp.Rational)):
        return f"rational {node.p}/{node.q}".encode(), False
    if isinstance(node, (sp.NumberSymbol, sp.core.numbers.Infinity, sp.core.numbers.NegativeInfinity,
                         sp.core.numbers.NaN)):
        return f"constant {type(node).__name__}".encode(), False
    raise _unsupported(node)


def _unsupported(node: sp.Basic) -> CompileError:
    if type(node) in REFUSED:
        return CompileError(f"expr: {type(node).__name__} ({_short(node)}) is not supported: {REFUSED[type(node)]}")
    if isinstance(node, AppliedUndef):
        what = f"the undefined function {node.func}"
    elif isinstance(node, (sp.Derivative, sp.Integral)):
        return CompileError(f"expr: an unevaluated {type(node).__name__} ({_short(node)}) is not supported "
                            f"(call .doit() on it first); symcompile compiles: {SUPPORTED}")
    elif isinstance(node, (sp.MatrixSymbol, MatrixElement)):
        what = f"the matrix symbol {_short(node)}"
    else:
        what = f"{type(node).__name__} ({_short(node)})"
    return CompileError(f"expr: {what} is not supported; symcompile compiles: {SUPPORTED}")


def _kind(node: sp.Basic) -> str:
    """'number', 'bool', or raise: what a compound node is."""
    f = TABLE.get(type(node))
    if f is not None:
        if len(node.args) not in f.arity:
            raise CompileError(f"expr: {f.name} takes {' or '.join(map(str, f.arity))} arguments, got "
                               f"{len(node.args)} ({_short(node)})")
        return "number"
    if isinstance(node, (*_ARITHMETIC, sp.Piecewise)):
        return "number"
    if isinstance(node, (*_RELATIONAL, *_LOGIC)):
        return "bool"
    raise _unsupported(node)


def _own_ops(node: sp.Basic) -> int:
    if isinstance(node, (sp.Add, sp.Mul, sp.And, sp.Or, sp.Max, sp.Min)):
        return len(node.args) - 1
    if isinstance(node, sp.Piecewise):
        return len(node.args)
    return 1


def inspect(args: object, expr: object, wrt: object = None) -> Signature:
    """Check and digest a compile request (see the module docstring)."""
    arg_syms = _check_args(args)
    roots, kind, shapes = _roots(expr)
    position = {a: n for n, a in enumerate(arg_syms)}
    wrt_idx: tuple[int, ...] = ()
    if wrt is not None:
        if isinstance(wrt, sp.Symbol):
            wrt = (wrt,)
        if isinstance(wrt, (str, bytes)) or not isinstance(wrt, Sequence) or not wrt:
            raise CompileError(f"wrt: must be a non-empty sequence of Symbols from args, got {wrt!r:.40}")
        for w in wrt:
            if not isinstance(w, sp.Symbol):
                raise CompileError(f"wrt: must hold sympy Symbols from args, got {type(w).__name__} {w!r:.40}")
            if w not in position:
                raise CompileError(f"wrt: {w!s:.40} is not one of the args")
        if len(set(wrt)) != len(wrt):
            raise CompileError("wrt: a Symbol appears twice")
        wrt_idx = tuple(position[w] for w in wrt)
    digest: dict[sp.Basic, bytes] = {}
    is_bool: dict[sp.Basic, bool] = {}
    tree: dict[sp.Basic, int] = {}
    varies: dict[sp.Basic, bool] = {}  # with a wrt parameter (the functions' derivative rules are checked)
    wrt_syms = {arg_syms[k] for k in wrt_idx}
    needs_scipy = None  # the first node computed by scipy.special (whether scipy is installed is asked once)
    stack: list[tuple[sp.Basic, bool]] = [(r, False) for r in reversed(roots)]
    while stack:
        node, ready = stack.pop()
        if node in digest:
            continue
        if not node.args:
            digest[node], is_bool[node] = _atom_digest(node, position)
            tree[node] = 0
            varies[node] = node in wrt_syms
            continue
        children = _children(node)
        if not ready:
            what = _kind(node)  # refuse early, before descending
            stack.append((node, True))
            stack.extend((c, False) for c in reversed(children) if c not in digest)
            continue
        what = _kind(node)
        h = hashlib.blake2b(type(node).__name__.encode(), digest_size=16)
        for c in children:
            h.update(digest[c])
        digest[node], is_bool[node] = h.digest(), what == "bool"
        tree[node] = _own_ops(node) + sum(tree[c] for c in children)
        _check_operands(node, children, is_bool)
        if needs_scipy is None and type(node) in TABLE and mathfunctions.uses_scipy(type(node), len(node.args)):
            needs_scipy = node
            if not mathfunctions.scipy_available():
                raise CompileError(f"expr: {type(node).__name__} is computed by scipy.special's own C functions, "
                                   f"and scipy is not installed: {SCIPY_EXTRA}")
        varies[node] = any(varies[c] for c in children)
        if varies[node] and type(node) in TABLE:
            _check_derivative(node, tuple(varies[c] for c in node.args))
    bools, start = [], 0
    for n, shape in enumerate(shapes):
        kinds = {is_bool[r] for r in roots[start:start + math.prod(shape)]}
        if len(kinds) > 1:
            raise CompileError(f"expr{'' if kind != 'list' else f'[{n}]'}: a Matrix must hold numbers only or "
                               "truth values only, not both")
        bools.append(kinds.pop())
        start += math.prod(shape)
    if wrt_idx and any(bools):
        raise CompileError("wrt: truth values have no derivatives; compile the conditions without wrt=")
    top = hashlib.sha256(f"{kind} {shapes} {len(arg_syms)} wrt {wrt_idx}".encode())
    for r in roots:
        top.update(digest[r])
    return Signature(arg_syms, roots, kind, shapes, tuple(bools), wrt_idx, top.hexdigest()[:32],
                     tuple(tree[r] for r in roots), len(digest))


def _check_derivative(node: sp.Basic, varying: tuple[bool, ...]) -> None:
    """A function of arguments that vary with `wrt` has a derivative rule for them (and what it needs)."""
    why = mathfunctions.missing_derivative(type(node), varying)
    if why:
        raise CompileError(f"wrt: {why} ({_short(node)}); compile it without wrt=, or keep that argument free "
                           "of the wrt symbols")
    if mathfunctions.derivative_uses_scipy(type(node), len(varying)) and not mathfunctions.scipy_available():
        raise CompileError(f"wrt: the derivative of {type(node).__name__} is computed by scipy.special's own C "
                           f"functions, and scipy is not installed: {SCIPY_EXTRA}")


def _check_operands(node: sp.Basic, children: tuple[sp.Basic, ...], is_bool: dict[sp.Basic, bool]) -> None:
    """Truth values where logic needs them, numbers everywhere else."""
    if isinstance(node, _LOGIC):
        bad = [c for c in children if not is_bool[c]]
    elif isinstance(node, sp.Piecewise):
        bad = [c for n, c in enumerate(children) if is_bool[c] != (n % 2 == 1)]
    else:
        bad = [c for c in children if is_bool[c]]
    if bad:
        raise CompileError(f"expr: {_short(node)} mixes truth values and numbers ({_short(bad[0])}); "
                           "use Piecewise to turn a condition into a number")


class _Lowering:
    """Rebuilds nodes as shallow assignments over operands, merging equal ones."""

    def __init__(self, inputs: tuple[sp.Symbol, ...]):
        self.inputs = inputs
        self.assignments: list[Assignment] = []
        self.cons: dict[sp.Basic, sp.Basic] = {}

    def name(self, expr: sp.Basic, is_bool: bool = False) -> sp.Basic:
        if not expr.args:
            return expr
        known = self.cons.get(expr)
        if known is not None:
            return known
        sym = sp.Symbol(f"v{len(self.assignments)}")
        self.assignments.append(Assignment(sym, expr, is_bool))
        self.cons[expr] = sym
        return sym

    def wide(self, op: type, operands: list[sp.Basic]) -> sp.Basic:
        while len(operands) > WIDEST:
            operands = [self.name(op(*operands[k:k + WIDEST], evaluate=False)) if len(operands[k:k + WIDEST]) > 1
                        else operands[k] for k in range(0, len(operands), WIDEST)]
        return self.name(op(*operands, evaluate=False)) if len(operands) > 1 else operands[0]

    def node(self, node: sp.Basic, ops: list[sp.Basic]) -> sp.Basic:
        f = node.func
        if isinstance(node, (sp.Add, sp.Mul)):
            return self.wide(f, ops)
        if isinstance(node, sp.Pow):
            return self.name(sp.Pow(ops[0], ops[1], evaluate=False))
        table = TABLE.get(f)
        if table is not None:
            return self.expr(table.rewrite(*ops)) if table.rewrite else self.name(mathfunctions.make(f, *ops))
        if isinstance(node, sp.Piecewise):
            return self.piecewise(ops)
        if isinstance(node, _RELATIONAL):
            return self.name(f(ops[0], ops[1], evaluate=False), True)
        if isinstance(node, sp.ITE):  # lambdify's select([c, True], [a, b]): a where c holds, else b
            c, a, b = ops
            return self.expr(sp.Or(sp.And(c, a, evaluate=False), sp.And(sp.Not(c, evaluate=False), b, evaluate=False),
                                   evaluate=False))
        if isinstance(node, _LOGIC):
            return self.name(f(*ops, evaluate=False), True)
        return self.name(f(*ops, evaluate=False))

    def expr(self, expr: sp.Basic) -> sp.Basic:
        """A small expression over operands (a function's rewrite, symcompile/mathfunctions.py), lowered."""
        if not expr.args:
            return expr
        return self.node(expr, [self.expr(c) for c in _children(expr)])

    def piecewise(self, ops: list[sp.Basic]) -> sp.Basic:
        pairs = []
        for value, cond in zip(ops[::2], ops[1::2]):
            if cond is sp.false:
                continue
            pairs.append((value, cond))
            if cond is sp.true:
                break
        if not pairs or pairs[-1][1] is not sp.true:
            pairs.append((sp.nan, sp.true))  # no condition holds: NaN, as lambdify's numpy.select default
        if len(pairs) == 1:
            return pairs[0][0]
        return self.name(sp.Piecewise(*pairs, evaluate=False))


def lower(sig: Signature, name: str) -> Kernel:
    """The signature's outputs as a kernel over inputs in0, in1, … (no levels yet: `specialise` sets them)."""
    inputs = tuple(sp.Symbol(f"in{n}") for n in range(len(sig.args)))
    rename = dict(zip(sig.args, inputs))
    low = _Lowering(inputs)
    operand: dict[sp.Basic, sp.Basic] = {}
    stack: list[tuple[sp.Basic, bool]] = [(r, False) for r in reversed(sig.roots)]
    while stack:
        node, ready = stack.pop()
        if node in operand:
            continue
        if not node.args:
            operand[node] = rename.get(node, node)
            continue
        children = _children(node)
        if not ready:
            stack.append((node, True))
            stack.extend((c, False) for c in reversed(children) if c not in operand)
            continue
        operand[node] = low.node(node, [operand[c] for c in children])
    values, outputs, start = [operand[r] for r in sig.roots], [], 0
    for n, (shape, is_bool) in enumerate(zip(sig.shapes, sig.bools)):
        size = math.prod(shape)
        outputs.append(Output(f"out{n}", tuple(values[start:start + size]), "u8" if is_bool else "f64"))
        start += size
    return Kernel(name, [], set(), {}, low.assignments, outputs)
