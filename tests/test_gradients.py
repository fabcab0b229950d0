"""Gradient renders: parameter names, and the interior term against finite differences of the oracle.

The reference is the numpy oracle (`render_numeric`), which shares no code with the symbolic side.
Finite differences (`symcompile.lab.gradients.oracle_derivative`): the four-point central stencil
(−f(2h) + 8f(h) − 8f(−h) + f(−2h)) / 12h, whose truncation error is O(h⁴), at two relative steps,
h = 3e-6 and 1e-6 · max(1, |θ|), each pixel compared with the closer: measured, h = 1e-5 lets the
truncation near silhouettes show (1e-6 relative), 3e-6 still does at one pixel of a 64² default image
whose reflection in A grazes (1e-2), and 1e-6 lets the oracle's rounding show (≈1e-14 / h, 1.5e-6 on
the mirror preset).  A pixel counts when its chambers — the oracle's code of every level, the second
bounce included — are the same at all eight stencil points as at θ.  The relative error is taken
against max(|FD|, 1 % of the parameter's largest |FD| over the image, 1e-3): a derivative that is
(nearly) zero cannot be matched relatively, only to 1e-9 absolutely.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import symcompile
from symcompile import Scene, render
from symcompile.emit.printer import ccode
from symcompile.gradients.names import expand
from symcompile.gradients.render import render_gradient
from symcompile.lab.gradients import oracle_chambers, oracle_derivative, relative_error

ALL_NAMES = ("R", "e", "R2", "Cb_x", "Cb_y", "Cb_z", "L0_x", "L0_y", "L0_z", "L0_r", "L0_g", "L0_b",
             "L1_x", "L1_y", "L1_z", "L1_r", "L1_g", "L1_b", "ambient_r", "ambient_g", "ambient_b",
             "matA_r", "matA_g", "matA_b", "matB_r", "matB_g", "matB_b", "ka", "kd", "ks", "shin",
             "krA", "krB", "krf", "alpha", "eps", "magnify", "cx", "cy")
TOLERANCE = 1e-6  # issue 9: relative, on pixels whose chambers do not change
SIZE = 20


# --- names -----------------------------------------------------------------------------------------
def test_parameter_names_are_the_issues_list():
    assert Scene.parameter_names() == ALL_NAMES


def test_vector_names_expand_to_their_components():
    assert expand(("Cb", "L0_pos", "matA", "shin")) == (
        "Cb_x", "Cb_y", "Cb_z", "L0_x", "L0_y", "L0_z", "matA_r", "matA_g", "matA_b", "shin")
    assert expand("center") == ("cx", "cy")
    assert expand(("L1_rgb", "ambient", "matB", "L1_pos")) == (
        "L1_r", "L1_g", "L1_b", "ambient_r", "ambient_g", "ambient_b", "matB_r", "matB_g", "matB_b",
        "L1_x", "L1_y", "L1_z")
    assert expand(("Cb", "Cb_x", "R")) == ("Cb_x", "Cb_y", "Cb_z", "R")  # each once, in order


@pytest.mark.parametrize("name, rule", [
    ("foo", "'foo' is not a scene parameter"), ("b_on", "'b_on' is a switch"), ("L1_on", "is a switch"),
    ("lights_on", "is a switch"), ("model", "'model' is a discrete choice"), ("selftest", "discrete choice"),
    ("depth", "discrete choice"), ("lights", "L0_pos"),
])
def test_names_without_a_derivative_are_refused_by_name(name, rule):
    with pytest.raises(ValueError, match=f"grad: .*{rule}"):
        render(Scene(), 8, 8, grad=("R", name))


def test_bad_grad_arguments():
    with pytest.raises(ValueError, match="grad: needs at least one"):
        render(Scene(), 8, 8, grad=())
    with pytest.raises(ValueError, match="grad: parameter names are strings"):
        render(Scene(), 8, 8, grad=(1.0,))
    with pytest.raises(ValueError, match="grad: needs the whole frame"):
        render(Scene(), 8, 8, grad="R", window=(0, 4, 0, 4))
    with pytest.raises(ValueError, match="grad: needs the whole frame .* regularized"):
        render(Scene(), 8, 8, grad="R", assembly="raw")
    # a dict's values were ignored (names are a set: a vector and its component count once, as expand says)
    with pytest.raises(ValueError, match="^grad: must be a parameter name or a sequence of them, got a dict"):
        render(Scene(), 8, 8, grad={"R": 1})


def test_with_parameters_sets_scalars_by_name():
    s = Scene().with_parameters({"Cb_y": 0.6, "L1_g": 0.3, "L0_z": 9.0, "cx": 0.1, "shin": 20.0})
    assert s.Cb == (0.5, 0.6, 1.3) and s.lights[1][1] == (0.9, 0.3, 0.25) and s.lights[0][0] == (5, 5, 9.0)
    assert s.center == (0.1, 0.0) and s.shin == 20.0
    with pytest.raises(ValueError, match="b_on: is not a differentiable"):
        Scene().with_parameters({"b_on": 0.0})


# --- the printer: a power printed as a product is parenthesised (the derivatives divide by squares) ---
def test_integer_powers_in_denominators_keep_their_parentheses():
    x, y = sp.symbols("x y")
    assert ccode(x * y**-2) == "x/(y*y)"
    assert ccode(x / y**3) == "x/(y*y*y)"
    value, jac = symcompile.compile([x, y], x / y, wrt=[y])(1.0, 2.0)
    assert float(value) == 0.5 and float(jac[0]) == -0.25


# --- the render API -------------------------------------------------------------------------------
def test_gradient_render_shapes_values_and_out():
    scene = Scene()
    plain = render(scene, 16, 12)
    out = render(scene, 16, 12, grad="Cb", with_t=True)
    assert tuple(out.grad) == ("Cb_x", "Cb_y", "Cb_z")
    assert all(g.shape == (12, 16, 3) for g in out.grad.values())
    np.testing.assert_array_equal(out.pcode, plain.pcode)
    np.testing.assert_array_equal(out.rcode, plain.rcode)
    assert np.array_equal(out.radiance, plain.radiance)  # the values are the plain kernel's, bit for bit
    assert out.t is not None and out.scene == scene and "grad for 3 parameters" in repr(out)
    again = render(scene.replace(shin=20.0), 16, 12, grad="Cb", with_t=True, out=out)
    assert again.grad["Cb_y"].base is out.grad["Cb_y"].base and again.radiance is out.radiance
    with pytest.raises(ValueError, match="out: a gradient render needs"):
        render(scene, 16, 12, grad=("R",), with_t=True, out=out)


@pytest.mark.parametrize("scene", [Scene(), Scene(model="phong"), Scene.preset("mirror").replace(depth=2)],
                         ids=["default", "phong", "mirror-depth2"])
def test_a_gradient_render_is_the_plain_render_bit_for_bit(scene):
    """Cse over the values and R's tangents together reordered sphere B's sums: a render with grad=R was up to
    2e-13 from the plain render (3e-13 from the oracle where the plain one is 4e-15), t' up to 1.4e-12."""
    plain = render(scene, 48, 40, with_t=True)
    for grad in (("R",), ("e", "Cb", "shin"), ("R2", "matA", "krf")):
        out = render(scene, 48, 40, grad=grad, with_t=True)
        for name in ("radiance", "pcode", "rcode", "t"):
            assert np.array_equal(getattr(out, name).view(np.uint8), getattr(plain, name).view(np.uint8)), \
                (grad, name)


