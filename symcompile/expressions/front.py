"""A user's SymPy expressions → checked signature → the IR of named assignments.

Two passes over the expression DAG, both with an explicit stack (no recursion:
a chain a hundred thousand deep is fine, where sympy's own printers and
`lambdify` hit Python's recursion limit):

- `inspect` checks every node against what symcompile compiles, types the
  outputs (numbers or truth values), counts tree ops and computes a structural
  digest of the whole input — the key under which a generated kernel is cached,
  so a second process skips the sympy work entirely;
- `lower` (expressions/lowering.py) rebuilds every distinct node as a shallow assignment over named
  operands (`v0 = in0*in1`, …), merging equal nodes as it goes (value
  numbering by construction), splitting very wide sums and products, and
  rewriting the functions C lacks (cot, sec, acoth, factorial, polygamma, …) into those it has.

Which functions are compiled, and how, is the one table's (symcompile/mathfunctions.py).
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import math
from collections.abc import Sequence

import sympy as sp
from sympy.codegen import cfunctions as cf
from sympy.core.function import AppliedUndef
from sympy.logic.boolalg import BooleanAtom
from sympy.matrices.expressions.dotproduct import DotProduct
from sympy.matrices.expressions.matexpr import MatrixElement

from symcompile import mathfunctions
from symcompile.carried import CarriedBase, CFunctionBase, loop_function
from symcompile.expressions.conventions import read_args, read_outputs, uses_flat_layout
from symcompile.expressions.errors import CompileError, ImplementedCall
from symcompile.mathfunctions import REFUSED, SCIPY_EXTRA, TABLE

__all__ = ["CompileError", "Signature", "inspect"]


SUPPORTED = ("+ - * /, integer/rational/symbolic powers, sqrt, cbrt, " + ", ".join(mathfunctions.supported_names())
             + ", Min, Max, Piecewise, relationals (<, <=, >, >=, ==, !=), And, Or, Not, Xor, ITE, isnan, isinf, "
             "complex values (I, re, im, arg, conjugate), and numeric constants (Integer, Rational, Float, pi, E, "
             "EulerGamma, ..., oo, nan)")
_ARITHMETIC = (sp.Add, sp.Mul, sp.Pow, sp.Max, sp.Min)
_RELATIONAL = (sp.StrictLessThan, sp.LessThan, sp.StrictGreaterThan, sp.GreaterThan, sp.Equality, sp.Unequality)
_LOGIC = (sp.And, sp.Or, sp.Not, sp.Xor, sp.ITE)
_COMPLEX_PARTS = (sp.re, sp.im, sp.arg, sp.conjugate, *mathfunctions.ALWAYS_COMPLEX)  # complex values here
WIDEST = 64  # a sum or product of more terms is split into partial sums (C compilers choke on huge lines)


@dataclasses.dataclass(frozen=True)
class Signature:
    """What was asked for, checked: arguments, outputs, and the digest that identifies it."""

    args: tuple[sp.Symbol, ...]  # the kernel's inputs, flattened (conventions.py: a Dummy for f(t), X[i, j], …)
    roots: tuple[sp.Basic, ...]  # the output expressions, flattened (a Matrix row-major)
    kind: str  # "expr", "list" (nested lists/tuples of expressions and Matrices) or "matrix"
    shapes: tuple[tuple[int, ...], ...]  # per output: () for an expression, (m, n) for a Matrix
    bools: tuple[bool, ...]  # per output: truth values (a bool array) rather than numbers
    wrt: tuple[int, ...]  # indices into args
    digest: str
    tree_ops: tuple[int, ...]  # per root: ops of the fully composed tree
    nodes: int  # distinct nodes in the DAG
    layout: tuple = ()  # how the call's values flatten into args (conventions.py); () for one Symbol each
    structure: object = None  # the result's containers (conventions.py; None: one output, or a flat tuple)
    replace: dict = dataclasses.field(default_factory=dict)  # f(t), X[i, j], a[k] → the Dummy in args
    names: tuple[str, ...] = ()  # each input as errors name it
    order: int = 1  # with wrt: 1 the jacobians, 2 the Hessians too
    imaginary: bool = False  # I, re, im, arg, conjugate or LambertW: complex values even of real arguments


def _short(expr: sp.Basic) -> str:
    text = str(expr) if _small(expr) else f"{type(expr).__name__}(…)"
    return text if len(text) <= 60 else text[:57] + "…"


def _small(expr: sp.Basic) -> bool:
    stack, seen = [expr], 0
    while stack and seen < 40:
        seen += 1
        stack.extend(stack.pop().args)
    return not stack


def _roots(expr: object) -> tuple[tuple[sp.Basic, ...], str, tuple[tuple[int, ...], ...], object]:
    def scalar(value: object, where: str) -> sp.Basic:
        if isinstance(value, (str, bytes)):
            raise CompileError(f"{where}: must be a sympy expression, got a string {value!r:.40}")
        if isinstance(value, (sp.MatrixBase, sp.MatrixExpr, sp.NDimArray, list, tuple, dict)):
            raise CompileError(f"{where}: must be a scalar expression, got {type(value).__name__}")
        try:
            return sp.sympify(value, strict=True)
        except (sp.SympifyError, TypeError):
            raise CompileError(f"{where}: must be a sympy expression, got {type(value).__name__}") from None

    def one(value: object, where: str) -> tuple[tuple[sp.Basic, ...], tuple[int, ...]]:
        if isinstance(value, sp.MatrixExpr) and not isinstance(value, sp.MatrixBase):
            raise CompileError(f"{where}: a matrix expression ({type(value).__name__}) is not supported; "
                               "pass an explicit sympy Matrix")
        if isinstance(value, (sp.MutableSparseMatrix, sp.ImmutableSparseMatrix)):
            raise CompileError(f"{where}: a SparseMatrix (lambdify returns a scipy.sparse matrix for it; compile() "
                               "returns dense arrays only): pass sympy.Matrix(m) for a dense result")
        if isinstance(value, sp.MatrixBase):
            if 0 in value.shape:
                raise CompileError(f"{where}: the matrix is empty (shape {value.shape})")
            return tuple(scalar(v, f"{where}[{n}]") for n, v in enumerate(value)), tuple(value.shape)
        if isinstance(value, sp.NDimArray):  # derive_by_array's: an array of its shape, as lambdify returns
            if 0 in value.shape or not value.shape:
                raise CompileError(f"{where}: the array is empty (shape {value.shape})")
            entries = [value[index] for index in itertools.product(*map(range, value.shape))]
            return tuple(scalar(v, f"{where}[{n}]") for n, v in enumerate(entries)), tuple(value.shape)
        return (scalar(value, where),), ()

    leaves, structure = read_outputs(expr)
    if isinstance(structure, int):
        roots, shape = one(leaves[0], "expr")
        return roots, "matrix" if shape else "expr", (shape,), None
    if not leaves:
        raise CompileError("expr: an empty list has nothing to compile")
    parts = [one(v, f"expr[{n}]") for n, v in enumerate(leaves)]
    flat_tuple = structure[0] == "tuple" and all(isinstance(p, int) for p in structure[1])
    return (tuple(r for roots, _ in parts for r in roots), "list", tuple(shape for _, shape in parts),
            None if flat_tuple else structure)


def _children(node: sp.Basic, replace: dict) -> tuple[sp.Basic, ...]:
    """The operands of a node, an argument's stand-in (a Dummy for f(t), X[i, j], a[k]) for the argument."""
    if isinstance(node, sp.Piecewise):
        kids = tuple(part for pair in node.args for part in pair.args)
    else:
        kids = node.args
    return tuple(replace.get(k, k) for k in kids) if replace else kids


