"""compile(..., wrt=, order=2): Hessians by forward over forward on the DAG, against sympy.hessian of the
tree evaluated by lambdify (issue 25: ≤ 1e-12 relative; docs/compile.md, "Derivatives")."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from symcompile import CompileError, compile

x, y, z = sp.symbols("x y z", real=True)  # real: sympy.diff of Abs is then sign, not a Derivative of re
RTOL = 1e-12

EXPRESSIONS = [
    x**3 * y - 2 * x * y**2 + 7,
    sp.sin(x * y) * sp.exp(x) + sp.cos(y - z) * z,
    sp.log(1 + x**2 + y**2) / (1 + z**2),
    sp.sqrt(x**2 + y**2 + z**2 + 1) + sp.atan2(y, x + 3),
    (x + 2)**(y + 1) + sp.tanh(x * z) * sp.asinh(y),
    sp.Piecewise((x**2 * y, x < y), (sp.sin(x) * z**2, True)),  # each branch's own Hessian
    sp.Abs(x - y)**3 + sp.Max(x * z, y**2),
    sp.erf(x * y) + sp.exp(-z**2) + 1 / (x**2 + 2),
]


def _reference(expr: sp.Basic, symbols: tuple, *values: np.ndarray) -> np.ndarray:
    """sympy.hessian of the tree, each entry evaluated by lambdify, as an array (…, k, k)."""
    H = sp.hessian(expr, symbols).replace(sp.DiracDelta, lambda *a: 0)  # the selected branch's, as ours
    shape = np.broadcast_shapes(*(np.shape(v) for v in values))
    entries = [np.broadcast_to(np.asarray(sp.lambdify(symbols, H[i, j])(*values), dtype=float), shape)
               for i in range(H.rows) for j in range(H.cols)]
    return np.stack(entries, axis=-1).reshape(shape + H.shape)


def _close(ours: np.ndarray, ref: np.ndarray) -> None:
    """Relative to the Hessian's own scale at each point (an entry that cancels to ~0 is not relative to 0)."""
    scale = np.max(np.abs(ref), axis=(-2, -1), keepdims=True)
    assert np.all(np.abs(ours - ref) <= RTOL * np.maximum(np.abs(ref), scale)), np.max(np.abs(ours - ref) / scale)


@pytest.mark.parametrize("expr", EXPRESSIONS, ids=range(len(EXPRESSIONS)))
def test_hessians_agree_with_sympy_hessian_evaluated_by_lambdify(expr):
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1.5, 1.5, size=(3, 37))
    f = compile([x, y, z], expr, wrt=[x, y, z], order=2)
    value, jac, hess = f(*pts)
    assert hess.shape == (37, 3, 3) and jac.shape == (37, 3)
    _close(hess, _reference(expr, (x, y, z), *pts))
    np.testing.assert_array_equal(hess, np.swapaxes(hess, -1, -2))  # one value for H[i][j] and H[j][i]
    plain = compile([x, y, z], expr, wrt=[x, y, z])(*pts)  # order 2 keeps the values and jacobians' bits
    np.testing.assert_array_equal(value, plain[0])
    np.testing.assert_array_equal(jac, plain[1])


def test_hessians_of_matrices_and_lists_keep_their_shapes_and_containers():
    M = sp.Matrix([[x * y, x**2], [sp.sin(y), x * y**3]])
    f = compile([x, y], [M, x * y**2], wrt=[x, y], order=2)
    (v_m, v_s), (j_m, j_s), (h_m, h_s) = f(np.linspace(0, 1, 5), 0.5)
    assert h_m.shape == (5, 2, 2, 2, 2) and h_s.shape == (5, 2, 2) and j_m.shape == (5, 2, 2, 2)
    for n, e in enumerate(M):
        _close(h_m[:, n // 2, n % 2], _reference(e, (x, y), np.linspace(0, 1, 5), 0.5))
    _close(h_s, _reference(x * y**2, (x, y), np.linspace(0, 1, 5), 0.5))
    one = f(0.25, 0.5)  # one state: the same numbers
    np.testing.assert_array_equal(one[2][1], h_s[1])
    out = ([np.empty((5, 2, 2)), np.empty(5)], [np.empty((5, 2, 2, 2)), np.empty((5, 2))],
           [np.empty((5, 2, 2, 2, 2)), np.empty((5, 2, 2))])
    assert f(np.linspace(0, 1, 5), 0.5, out=out) is out
    np.testing.assert_array_equal(out[2][0], h_m)
    with pytest.raises(ValueError, match=r"out: with wrt= it must be a triple \(values, jac, hessian\)"):
        f(np.linspace(0, 1, 5), 0.5, out=out[:2])


def test_the_lower_triangle_is_never_computed():
    f = compile([x, y, z], sp.sin(x * y * z) * sp.exp(x + y), wrt=[x, y, z], order=2)
    c = f.c_source
    assert "dd2_d0_" in c and "dd0_d2_" not in c  # d/dz(d/dx …) is formed, d/dx(d/dz …) is not


def test_order_errors_name_the_rule():
    with pytest.raises(CompileError, match=r"order: must be 1 \(jacobians\) or 2"):
        compile([x], x**2, wrt=[x], order=3)
    with pytest.raises(CompileError, match="order: 2 needs wrt="):
        compile([x], x**2, order=2)
