"""The one optimisation pipeline (passes/pipeline.py): one order, the callers' options."""

from __future__ import annotations

import sympy as sp

from symcompile.ir import Assignment, Kernel, Output
from symcompile.passes import pipeline

a, b, t, u, v, w = sp.symbols("a b t u v w")


def _kernel() -> Kernel:
    """u = a·b twice under two names, a dead value, and a guarded per-element value."""
    flag = sp.Symbol("flag")
    assignments = [Assignment(u, a * b), Assignment(v, a * b), Assignment(sp.Symbol("dead"), sp.sin(a)),
                   Assignment(flag, t > 0, True), Assignment(w, sp.exp(t) * u + v * t, guard=flag)]
    return Kernel("k", [a, b], set(), {}, assignments, [Output("out", (w,)), Output("other", (u,))], [(t, 2)])


def _passes(options: pipeline.Options, inputs=None) -> list[str]:
    trace = pipeline.Trace()
    k = pipeline.optimise(_kernel(), options, trace)
    pipeline.specialise(k, options, inputs, observe=trace)
    return list(trace.after)


def test_each_callers_passes_in_the_one_order():
    assert _passes(pipeline.SCENE) == ["dead code", "value numbering", "cse", "divisions", "hoisting"]
    assert _passes(pipeline.PROBE) == ["dead code", "value numbering", "cse", "divisions", "hoisting",
                                       "guards dropped"]
    tangents = ["derivatives", "dead code after derivatives", "cse over the tangents"]
    assert _passes(pipeline.gradient([a], "out", ["out"])) == ["dead code", "value numbering", "cse", *tangents,
                                                               "divisions", "hoisting"]
    assert _passes(pipeline.function([a]), [(a, 0), (b, 0), (t, 2)]) == [
        "dead code", "cse", *tangents, "divisions", "first-use order", "hoisting", "cheap invariants recomputed"]
    assert _passes(pipeline.function()) == ["dead code", "cse", "divisions", "first-use order", "hoisting",
                                            "cheap invariants recomputed"]


def test_derivatives_store_the_chosen_tangents_beside_the_kept_values():
    k = pipeline.run(_kernel(), pipeline.gradient([a, b], "out", ["out"]))
    assert [(o.name, len(o.values)) for o in k.outputs] == [("out", 1), ("out_grad", 2)]
    k = pipeline.run(_kernel(), pipeline.function([a]))
    assert [o.name for o in k.outputs] == ["out", "other", "out_jac", "other_jac"]


def test_the_values_with_derivatives_are_those_without():
    """cse after the tangents leaves the values' assignments as they were (their rounding too)."""
    plain = {x.lhs: x.rhs for x in pipeline.run(_kernel(), pipeline.SCENE).assignments}
    with_tangents = {x.lhs: x.rhs for x in pipeline.run(_kernel(), pipeline.gradient([a], "out", ["out"])).assignments}
    assert all(with_tangents[s] == e for s, e in plain.items() if s in with_tangents)
    assert w in with_tangents


def test_the_cse_limit_and_the_input_levels():
    k = pipeline.optimise(_kernel(), pipeline.Options(cse_limit=1))
    assert not any(str(x.lhs).startswith("cs") for x in k.assignments)  # over the limit: no cse
    k = pipeline.run(_kernel(), pipeline.SCENE)
    assert {str(x.lhs): x.level for x in k.assignments}["u"] == 0  # a·b of two per-call numbers: hoisted
    k = pipeline.specialise(pipeline.optimise(_kernel(), pipeline.SCENE), pipeline.SCENE, [(a, 2), (b, 0), (t, 2)])
    assert {str(x.lhs): x.level for x in k.assignments}["u"] == 2 and k.params == [b]
    assert all(x.guard is None for x in pipeline.run(_kernel(), pipeline.PROBE).assignments)