def _atom_digest(node: sp.Basic, position: dict[sp.Symbol, int]) -> tuple[bytes, bool]:
    """(digest bytes, is a truth value) of a leaf, or raise CompileError naming why it is refused."""
    if isinstance(node, sp.Symbol):
        if node not in position:
            raise CompileError(f"expr: the free symbol {node} is not in args")
        return f"arg {position[node]}".encode(), False
    if node is sp.I:
        return b"imaginary unit", False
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
    if isinstance(node, AppliedUndef) and hasattr(node, "_imp_"):
        return ImplementedCall(f"expr: the implemented function {node.func} is Python (its _imp_): compile() "
                               "calls it on whole arrays between kernels; inside another function's C it cannot")
    if type(node) in REFUSED:
        return CompileError(f"expr: {type(node).__name__} ({_short(node)}) is not supported: {REFUSED[type(node)]}")
    if isinstance(node, AppliedUndef):
        what = f"the undefined function {node.func}"
    elif isinstance(node, (sp.Derivative, sp.Integral)):
        return CompileError(f"expr: an unevaluated {type(node).__name__} ({_short(node)}) is not supported "
                            f"(call .doit() on it first); symcompile compiles: {SUPPORTED}")
    elif isinstance(node, MatrixElement):
        return CompileError(f"expr: the matrix entry {_short(node)}: {node.parent} is not in args (pass the "
                            "MatrixSymbol as an argument: an array of trailing shape "
                            f"{tuple(node.parent.shape)})")
    elif isinstance(node, sp.Indexed):
        if all(getattr(i, "is_Integer", False) for i in node.indices):
            return CompileError(f"expr: the indexed element {_short(node)}: {node.base} is not in args")
        return CompileError(f"expr: the indexed element {_short(node)}: an IndexedBase argument is read at "
                            "integer indices only (a symbolic index would be a gather; sum with Sum().doit())")
    elif isinstance(node, sp.MatrixSymbol):
        what = f"the matrix symbol {_short(node)}"
    else:
        what = f"{type(node).__name__} ({_short(node)})"
    return CompileError(f"expr: {what} is not supported; symcompile compiles: {SUPPORTED}")


