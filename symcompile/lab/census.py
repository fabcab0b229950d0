"""Cell 2, the composition census: substitution measured, and what cse claws back."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import sympy as sp

from symcompile.derive.chambers import derive_kernel
from symcompile.derive.geometry import add, dot, raw_sqrt, reflect, scale, sphere_roots, sub
from symcompile.emit.abi import front_end_fingerprint
from symcompile.emit.kernel import emit_c, optimise
from symcompile.ir import Builder
from symcompile.jit.build import compile_seconds
from symcompile.lab.common import Result
from symcompile.passes.cse import census as op_census
from symcompile.passes.cse import eliminate_dead
from symcompile.variant import all_variants

DEFAULT_SIZE = 0  # no image


def _composed_reflection() -> tuple[list[sp.Basic], sp.Basic]:
    """Cell 2's objects, composed: D' at a primary hit on A, and the reflected disc vs B."""
    b = Builder()
    x, y = sp.symbols("x y", real=True)
    R, e = sp.symbols("R e", positive=True)
    centre_b = sp.symbols("b_x b_y b_z", real=True)
    R2 = sp.Symbol("R_2", positive=True)
    eye, d = (0, 0, e), (x, y, -e)
    roots = sphere_roots(b, "A", eye, d, (0, 0, 0), R, raw_sqrt)
    point = add(eye, scale(roots.near, d))
    normal = scale(1 / R, point)
    d_refl = reflect(d, normal)
    oc = sub(point, centre_b)
    disc = dot(oc, d_refl) ** 2 - dot(d_refl, d_refl) * (dot(oc, oc) - R2**2)

    def compose(expr: sp.Basic) -> sp.Basic:
        for a in reversed(b.assignments):  # substitute the named stages back: the tree
            expr = expr.xreplace({a.lhs: a.rhs})
        return expr

    return [compose(c) for c in d_refl], compose(disc)


def _cse_ops(expr: sp.Basic) -> tuple[int, int]:
    subs, reduced = sp.cse([expr])
    return len(subs), int(sum(sp.count_ops(v) for _, v in subs) + sp.count_ops(reduced[0]))


def run(out: Path, size: int = DEFAULT_SIZE, expand: bool = True) -> Result:
    d_refl, disc = _composed_reflection()
    ops_d = [int(sp.count_ops(c)) for c in d_refl]
    ops_disc = int(sp.count_ops(disc))
    n_sub, ops_cse = _cse_ops(disc)
    numbers = {"D_prime_ops": ops_d, "disc_composed_ops": ops_disc,
               "disc_composed_cse_ops": ops_cse, "disc_composed_cse_subexpressions": n_sub}
    if expand:
        t = time.perf_counter()
        expanded = sp.expand(disc)
        numbers["expand_seconds"] = time.perf_counter() - t
        numbers["disc_expanded_ops"] = int(sp.count_ops(expanded))
        t = time.perf_counter()
        n_sub_e, ops_cse_e = _cse_ops(expanded)
        numbers["disc_expanded_cse_seconds"] = time.perf_counter() - t
        numbers["disc_expanded_cse_ops"] = ops_cse_e
        numbers["disc_expanded_cse_subexpressions"] = n_sub_e
        numbers["compression_expanded"] = numbers["disc_expanded_ops"] / ops_cse_e
    numbers["compression_composed"] = ops_disc / ops_cse

    variants, sources, rows = [], [], []
    fingerprint = front_end_fingerprint()
    for v in all_variants():
        t0 = time.perf_counter()
        kernel = eliminate_dead(derive_kernel(v))
        t1 = time.perf_counter()
        optimised = optimise(kernel)
        t2 = time.perf_counter()
        sources.append((v.name, emit_c(optimised, v, fingerprint)))
        before, after = op_census(kernel), op_census(optimised)
        variants.append({"variant": v.name, "tree_ops": after.tree_ops, "dag_ops_named": before.dag_ops,
                         "dag_ops_cse": after.dag_ops, "assignments": after.assignments,
                         "derive_s": t1 - t0, "cse_s": t2 - t1})

    with ThreadPoolExecutor(2) as pool:  # two compilers at once, each timed on its own
        for entry, seconds in zip(variants, pool.map(lambda item: compile_seconds(*item), sources)):
            entry["compile_s"] = seconds
    for entry in variants:
        rows.append([entry["variant"], entry["tree_ops"], entry["dag_ops_named"], entry["dag_ops_cse"],
                     entry["tree_ops"] / entry["dag_ops_cse"], entry["derive_s"], entry["cse_s"],
                     entry["compile_s"]])
    numbers["variants"] = variants
    findings = [
        f"D' at a primary hit on A costs {ops_d} ops per component when composed.",
        f"The reflected discriminant against B is {ops_disc} ops as composed; cse hoists {n_sub} "
        f"subexpressions and leaves {ops_cse} ops ({numbers['compression_composed']:.1f}x).",
    ]
    if expand:
        findings.append(
            f"After expand (as the chapter does) it is {numbers['disc_expanded_ops']} ops "
            f"({numbers['expand_seconds']:.1f} s to expand); cse of the expanded form leaves "
            f"{numbers['disc_expanded_cse_ops']} ops with {numbers['disc_expanded_cse_subexpressions']} "
            f"hoisted ({numbers['compression_expanded']:.1f}x) — expanding destroys the shared structure "
            f"that composition had.")
    headers = ["variant", "tree ops", "DAG ops (named)", "DAG ops (cse)", "tree/DAG",
               "derive s", "cse s", "compile s"]
    return Result("census", "Cell 2 — composition census", headers, rows, numbers, [], findings)