@pytest.fixture(scope="module", autouse=True)
def _gradient_kernels_built_two_at_a_time():
    """The twelve all-parameter kernels of the tests below, built in parallel (gcc runs outside the GIL).

    One after another they are most of this file's time on an empty cache (CI's).
    """
    from concurrent.futures import ThreadPoolExecutor

    from symcompile.gradients.kernels import compiled
    from symcompile.variant import Variant

    names = tuple(Scene.parameter_names())
    variants = [Variant(m, s, d) for m in ("blinn", "phong") for s in ("strict", "hack") for d in (0, 1, 2)]
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda v: compiled("grid", v, names), variants))


# --- the interior term ------------------------------------------------------------------------------
@pytest.mark.parametrize("depth", (0, 1, 2))
@pytest.mark.parametrize("selftest", ("strict", "hack"))
@pytest.mark.parametrize("model", ("blinn", "phong"))
def test_interior_term_matches_finite_differences_of_the_oracle(model, selftest, depth):
    # the mirror preset: the floor reflects B, B shadows the floor, A reflects the floor
    scene = Scene.preset("mirror").replace(model=model, selftest=selftest, depth=depth)
    out = render(scene, SIZE, SIZE, grad=Scene.parameter_names())
    chambers = oracle_chambers(scene, SIZE, SIZE)
    np.testing.assert_array_equal(out.pcode, chambers[..., 0])
    errors = {}
    for name in Scene.parameter_names():
        fds, same = oracle_derivative(scene, name, SIZE, SIZE)
        assert same.mean() > 0.9, (name, same.mean())
        # every surface is among the compared pixels, seen directly and (depth ≥ 1) in a reflection
        assert {1, 2, 3} <= set(np.unique(out.pcode[same] & 3)), name
        if depth:
            assert {1, 2, 3} <= set(np.unique(out.rcode[same] & 3)), name
        errors[name] = relative_error(out.grad[name], fds, same)[0]
    worst = max(errors, key=errors.get)
    assert errors[worst] <= TOLERANCE, (worst, errors[worst])


def test_interior_term_at_spp_4_is_the_mean_of_the_strata():
    scene = Scene(depth=2)
    names = Scene.parameter_names()  # the kernels of the tests above and below: nothing new to compile
    interior = render_gradient(scene, 12, 12, names, spp=4, boundary_term=False)
    for name in ("Cb_y", "R", "L1_x", "matB_g", "magnify", "eps"):
        fds, same = oracle_derivative(scene, name, 12, 12, spp=4)
        assert same.mean() > 0.8
        assert relative_error(interior.grad[name], fds, same)[0] <= TOLERANCE, name
    # a pixel no chamber boundary can cross: its strata and their neighbours in one chamber (not at the edge)
    fine = oracle_chambers(scene, 24, 24)
    padded = np.pad(fine, ((1, 1), (1, 1), (0, 0)), mode="edge")
    quiet = np.ones((24, 24), dtype=bool)
    for dj, di in ((0, 1), (2, 1), (1, 0), (1, 2)):
        quiet &= (padded[dj:dj + 24, di:di + 24] == fine).all(-1)
    uniform = quiet.reshape(12, 2, 12, 2).all(axis=(1, 3))
    uniform[[0, -1]] = uniform[:, [0, -1]] = False
    assert uniform.sum() >= 8
    # where no boundary crosses a pixel, the boundary term adds nothing
    out = render(scene, 12, 12, spp=4, grad="Cb")  # the kernels of test_gradients_boundary.py
    alone = render_gradient(scene, 12, 12, "Cb", spp=4, boundary_term=False)
    assert (out.grad["Cb_z"] != alone.grad["Cb_z"]).any()  # elsewhere boundaries do cross
    np.testing.assert_array_equal(out.grad["Cb_z"][uniform], alone.grad["Cb_z"][uniform])