def _kind(node: sp.Basic) -> str:
    """'number', 'bool', or raise: what a compound node is."""
    if isinstance(node, _WRITTEN_OUT):
        raise _WrittenOut(_short(node))
    if isinstance(node, (cf.isnan, cf.isinf)):
        return "bool"
    if isinstance(node, CarriedBase):  # a user's C function, a Sum's loop (symcompile/carried.py)
        if isinstance(node, CFunctionBase) and len(node.args) != type(node).arity:
            raise CompileError(f"expr: the C function {type(node).c_name} takes {type(node).arity} arguments, "
                               f"got {len(node.args)} ({_short(node)})")
        return "number"
    f = TABLE.get(type(node))
    if f is not None:
        if len(node.args) not in f.arity:
            arity = sorted(f.arity)
            counts = f"{arity[0]} to {arity[-1]}" if len(arity) > 2 and arity == list(range(arity[0], arity[-1] + 1)) \
                else " or ".join(map(str, arity))
            raise CompileError(f"expr: {f.name} takes {counts} arguments, got {len(node.args)} ({_short(node)})")
        return "number"
    if isinstance(node, (*_ARITHMETIC, sp.Piecewise, *_COMPLEX_PARTS)) or _numeric_ite(node):
        return "number"
    if isinstance(node, (*_RELATIONAL, *_LOGIC)):
        return "bool"
    raise _unsupported(node)


def _numeric_ite(node: sp.Basic) -> bool:
    """ITE(c, a, b) choosing between two symbols (numbers, as lambdify's select evaluates them), not between
    two conditions."""
    return isinstance(node, sp.ITE) and all(isinstance(a, sp.Symbol) for a in node.args[1:])


def _own_ops(node: sp.Basic) -> int:
    if isinstance(node, (sp.Add, sp.Mul, sp.And, sp.Or, sp.Max, sp.Min)):
        return len(node.args) - 1
    if isinstance(node, sp.Piecewise):
        return len(node.args)
    return 1


def inspect(args: object, expr: object, wrt: object = None, order: int = 1) -> Signature:
    """Check and digest a compile request (see the module docstring).

    Strings are sympified, as lambdify takes them; a DotProduct, or a Sum or Product with numeric
    bounds, met in the walk, is written out by its own `doit()` and the request checked again (what
    needs no rewrite pays nothing for it)."""
    args, expr = _from_string(args, "args"), _from_string(expr, "expr")
    try:
        return _inspect(args, expr, wrt, order)
    except _WrittenOut:
        pass
    try:
        return _inspect(args, written_out(expr), wrt, order)
    except _WrittenOut as left:
        raise CompileError(f"expr: {left} is left after doit(); only finite sums and products are "
                           "written out") from None


class _WrittenOut(Exception):
    """A node the front end writes out before compiling (`written_out`)."""


