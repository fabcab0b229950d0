"""lambdify's calling conventions, read into flat inputs, a layout for the call and an output structure.

A kernel takes a flat row of scalar inputs and writes a flat list of outputs.
What a user passes is richer — nested sequences of symbols, matrix symbols,
indexed bases, function applications — and so is what they ask for (nested
lists and tuples of expressions and matrices).  This module reads both sides:

- `read_args` turns `args` into the kernel's inputs (Symbols, a Dummy standing
  for each f(t), Derivative, matrix entry or indexed element), a *layout* the
  call flattens its values by (`function/arguments.py::flatten`), and the
  substitutions to make in the expressions;
- `read_outputs` turns `expr` into its leaves (an expression or a Matrix each:
  one output array) and a *structure* the result is packed by — lambdify's
  containers: a list for a list, a tuple for a tuple, nested as given.

A layout is a tuple of one entry per positional parameter, each of them
`("s", k)` (input k), `("n", (entries…), name)` (a sequence unpacked: a list or
tuple of that length, or an array along its first axis, as Python unpacks it),
`("m", (m, n), (k…), name)` (a matrix: an array whose trailing shape is (m, n),
or, without a batch, m·n values in a row: lambdify's flat sequence; k = -1
marks an entry no expression reads) or `("i", rank, ((index, k)…), shape, name)`
(an indexed base: an array whose trailing `rank` axes are indexed).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.matrices.expressions.matexpr import MatrixElement

from symcompile.expressions.errors import CompileError


def _is_function_arg(a: object) -> bool:
    return isinstance(a, (AppliedUndef, sp.Derivative))


def read_args(args: object, expr: object) -> tuple[tuple[sp.Symbol, ...], tuple[str, ...], tuple,
                                                  dict[sp.Basic, sp.Basic]]:
    """(inputs, their names in errors, layout, substitutions) of `args` (see the module docstring)."""
    inputs: list[sp.Symbol] = []
    names: list[str] = []
    subs: dict[sp.Basic, sp.Basic] = {}
    seen: dict[sp.Basic, str] = {}
    indexed: dict[sp.IndexedBase, set[sp.Indexed]] | None = None  # read only if an IndexedBase is an argument

    def leaf(sym: sp.Symbol, where: str) -> int:
        if sym in seen:
            raise CompileError(f"{where}: {sym} appears twice (also as {seen[sym]}); every argument must be distinct")
        seen[sym] = where
        inputs.append(sym)
        names.append(str(sym))
        return len(inputs) - 1

    def stand_in(node: sp.Basic, where: str) -> int:
        """A Dummy for what is not a Symbol (f(t), a Derivative, a matrix entry), substituted in the expressions."""
        if node in seen:
            raise CompileError(f"{where}: {node} appears twice (also as {seen[node]}); every argument must be distinct")
        seen[node] = where
        dummy = sp.Dummy(_dummy_name(node))
        subs[node] = dummy
        inputs.append(dummy)
        names.append(f"{where} ({node})" if isinstance(node, (MatrixElement, sp.Indexed)) else str(node))
        return len(inputs) - 1

    def entry(a: object, where: str) -> tuple:
        if isinstance(a, sp.Symbol):
            return ("s", leaf(a, where))
        if _is_function_arg(a):
            return ("s", stand_in(a, where))
        if isinstance(a, sp.MatrixSymbol):
            m, n = a.shape
            if not (m.is_Integer and n.is_Integer):
                raise CompileError(f"{where}: the MatrixSymbol {a} has a symbolic shape {a.shape}; give it integers")
            ks = tuple(stand_in(a[i, j], f"{where}[{i}, {j}]") for i in range(int(m)) for j in range(int(n)))
            return ("m", (int(m), int(n)), ks, str(a))
        if isinstance(a, sp.MatrixBase):
            ks = []
            for i in range(a.rows):
                for j in range(a.cols):
                    e = a[i, j]
                    if isinstance(e, sp.Symbol):
                        ks.append(leaf(e, f"{where}[{i}, {j}]"))
                    elif _is_function_arg(e):
                        ks.append(stand_in(e, f"{where}[{i}, {j}]"))
                    else:
                        raise CompileError(f"{where}[{i}, {j}]: a Matrix argument must hold Symbols, got "
                                        f"{type(e).__name__} {e!s:.40}")
            return ("m", tuple(a.shape), tuple(ks), "Matrix")
        if isinstance(a, sp.IndexedBase):
            nonlocal indexed
            if indexed is None:
                indexed = _indexed_elements(expr)
            elements = sorted(indexed.get(a, ()), key=lambda e: tuple(int(i) for i in e.indices))
            ranks = {len(e.indices) for e in elements}
            if len(ranks) > 1:
                raise CompileError(f"{where}: the IndexedBase {a} is indexed with {sorted(ranks)} indices; "
                                   "use one rank")
            rank = ranks.pop() if ranks else 1
            shape = tuple(int(d) for d in a.shape) if a.shape is not None and all(
                getattr(d, "is_Integer", False) for d in a.shape) else None
            pairs = tuple((tuple(int(i) for i in e.indices), stand_in(e, f"{where}{list(e.indices)}"))
                          for e in elements)
            return ("i", rank, pairs, shape, str(a.label))
        if isinstance(a, (list, tuple)):
            return ("n", tuple(entry(b, f"{where}[{n}]") for n, b in enumerate(a)), where)
        if isinstance(a, sp.Indexed) or isinstance(a, sp.AtomicExpr) and getattr(a, "is_symbol", False) \
                and a.args:  # an Indexed element; a symbol-like atom with arguments (sympy.vector's BaseScalar)
            return ("s", stand_in(a, where))
        raise CompileError(f"{where}: must be a Symbol, a nested list/tuple of them, a MatrixSymbol, a Matrix of "
                        f"Symbols, an IndexedBase, a function application f(t) or a Derivative; got "
                        f"{type(a).__name__} {a!s:.40}")

    if isinstance(args, (sp.Symbol, sp.MatrixSymbol, sp.IndexedBase)) or _is_function_arg(args):
        layout = (entry(args, "args"),)  # lambdify(x, expr): one parameter, called f(value)
    elif isinstance(args, sp.MatrixBase):  # lambdify iterates a Matrix of args: one parameter per entry
        layout = tuple(entry(a, f"args[{n}]") for n, a in enumerate(args))
    elif isinstance(args, (str, bytes)) or not isinstance(args, Sequence):
        raise CompileError(f"args: must be a sympy Symbol or a sequence of them, got {type(args).__name__}")
    else:
        layout = tuple(entry(a, f"args[{n}]") for n, a in enumerate(args))
    return tuple(inputs), tuple(names), layout, subs


def _dummy_name(node: sp.Basic) -> str:
    text = "".join(c if c.isalnum() else "_" for c in str(node))[:24]
    return f"arg_{text}"


def _indexed_elements(expr: object) -> dict[sp.IndexedBase, set[sp.Indexed]]:
    """Every Indexed element with integer indices in the expressions, by base (the ones an IndexedBase argument
    is read at); a symbolic index is refused where the expressions are checked."""
    found: dict[sp.IndexedBase, set[sp.Indexed]] = {}
    for root in _leaves_of(expr):
        for e in root.atoms(sp.Indexed) if isinstance(root, sp.Basic) else ():
            if all(getattr(i, "is_Integer", False) for i in e.indices):
                found.setdefault(e.base, set()).add(e)
    return found


def _leaves_of(expr: object) -> list:
    if isinstance(expr, (list, tuple)):
        return [leaf for e in expr for leaf in _leaves_of(e)]
    if isinstance(expr, dict):
        return [leaf for kv in expr.items() for e in kv for leaf in _leaves_of(e)]
    return [expr]


def uses_flat_layout(layout: tuple) -> bool:
    """Whether every parameter is one scalar input, in order (the call passes its values through as they are)."""
    return all(e[0] == "s" and e[1] == n for n, e in enumerate(layout))


def explicit(value: object) -> object:
    """A matrix expression (X*Y, X.T, X**-1 of MatrixSymbols) as the explicit Matrix of its entries."""
    if isinstance(value, sp.MatrixExpr) and not isinstance(value, sp.MatrixBase):
        try:
            return value.as_explicit()
        except (ValueError, TypeError, AttributeError, NotImplementedError) as err:
            raise CompileError(f"the matrix expression {type(value).__name__} ({value!s:.40}) has no explicit "
                            f"entries ({err})") from None
    return value


def read_outputs(expr: object) -> tuple[list, object]:
    """(leaves, structure) of `expr`: each leaf an expression or Matrix; the structure an int (that leaf), or
    ("list" | "tuple", (structures…)), or ("dict", (key, value, key, value, … structures))."""
    leaves: list = []

    def walk(value: object) -> object:
        if isinstance(value, (list, tuple)):
            return ("list" if isinstance(value, list) else "tuple", tuple(walk(v) for v in value))
        if isinstance(value, dict):  # lambdify evaluates the keys too: {f(x): x} at 3 is {103: 3}
            return ("dict", tuple(walk(v) for kv in value.items() for v in kv))
        leaves.append(explicit(value))
        return len(leaves) - 1

    structure = walk(expr)
    return leaves, structure


def pack(structure: object, values: Sequence) -> object:
    """The result in `structure`'s containers (`read_outputs`), from the flat list of output values."""
    if isinstance(structure, int):
        return values[structure]
    kind, parts = structure
    packed = [pack(p, values) for p in parts]
    if kind == "dict":
        try:
            return dict(zip(packed[::2], packed[1::2]))
        except TypeError:
            raise ValueError("the result is a dict: its keys must be numbers, so call it with numbers, not "
                             "arrays (as lambdify's dict)") from None
    return packed if kind == "list" else tuple(packed)


def unpack(structure: object, value: object, where: str = "out") -> list:
    """`out=` given in `structure`'s nesting (lists and tuples alike) as the flat list of its arrays."""
    if isinstance(structure, int):
        return [value]
    kind, parts = structure
    if kind == "dict":
        raise ValueError(f"{where}: not taken for a dict result (its keys are computed values)")
    if not isinstance(value, (tuple, list)) or len(value) != len(parts):
        raise ValueError(f"{where}: must be a tuple of {len(parts)} arrays (or sequences of them), one per "
                         "expression, as the call returns")
    return [a for n, (p, v) in enumerate(zip(parts, value)) for a in unpack(p, v, f"{where}[{n}]")]
