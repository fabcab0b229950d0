"""Front end → passes → C: determinism, the printer's overrides, the census."""

from __future__ import annotations

import re
import subprocess
import sys

import sympy as sp

from symcompile.derive.chambers import derive_kernel
from symcompile.emit.printer import ccode
from symcompile.emit.scene_kernel import optimise
from symcompile.ir import Assignment, Kernel, Output
from symcompile.jit.prebuild import regenerate
from symcompile.jit.scene_kernels import committed_path, generate
from symcompile.passes.cse import census, common_subexpressions, eliminate_dead
from symcompile.passes.numbering import number_values
from symcompile.variant import Variant, all_variants


def test_committed_kernels_are_current_and_regeneration_is_byte_identical():
    assert all(committed_path(v).exists() for v in all_variants())
    assert [v.name for v in regenerate(write=False)] == []


def test_generation_does_not_depend_on_hash_seed():
    code = ("from symcompile.jit.scene_kernels import generate; from symcompile.variant import Variant;"
            "import sys; sys.stdout.write(generate(Variant('phong', 'hack', 2, 'raw')))")
    texts = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                            env={"PYTHONHASHSEED": seed, "PATH": ""}).stdout for seed in ("1", "2", "3")}
    assert texts == {committed_path(Variant("phong", "hack", 2, "raw")).read_text()}


def test_scene_numbers_are_runtime_parameters():
    """No scene number is baked into the C: only structural constants (½, 5/4, 0.85, …)."""
    k = derive_kernel(Variant())
    names = {str(p) for p in k.params}
    assert {"R", "e", "Cb_x", "R2", "L0_x", "shin", "krf", "alpha", "eps", "magnify", "cx"} <= names
    floats = set()
    for a in k.assignments:
        floats |= {abs(n) for n in a.rhs.atoms(sp.Number) if not n.is_Integer}
    assert floats <= {sp.Rational(1, 2), sp.Rational(5, 4), sp.Rational(17, 20), sp.Rational(3, 20)}


def test_printer_overrides():
    x, y = sp.symbols("x y")
    c = sp.Symbol("c")
    assert ccode(x**3) == "(x*x*x)"
    assert ccode(y / x**2) == "y/(x*x)"  # a product in a denominator keeps its parentheses
    assert ccode(x**-2) == "((1.0/x)*(1.0/x))"  # not 1/(x*x): x*x overflows where x**-2 is a subnormal
    assert ccode(sp.sqrt(x)) == "sqrt(x)"
    assert ccode(x ** sp.Symbol("s")) == "symc_pow(x, s)"
    assert ccode(x ** sp.Rational(1, 3)) == "pow(x, 1.0/3.0)"
    assert ccode(sp.Max(x, 0)) == "symc_max(0, x)"
    assert ccode(sp.Piecewise((x, c), (y, x > 0), (1, True))) == "(c ? x : (x > 0 ? y : 1))"


def test_kernel_structure_strict_vs_none():
    strict = generate(Variant("blinn", "strict", 1, "regularized"))
    none = generate(Variant("blinn", "none", 1, "regularized"))
    # strict excludes the spawner structurally: its first-bounce far roots are never needed
    assert "r1_A_far" not in strict and "r1_A_far" in none
    assert "vsqrt(vmaxn(VB(0), p_A_disc))" in strict  # regularized: √max(0, ·) (one vmaxpd), 4-pixel vectors
    raw = generate(Variant("blinn", "strict", 1, "raw"))
    assert "p_A_sqrt = vsqrt(p_A_disc)" in raw and "vmaxn(VB(0), p_A_disc)" not in raw
    indicator = re.search(r"const vd (cs\d+) = vkeep\([^;]*, VB\(1\)\);", raw)  # 1 where a chamber holds, else 0
    assert indicator and re.search(rf"\*{indicator[1]}\b|\b{indicator[1]}\*", raw)  # chambers × indicators
    assert "/* per call */" in strict and "/* per row */" in strict
    # regularized skips a chamber's shading where a whole vector block misses it; raw is total
    assert "if (vany(p_hit)) {" in strict and "if (vany(r1_hit)) {" in strict
    assert "if (vany(" not in raw.split("int symc_run")[1]  # (a helper may test lanes; the loop skips nothing)


def test_value_numbering_merges_one_value_under_two_names():
    x, g, a, b, c = sp.symbols("x g a b c")
    k = Kernel("t", [x], set(), {}, [Assignment(a, x + 1, guard=g), Assignment(b, x + 1),
                                     Assignment(c, 2 * b, guard=g)], [Output("out", (c, b))])
    merged = number_values(k)
    assert [(s.lhs, s.rhs, s.guard) for s in merged.assignments] == [(a, x + 1, None), (c, 2 * a, g)]
    assert merged.outputs == [Output("out", (c, a))]  # b was used unguarded, so a no longer is guarded


def test_value_numbering_on_the_kernel():
    before = eliminate_dead(derive_kernel(Variant()))
    after = number_values(before)
    values = [(s.rhs, s.is_bool) for s in after.assignments]
    assert len(values) == len(set(values)) < len(before.assignments)
    names = {str(s.lhs) for s in after.assignments}
    # the reflected ray's |P − C_B|² − r² is the shadow test's, computed once
    assert "p_L0_B_c2" in names and "r1_B_c" not in names and "p_L1_B_c2" not in names


def test_cse_compresses_and_census_counts():
    k = eliminate_dead(derive_kernel(Variant(depth=2)))
    before, after = census(k), census(optimise(k))
    assert after.dag_ops < before.dag_ops
    assert before.tree_ops >= before.dag_ops and after.tree_ops > 10 * after.dag_ops
    deeper = [census(optimise(derive_kernel(Variant(depth=d)))).dag_ops for d in (0, 1, 2)]
    assert deeper[0] < deeper[1] < deeper[2]


def test_cse_recomputes_a_one_op_temporary_inside_each_guard_that_uses_it():
    i, j, W, H, p, d, q, g1, g2, a1, a2, b1, b2 = sp.symbols("i j W H p d q g1 g2 a1 a2 b1 b2")
    k = Kernel("t", [p], set(), {"col": i, "row": j, "n_cols": W, "n_rows": H},
               [Assignment(g1, i > 0, True), Assignment(g2, i < 5, True), Assignment(d, i + 1), Assignment(q, p + 1),
                Assignment(a1, 3 / d, guard=g1), Assignment(a2, 5 / d, guard=g2),
                Assignment(b1, 3 / q + i, guard=g1), Assignment(b2, 5 / q + i, guard=g2)],
               [Output("out", (a1 + a2 + b1 + b2,))])
    done = {a.lhs: a for a in common_subexpressions(k).assignments}
    # the per-pixel 1/d stays inside both guards (the spheres' roots divide there); the invariant 1/q is shared
    assert done[a1].rhs == 3 / d and done[a1].guard == g1 and done[a2].rhs == 5 / d and done[a2].guard == g2
    shared = [a for a in done.values() if str(a.lhs).startswith("cs")]
    assert [(a.rhs, a.guard) for a in shared] == [(1 / q, None)]
