"""The sympy half of `gradients/kernels.py`: the three derivative kernels as IR, and their C.

Imported only when a kernel's C is not cached yet.  Every kernel starts from
`derive_kernel(variant)`, the plain scene kernel's derivation, and goes through
the one pipeline (`passes/pipeline.py`) with the gradient options: the scene's
passes, with forward-mode tangents after the joint cse (the values stay as the
plain kernel computes them, bit for bit) — the pipeline `compile(…, wrt=…)`
runs too, with its own options.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import sympy as sp
from sympy.core.relational import GreaterThan, LessThan, Relational, StrictGreaterThan, StrictLessThan

from symcompile.derive.chambers import derive_kernel
from symcompile.emit.emitter import emit_c
from symcompile.ir import Kernel, Output
from symcompile.passes import pipeline
from symcompile.passes.hoist import loop_levels
from symcompile.variant import Variant

# the continuous sample coordinates of a probe (the grid's column and row, made real) and the grid's size
U, V, FINE_W, FINE_H, ATOM = (sp.Symbol(n) for n in ("probe_u", "probe_v", "fine_W", "fine_H", "probe_atom"))
# g (the comparison holds iff g > 0, or g >= 0), strict, origins ('level:field'), the parameters g depends on
Atom = tuple[sp.Basic, bool, set[str], set[str]]


def _named(kernel: Kernel, name: str) -> sp.Symbol:
    for a in kernel.assignments:
        if str(a.lhs) == name:
            return a.lhs
    raise RuntimeError(f"the derivation has no value {name!r}: gradients/derivation.py is out of step with it")


def _code(kernel: Kernel, tag: str) -> sp.Basic:
    """docs/scene.md §7's chamber code of a level, from the derivation's named truth values (as `chambers.code`)."""
    bit = lambda cond: sp.Piecewise((1, cond), (0, True))  # noqa: E731
    sel = [_named(kernel, f"{tag}_sel{c}") for c in "ABF"]
    hit, pos = _named(kernel, f"{tag}_hit"), _named(kernel, f"{tag}_pos")
    lit = [_named(kernel, f"{tag}_L{k}_lit") for k in range(2)]
    surf = sp.Piecewise((1, sel[0]), (2, sel[1]), (3, sel[2]), (0, True))
    return surf + 4 * bit(sp.And(hit, lit[0])) + 8 * bit(sp.And(hit, lit[1])) + 16 * bit(sp.And(sel[2], pos))


def derived(variant: Variant, prune: bool = True) -> Kernel:
    """The scene's derivation with the second bounce's code as an extra (optional) output.

    The boundary term's kernels take it unpruned (`prune=False`): there the
    checker keeps its sines, whose product is the continuous g whose zeros the
    boundary term finds; pruned, only their signs are there.
    """
    k = derive_kernel(variant, prune=prune)
    r2 = _code(k, "r2") if variant.depth >= 2 else sp.Integer(0)
    return dataclasses.replace(k, outputs=[*k.outputs, Output("r2code", (r2,), "u8", optional=True)])


def grid(variant: Variant, names: Sequence[str]) -> Kernel:
    """The pixel loop with d radiance / d(names) as output `radiance_grad` (3·k values, k fastest)."""
    keep = ("radiance", "pcode", "rcode", "t", "r2code")
    return pipeline.run(derived(variant), pipeline.gradient([sp.Symbol(n) for n in names], "radiance", keep))


def _atom(rel: Relational) -> tuple[sp.Basic, bool]:
    """g with the comparison true iff g > 0 (strict) or g >= 0."""
    if isinstance(rel, (StrictLessThan, LessThan)):
        return rel.rhs - rel.lhs, isinstance(rel, StrictLessThan)
    if isinstance(rel, (StrictGreaterThan, GreaterThan)):
        return rel.lhs - rel.rhs, isinstance(rel, StrictGreaterThan)
    raise RuntimeError(f"unexpected comparison in the chamber selection: {rel}")


def _probe_base(variant: Variant, arrays: Sequence[sp.Symbol]) -> tuple[Kernel, list[Atom]]:
    """The derivation at continuous sample coordinates, and the atoms that vary with the sample."""
    k = derived(variant, prune=False)
    loop = k.loop
    swap = {loop["col"]: U, loop["row"]: V, loop["n_cols"]: FINE_W, loop["n_rows"]: FINE_H}
    assignments = [dataclasses.replace(a, rhs=a.rhs.xreplace(swap)) for a in k.assignments]
    outputs = [dataclasses.replace(o, values=tuple(sp.sympify(v).xreplace(swap) for v in o.values))
               for o in k.outputs]
    probe = dataclasses.replace(k, name=f"{k.name}_probe", params=[*k.params, FINE_W, FINE_H], loop={},
                                assignments=assignments, outputs=outputs,
                                arrays=[(s, 2) for s in (U, V, *arrays)])
    level = loop_levels(probe)
    params = set(k.params)
    depends: dict[sp.Symbol, frozenset[sp.Symbol]] = {}  # the scene parameters each value depends on
    for a in probe.assignments:
        depends[a.lhs] = frozenset().union(*(depends.get(x, {x} & params) for x in a.rhs.free_symbols))
    atoms: dict[sp.Basic, tuple[sp.Basic, bool, set[str], set[str]]] = {}
    for a in probe.assignments:
        for rel in sorted(a.rhs.atoms(Relational), key=sp.default_sort_key):
            g, strict = _atom(rel)
            if max((level.get(s, 0) for s in g.free_symbols), default=0) < 2:
                continue
            key = g if g in atoms or -g not in atoms else -g  # g and −g have one zero set (t_A < t_B, t_B <= t_A)
            atom = atoms.setdefault(key, (g, strict, set(), set()))
            atom[2].add(_origin(a.lhs, a.is_bool))
            atom[3].update(str(x) for x in frozenset().union(*(depends.get(x, {x} & params) for x in g.free_symbols)))
    return probe, list(atoms.values())


def _origin(name: sp.Symbol, is_bool: bool) -> str:
    """'level:field' of the value an atom decides: the code bits it can flip (docs/scene.md §7), or 'none'.

    The level is the derivation's tag (p, r1, r2); the field is a light's lit bit
    (`…_L0_…`), the checker bit (`…_pos`) or the surface selection — or
    'none' for a comparison inside a real value (a highlight's cut-off, the
    hack's choice of root), which flips no code.
    """
    text = str(name)
    tag = text.split("_", 1)[0]
    if not is_bool:
        return f"{tag}:none"
    for k in range(2):
        if f"_L{k}_" in text:
            return f"{tag}:lit{k}"
    return f"{tag}:checker" if text.endswith("_pos") else f"{tag}:surface"


def probe(variant: Variant) -> tuple[Kernel, list[Atom]]:
    """Radiance, the three codes and every atom's g at given (u, v)."""
    k, atoms = _probe_base(variant, ())
    values = {o.name: o for o in k.outputs}
    codes = (*values["pcode"].values, *values["rcode"].values, *values["r2code"].values)
    k = dataclasses.replace(k, outputs=[values["radiance"], Output("codes", codes, "u8"),
                                        Output("atoms", tuple(g for g, *_ in atoms))])
    return pipeline.run(k, pipeline.PROBE), atoms


def velocity(variant: Variant, names: Sequence[str]) -> tuple[Kernel, list[Atom]]:
    """Atom number `probe_atom` (an array) at (u, v): its g and dg/d(u, v, names)."""
    k, atoms = _probe_base(variant, (ATOM,))
    chosen = sp.Piecewise(*((g, ATOM < n + sp.Rational(1, 2)) for n, (g, *_) in enumerate(atoms[:-1])),
                          (atoms[-1][0], True))
    k = dataclasses.replace(k, outputs=[Output("g", (chosen,))])
    wrt = [U, V, *(sp.Symbol(n) for n in names)]
    return pipeline.run(k, pipeline.gradient(wrt, "g", ("g",), guards=False)), atoms


def build(kind: str, variant: Variant, names: Sequence[str]) -> tuple[Kernel, list[tuple[str, bool, list, list]]]:
    if kind == "grid":
        return grid(variant, names), []
    kernel, atoms = probe(variant) if kind == "probe" else velocity(variant, names)
    return kernel, [(str(g), strict, sorted(origins), sorted(deps)) for g, strict, origins, deps in atoms]


def emit(kernel: Kernel, kind: str, variant: Variant, names: Sequence[str]) -> str:
    about = {"grid": "the pixel loop with d radiance / d parameters",
             "probe": "radiance, chamber codes and selection atoms at given sample coordinates",
             "velocity": "one selection atom and its derivatives at given sample coordinates"}[kind]
    return emit_c(kernel, [f"symcompile gradient kernel {variant.name} ({kind}) — generated, do not edit.",
                           about, f"with respect to: {', '.join(names) or '-'}"])