_WRITTEN_OUT = (DotProduct, sp.Sum, sp.Product)


def written_out(expr: object) -> object:
    """`expr` with every DotProduct, and every Sum and Product of numeric bounds, replaced by its doit(); a
    Sum or Product of symbolic bounds by loops in C (`_as_loops`)."""
    if isinstance(expr, (list, tuple)):
        return type(expr)(written_out(e) for e in expr)
    if isinstance(expr, dict):
        return {written_out(k): written_out(v) for k, v in expr.items()}
    if not isinstance(expr, (sp.Basic, sp.MatrixBase)):
        return expr

    def out(node: sp.Basic) -> sp.Basic:
        if isinstance(node, (sp.Sum, sp.Product)):
            own = {limit[0] for limit in node.limits}  # Sum(z, (y, 0, x), (x, 0, 10)): x is its own
            for limit in node.limits:
                for b in limit[1:]:
                    if b.is_number and not (b.is_finite and float(b).is_integer()):
                        raise CompileError(f"expr: a {type(node).__name__}'s bounds must be finite integers, got "
                                           f"{b} ({_short(node)})")
            if not all(b.free_symbols <= own for limit in node.limits for b in limit[1:]):
                return _as_loops(node)
        return node.doit()

    return expr.replace(lambda e: isinstance(e, _WRITTEN_OUT), out)


def _as_loops(node: sp.Basic) -> sp.Basic:
    """A Sum or Product of symbolic bounds as nested loops in C (carried.LoopBase), innermost limit first; the
    summand is checked now, as compile() checks any expression."""
    body = node.function
    for var, lo, hi in node.limits:
        if not isinstance(var, sp.Symbol):
            raise CompileError(f"expr: a {type(node).__name__}'s index must be a Symbol, got {var} ({_short(node)})")
        params = tuple(sorted(body.free_symbols - {var}, key=str))
        sig = _inspect([var, *params], body, None, 1)
        if any(sig.bools):
            raise CompileError(f"expr: a {type(node).__name__} of truth values ({_short(node)})")
        body = loop_function(type(node).__name__, body, var, params)(lo, hi, *params)
    return body


def _from_string(value: object, where: str) -> object:
    """A string as lambdify takes it: sympified ('x, y' a tuple of Symbols); anything else as it is."""
    if not isinstance(value, str):
        return value
    try:
        parsed = sp.sympify(value)
    except (sp.SympifyError, SyntaxError, TypeError) as err:
        raise CompileError(f"{where}: the string {value!r:.40} is not a SymPy expression ({err})") from None
    return tuple(parsed) if isinstance(parsed, sp.Tuple) else parsed


