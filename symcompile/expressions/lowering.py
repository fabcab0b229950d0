"""`lower`: a checked signature's expressions rebuilt as the IR of shallow named assignments.

Every distinct node becomes one assignment over named operands (`v0 = in0*in1`, …), equal nodes merged
as they go (value numbering by construction); very wide sums and products are split into partial sums;
the functions C lacks are rewritten by the one table (symcompile/mathfunctions.py) into those it has.
The walk is an explicit stack, as `front.inspect`'s: no recursion limit.
"""

from __future__ import annotations

import math

import sympy as sp
from sympy.codegen import cfunctions as cf

from symcompile import mathfunctions
from symcompile.expressions.front import _LOGIC, _RELATIONAL, TABLE, WIDEST, Signature, _children, _numeric_ite
from symcompile.ir import Assignment, Kernel, Output

__all__ = ["lower"]


class _Lowering:
    """Rebuilds nodes as shallow assignments over operands, merging equal ones."""

    def __init__(self, inputs: tuple[sp.Symbol, ...]):
        self.inputs = inputs
        self.input_set = set(inputs)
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
        if isinstance(node, sp.Xor):  # (a ∧ ¬b) ∨ (¬a ∧ b), folded from the left: what the printers have
            ops = list(map(self.truth, ops))
            acc = ops[0]
            for b in ops[1:]:
                keep_a = self.name(sp.And(acc, self.name(sp.Not(b, evaluate=False), True), evaluate=False), True)
                keep_b = self.name(sp.And(self.name(sp.Not(acc, evaluate=False), True), b, evaluate=False), True)
                acc = self.name(sp.Or(keep_a, keep_b, evaluate=False), True)
            return acc
        if isinstance(node, (cf.isnan, cf.isinf)):  # kept as they are: `x != x` is what SymPy folds to false
            return self.name(f(ops[0]), True)
        if _numeric_ite(node):  # lambdify's select([c], [a], default=b) of numbers: a Piecewise
            return self.piecewise([ops[1], ops[0], ops[2], sp.true])
        if isinstance(node, sp.ITE):  # lambdify's select([c, True], [a, b]): a where c holds, else b
            c, a, b = map(self.truth, ops)
            return self.expr(sp.Or(sp.And(c, a, evaluate=False), sp.And(sp.Not(c, evaluate=False), b, evaluate=False),
                                   evaluate=False))
        if isinstance(node, _LOGIC):
            return self.name(f(*map(self.truth, ops), evaluate=False), True)
        return self.name(f(*ops, evaluate=False))

    def truth(self, operand: sp.Basic) -> sp.Basic:
        """An argument where a truth value stands: true where nonzero (a bool array's True is 1.0)."""
        return self.name(sp.Ne(operand, 0, evaluate=False), True) if operand in self.input_set else operand

    def expr(self, expr: sp.Basic) -> sp.Basic:
        """A small expression over operands (a function's rewrite, symcompile/mathfunctions.py), lowered."""
        if not expr.args:
            return expr
        return self.node(expr, [self.expr(c) for c in _children(expr, {})])

    def piecewise(self, ops: list[sp.Basic]) -> sp.Basic:
        pairs = []
        for value, cond in zip(ops[::2], map(self.truth, ops[1::2])):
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
        children = _children(node, sig.replace)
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
