"""Cell 2, the composition census: substitution measured, and what cse claws back."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import sympy as sp

from symcompile.derive.chambers import derive_kernel
from symcompile.derive.geometry import add, dot, raw_sqrt, reflect, scale, sphere_roots, sub
from symcompile.emit.scene_kernel import emit_c
from symcompile.ir import Builder
from symcompile.jit import store
from symcompile.jit.build import compile_seconds
from symcompile.jit.scene_kernels import SCENE
from symcompile.lab import figures
from symcompile.lab.common import Result
from symcompile.passes import pipeline
from symcompile.passes.cse import census as op_census
from symcompile.variant import Variant, all_variants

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


def _figure(out: Path, numbers: dict) -> str:
    variants = numbers["variants"]
    timed = all("compile_s" in v for v in variants)
    fig, axes = figures.figure(
        "Cell 2 — the composition census",
        "Left: operations of every kernel variant against its bounce depth, counted as the composed tree "
        "(every named stage substituted back) and as the DAG left after value numbering and joint cse; one "
        "line per model × selftest × assembly. Middle: the reflected discriminant of Cell 2, as composed"
        + (" and after sympy.expand" if "disc_expanded_ops" in numbers else "") + ", before and after cse."
        + (" Right: seconds to derive, cse and compile each variant." if timed else ""), 1, 3 if timed else 2)
    ax = axes[0, 0]
    figures.log_axes(ax, "kernel ops vs depth", "bounce depth", "ops", x=False)
    for combo in sorted({(v["model"], v["selftest"], v["assembly"]) for v in variants}):
        line = sorted((v["depth"], v["tree_ops"], v["dag_ops_cse"]) for v in variants
                      if (v["model"], v["selftest"], v["assembly"]) == combo)
        style = "-" if combo[2] == "regularized" else "--"
        depths = [d for d, _, _ in line]
        ax.plot(depths, [t for _, t, _ in line], style, color="tab:blue", alpha=0.5, marker="o", ms=3)
        ax.plot(depths, [g for _, _, g in line], style, color="tab:orange", alpha=0.5, marker="o", ms=3)
    ax.set_xticks(sorted({v["depth"] for v in variants}))
    from matplotlib.lines import Line2D

    ax.legend(handles=[Line2D([], [], color="tab:blue", label="tree (composed)"),
                       Line2D([], [], color="tab:orange", label="DAG (value numbering + cse)"),
                       Line2D([], [], color="k", label="regularized assembly"),
                       Line2D([], [], color="k", ls="--", label="raw assembly")], fontsize=7, loc="center right")
    names, values = ["composed", "composed, cse"], [numbers["disc_composed_ops"], numbers["disc_composed_cse_ops"]]
    if "disc_expanded_ops" in numbers:
        names += ["expanded", "expanded, cse"]
        values += [numbers["disc_expanded_ops"], numbers["disc_expanded_cse_ops"]]
    figures.bars(axes[0, 1], names, values, "reflected discriminant vs B", "ops",
                 colours=["tab:blue", "tab:orange"] * 2)
    if timed:
        ax = axes[0, 2]
        figures.log_axes(ax, "front-end and compile time", "DAG ops (cse)", "seconds")
        for key, colour in (("derive_s", "tab:green"), ("cse_s", "tab:purple"), ("compile_s", "tab:red")):
            ax.scatter([v["dag_ops_cse"] for v in variants], [v[key] for v in variants], s=10, color=colour,
                       label=key.removesuffix("_s"))
        ax.legend(fontsize=7)
    return figures.save(fig, out / "census.png")


def run(out: Path, size: int = DEFAULT_SIZE, expand: bool = True, time_compiles: bool = True,
        variants: list[Variant] | None = None) -> Result:
    """`expand=False` skips sympy.expand (about 25 s); `time_compiles=False` skips the uncached
    compiles; `variants` (default: the 36 point-sampled ones) limits the kernels counted."""
    figures.require()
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

    counted, variants, sources, rows = variants or [v for v in all_variants() if v.filter is None], [], [], []
    fingerprint = store.fingerprint(SCENE)
    for v in counted:
        trace = pipeline.Trace()
        t0 = time.perf_counter()
        optimised = pipeline.run(derive_kernel(v), pipeline.SCENE, trace)
        t2 = time.perf_counter()
        kernel, t1 = trace.after["dead code"]  # the derivation's named values, before numbering and cse
        sources.append((v.name, emit_c(optimised, v, fingerprint)))
        before, after = op_census(kernel), op_census(optimised)
        variants.append({"variant": v.name, "model": v.model, "selftest": v.selftest, "depth": v.depth,
                         "assembly": v.assembly, "tree_ops": after.tree_ops, "dag_ops_named": before.dag_ops,
                         "dag_ops_cse": after.dag_ops, "assignments": after.assignments,
                         "derive_s": t1 - t0, "cse_s": t2 - t1})

    if time_compiles:
        with ThreadPoolExecutor(2) as pool:  # two compilers at once, each timed on its own
            for entry, seconds in zip(variants, pool.map(lambda item: compile_seconds(*item), sources)):
                entry["compile_s"] = seconds
    for entry in variants:
        rows.append([entry["variant"], entry["tree_ops"], entry["dag_ops_named"], entry["dag_ops_cse"],
                     entry["tree_ops"] / entry["dag_ops_cse"], entry["derive_s"], entry["cse_s"],
                     entry.get("compile_s", "not timed")])
    numbers["variants"] = variants
    figure = _figure(out, numbers)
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
    return Result("census", "Cell 2 — composition census", headers, rows, numbers, [figure], findings)