def _inspect(args: object, expr: object, wrt: object, order: int) -> Signature:
    roots, kind, shapes, structure = _roots(expr)
    arg_syms, names, layout, replace = read_args(args, roots)
    roots = tuple(replace.get(r, r) for r in roots)
    position = {a: n for n, a in enumerate(arg_syms)}
    wrt_idx: tuple[int, ...] = ()
    if wrt is not None:
        if isinstance(wrt, sp.Symbol) or isinstance(wrt, sp.Basic) and wrt in replace:
            wrt = (wrt,)
        if isinstance(wrt, (str, bytes)) or not isinstance(wrt, Sequence) or not wrt:
            raise CompileError(f"wrt: must be a non-empty sequence of Symbols from args, got {wrt!r:.40}")
        wrt = [replace.get(w, w) for w in wrt]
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
    imaginary = False
    stack: list[tuple[sp.Basic, bool]] = [(r, False) for r in reversed(roots)]
    while stack:
        node, ready = stack.pop()
        if node in digest:
            continue
        if not node.args:
            digest[node], is_bool[node] = _atom_digest(node, position)
            tree[node] = 0
            varies[node] = node in wrt_syms
            imaginary = imaginary or node is sp.I
            continue
        children = _children(node, replace)
        if not ready:
            what = _kind(node)  # refuse early, before descending
            stack.append((node, True))
            stack.extend((c, False) for c in reversed(children) if c not in digest)
            continue
        what = _kind(node)
        h = hashlib.blake2b(type(node).__name__.encode(), digest_size=16)
        h.update(getattr(type(node), "c_source", "").encode())  # a user's C function: its text is its identity
        for c in children:
            h.update(digest[c])
        digest[node], is_bool[node] = h.digest(), what == "bool"
        tree[node] = _own_ops(node) + sum(tree[c] for c in children)
        _check_operands(node, children, is_bool, position)
        if needs_scipy is None and type(node) in TABLE and mathfunctions.uses_scipy(type(node), len(node.args)):
            needs_scipy = node
            if not mathfunctions.scipy_available():
                raise CompileError(f"expr: {type(node).__name__} is computed by scipy.special's own C functions, "
                                   f"and scipy is not installed: {SCIPY_EXTRA}")
        imaginary = imaginary or isinstance(node, _COMPLEX_PARTS)
        varies[node] = any(varies[c] for c in children)
        if varies[node] and isinstance(node, CarriedBase):
            raise CompileError(f"wrt: {type(node).c_name} ({_short(node)}) has no derivative symcompile forms (a "
                               "user's C function, or a Sum's loop); compile it without wrt=")
        if varies[node] and type(node) in TABLE:
            _check_derivative(node, tuple(varies[c] for c in children))
    bools, start = [], 0
    for n, shape in enumerate(shapes):
        kinds = {is_bool[r] for r in roots[start:start + math.prod(shape)]}
        if len(kinds) > 1:
            raise CompileError(f"expr{'' if kind != 'list' else f'[{n}]'}: a Matrix must hold numbers only or "
                               "truth values only, not both")
        bools.append(kinds.pop())
        start += math.prod(shape)
    if type(order) is not int or order not in (1, 2):
        raise CompileError(f"order: must be 1 (jacobians) or 2 (jacobians and Hessians), got {order!r:.40}")
    if order == 2 and not wrt_idx:
        raise CompileError("order: 2 needs wrt= (the symbols to differentiate by)")
    if wrt_idx and any(bools):
        raise CompileError("wrt: truth values have no derivatives; compile the conditions without wrt=")
    if wrt_idx and imaginary:
        raise CompileError("wrt: derivatives of complex values (I, re, im, arg, conjugate) are not formed; compile "
                           "without wrt= (docs/compile.md, \"Complex numbers\")")
    second = " order 2" if order == 2 else ""  # (order 1 keeps the digests, and so the cached C, it had)
    top = hashlib.sha256(f"{kind} {shapes} {len(arg_syms)} wrt {wrt_idx}{second}".encode())
    for r in roots:
        top.update(digest[r])
    return Signature(arg_syms, roots, kind, shapes, tuple(bools), wrt_idx, top.hexdigest()[:32],
                     tuple(tree[r] for r in roots), len(digest),
                     () if uses_flat_layout(layout) else layout, structure, replace, names, order, imaginary)


def _check_derivative(node: sp.Basic, varying: tuple[bool, ...]) -> None:
    """A function of arguments that vary with `wrt` has a derivative rule for them (and what it needs)."""
    why = mathfunctions.missing_derivative(type(node), varying)
    if why:
        raise CompileError(f"wrt: {why} ({_short(node)}); compile it without wrt=, or keep that argument free "
                           "of the wrt symbols")
    if mathfunctions.derivative_uses_scipy(type(node), len(varying)) and not mathfunctions.scipy_available():
        raise CompileError(f"wrt: the derivative of {type(node).__name__} is computed by scipy.special's own C "
                           f"functions, and scipy is not installed: {SCIPY_EXTRA}")


def _check_operands(node: sp.Basic, children: tuple[sp.Basic, ...], is_bool: dict[sp.Basic, bool],
                    position: dict[sp.Symbol, int]) -> None:
    """Truth values where logic needs them (an argument may stand there: nonzero is true, as numpy's
    logical_and takes it), numbers everywhere else."""
    if isinstance(node, _LOGIC):
        bad = [c for c in children if not is_bool[c] and c not in position]
    elif isinstance(node, sp.Piecewise):
        bad = [c for n, c in enumerate(children)
               if is_bool[c] != (n % 2 == 1) and not (n % 2 == 1 and c in position)]
    else:
        bad = [c for c in children if is_bool[c]]
    if bad:
        raise CompileError(f"expr: {_short(node)} mixes truth values and numbers ({_short(bad[0])}); "
                           "use Piecewise to turn a condition into a number")
