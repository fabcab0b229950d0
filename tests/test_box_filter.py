"""The box filter (docs/scene.md §13): the derivation, the kernel, the oracle and the ledger."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import symcompile as sc
from symcompile.derive import box as derived
from symcompile.ir import Builder
from symcompile.oracle import box as oracle_box
from symcompile.oracle import numeric

FLAT = dict(depth=0, ks=0.0, ambient=(0.0, 0.0, 0.0))  # radiance proportional to the albedo


def test_antiderivative_is_derived_and_its_derivative_is_the_square_wave():
    u, t = derived.antiderivative()
    wave = derived.square_wave()
    s = wave.free_symbols.pop()
    dt = sp.diff(t, u)
    # almost everywhere: on the open intervals between the sine's zeros, at many rational points
    for k in range(1, 40):
        p = sp.Rational(k, 20)
        if p.q == 1:
            continue  # a zero of the sine
        assert dt.subs(u, p) == sp.sign(sp.sin(sp.pi * p)), p
        assert wave.subs(s, p) == sp.sign(sp.sin(sp.pi * p)), p
    # one period, continuous, and T(2) = T(0): periodic; it is docs/scene.md §13's 1 − |m − 1|
    assert t.subs(u, 0) == 0 and t.subs(u, 2) == 0
    m = sp.Symbol("m")
    for k in range(0, 41):
        p = sp.Rational(k, 20)
        assert t.subs(u, p) == 1 - abs(p - 1)
    assert sp.simplify(derived.triangle(m + 2) - derived.triangle(m)) == 0


def _derived_mean(c: sp.Symbol, r: sp.Symbol) -> sp.Basic:
    """The kernel's S over [c − r, c + r] as one sympy expression (its named steps substituted back)."""
    b = Builder()
    expr = derived.box_mean(b, "t", c, r)
    for a in reversed(b.assignments):
        expr = expr.subs(a.lhs, a.rhs)
    return expr


def _exact_mean(lo: sp.Rational, hi: sp.Rational) -> sp.Rational:
    """The mean of sign(sin πu) over [lo, hi], summed over the unit intervals (the definition)."""
    total = sp.Integer(0)
    for n in range(int(sp.floor(lo)), int(sp.ceiling(hi))):
        overlap = min(hi, n + 1) - max(lo, n)
        total += overlap * (1 if n % 2 == 0 else -1)
    return total / (hi - lo)


def test_the_derived_cases_equal_the_definition_exactly():
    c, r = sp.Symbol("c"), sp.Symbol("r")
    expr = _derived_mean(c, r)
    rng = np.random.default_rng(3)
    cases = set()
    for _ in range(60):
        centre = sp.Rational(int(rng.integers(-4000, 4000)), 997)
        radius = sp.Rational(int(rng.integers(1, 3000)), int(rng.choice([97, 997, 9973])))
        lo, hi = centre - radius, centre + radius
        cases.add(min(2, int(sp.ceiling(hi)) - int(sp.floor(lo)) - 1))
        got = expr.subs({c: centre, r: radius})
        assert got == _exact_mean(lo, hi), (centre, radius)
    assert cases == {0, 1, 2}  # every case met


def _floor_pixels(width: int, height: int, scene: sc.Scene):
    """Image-plane extents [x₀, x₁] × [y₀, y₁] of every pixel (docs/scene.md §1)."""
    half = 1.25 * scene.e * scene.R / np.sqrt(scene.e**2 - scene.R**2) * scene.magnify
    s = 2 * half / min(width, height)
    x, y = numeric.pixel_centres(scene, width, height)
    return x, y, s


def _square_wave_mean(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The definition in numpy: the overlap of [lo, hi] with each unit interval, signed by its parity."""
    total = np.zeros_like(lo)
    for n in range(int(np.floor(lo.min())), int(np.ceil(hi.max()))):
        overlap = np.clip(np.minimum(hi, n + 1) - np.maximum(lo, n), 0, None)
        total += overlap * (1.0 if n % 2 == 0 else -1.0)
    return total / (hi - lo)


def test_primary_floor_is_the_exact_pixel_average():
    scene = sc.Scene(magnify=20.0, **FLAT)
    n = 256
    point = sc.render(scene, n, n)
    box = sc.render(scene, n, n, filter="box")
    x, y, s = _floor_pixels(n, n, scene)
    sx = _square_wave_mean(x - s / 2, x + s / 2)
    sy = _square_wave_mean(y - s / 2, y + s / 2)
    expected = 0.15 + 0.7 * (1 + sx * sy) / 2
    base = np.where(np.sin(np.pi * x) * np.sin(np.pi * y) < 0, 0.15, 0.85)
    lit = ((point.pcode & 3) == 3) & (point.radiance[..., 2] > 0)
    got = box.radiance[..., 2][lit] / point.radiance[..., 2][lit] * base[lit]
    rel = np.abs(got / expected[lit] - 1)
    straddle = (np.abs(expected[lit] - base[lit]) > 1e-9).mean()
    assert lit.sum() > n * n // 4 and straddle > 0.3, (lit.sum(), straddle)
    assert rel.max() <= 1e-12, rel.max()


def test_the_kernel_computes_the_derived_filter():
    """The derived S (sympy's own lambdify of box_mean, not the kernel's C) gives the kernel's albedo."""
    c, r = sp.Symbol("c"), sp.Symbol("r")
    mean = sp.lambdify((c, r), _derived_mean(c, r), "numpy")
    scene = sc.Scene(magnify=7.0, center=(0.3, -0.2), **FLAT)
    n = 96
    point, box = sc.render(scene, n, n), sc.render(scene, n, n, filter="box")
    x, y, s = _floor_pixels(n, n, scene)
    base = np.where(np.sin(np.pi * x) * np.sin(np.pi * y) < 0, 0.15, 0.85)
    lit = ((point.pcode & 3) == 3) & (point.radiance[..., 2] > 0)
    want = 0.15 + 0.7 * (1 + mean(x, s / 2) * mean(y, s / 2)) / 2
    with np.errstate(invalid="ignore", divide="ignore"):
        got = box.radiance[..., 2] / point.radiance[..., 2] * base
    assert lit.sum() > 1000
    np.testing.assert_allclose(got[lit], want[lit], rtol=1e-13, atol=0)


def test_point_sample_is_unchanged_and_the_filter_changes_only_floor_albedo():
    scene = sc.Scene()  # depth 1: A and B reflect each other, the floor or nothing
    point, none = sc.render(scene, 64, 64), sc.render(scene, 64, 64, filter=None)
    assert np.array_equal(point.radiance, none.radiance) and none.filter is None
    box = sc.render(scene, 64, 64, filter="box")
    assert box.filter == "box" and np.array_equal(point.pcode, box.pcode) and np.array_equal(point.rcode, box.rcode)
    floor_free = ((point.pcode & 3) != 3) & ((point.rcode & 3) != 3)
    assert floor_free.sum() > 500 and (floor_free & (point.rcode != 0)).sum() > 20
    # the same formulas there; the joint cse of a larger kernel may round a shared sum otherwise (an ulp)
    assert np.abs(point.radiance[floor_free] - box.radiance[floor_free]).max() <= 1e-15
    assert np.abs(point.radiance - box.radiance).max() > 1e-2


def test_each_sample_filters_its_own_footprint():
    """spp 4 is the 2×-finer filtered frame, each sample's square s/2, averaged: bit for bit."""
    scene = sc.Scene.preset("mirror")
    n = 40
    fine = sc.render(scene, 2 * n, 2 * n, filter="box").radiance
    sup = sc.render(scene, n, n, spp=4, filter="box").radiance
    assert np.array_equal(sup, fine.reshape(n, 2, n, 2, 3).mean(axis=(1, 3)))


def test_reflected_footprint_is_the_jacobian_of_the_floor_hit():
    """The oracle's differentials (docs/scene.md §13) against central differences of its own hit points."""
    scene = sc.Scene.preset("moire")
    g = numeric.geometry_of(scene)
    x, y = (a.ravel() for a in numeric.pixel_centres(scene, 48, 48))
    side = 1e-7

    def level1(xs, ys):
        return numeric._bounce(g, numeric._primary(g, xs, ys, box_side=1.0), box_side=1.0)

    base = level1(x, y)
    floor = base.surf == 2
    assert floor.sum() > 100
    for axis, (dx, dy) in enumerate(((side, 0), (0, side))):
        plus, minus = level1(x + dx, y + dy), level1(x - dx, y - dy)
        same = np.array_equal(plus.alive, base.alive) and np.array_equal(minus.alive, base.alive)
        assert same
        fd = (plus.point - minus.point) / (2 * side)
        ok = floor & (plus.surf == 2) & (minus.surf == 2)
        np.testing.assert_allclose(base.d_point[axis, ok, :2], fd[ok, :2], rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("preset,depth", [("moire", 1), ("mirror", 2), ("chapter4", 1)])
def test_ledger_of_filtered_renders(preset, depth):
    scene = sc.Scene.preset(preset).replace(depth=depth)
    sym = sc.render(scene, 96, 96, filter="box")
    num = sc.render_numeric(scene, 96, 96, filter="box")
    led = sc.ledger(sym, num)
    assert led.interior_max <= 1e-12 and led.flips == 0 and led.filter == "box", led
    assert not np.isnan(sym.radiance).any()
    with pytest.raises(ValueError, match="filter"):
        sc.ledger(sym, sc.render_numeric(scene, 96, 96))


@pytest.mark.parametrize("kwargs,match", [
    (dict(filter="gauss"), "filter: must be None"),
    (dict(filter=3), "filter: must be None"),
    (dict(filter="box", assembly="raw"), "filter: 'box' needs assembly='regularized'"),
    (dict(filter="box", grad=["R"]), "filter: render\\(grad=...\\) needs filter=None"),
])
def test_bad_filters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        sc.render(sc.Scene(), 8, 8, **kwargs)


def test_oracle_refuses_bad_filter_and_has_no_nan_on_tangent_footprints():
    with pytest.raises(ValueError, match="filter: must be None"):
        sc.render_numeric(sc.Scene(), 8, 8, filter="Box")
    # a NaN or unbounded half-width averages to 0 (docs/scene.md §13), never NaN
    s = oracle_box._mean_sign(np.array([0.3, 0.3, 0.3]), np.array([np.nan, np.inf, 1e300]))
    assert np.array_equal(s, [0.0, 0.0, 0.0])


def test_moire_filtered_error_against_supersampling():
    """On the moire preset at 256² (RMS of the image against spp 256): the filter at spp 1 beats
    unfiltered spp 4, and at spp 4 beats unfiltered spp 16 (docs/scene.md §13, docs/lab.md); on the
    pixels away from chamber edges — all an albedo filter reaches — spp 1 meets issue 26's spp-16 bar."""
    from symcompile.lab.box_filter import edge_pixels

    scene = sc.Scene.preset("moire")
    reference = sc.render(scene, 256, 256, spp=256)
    ref, rest = reference.image, ~edge_pixels(reference.pcode, reference.rcode)

    def rms(spp, f, where=None):
        sq = ((sc.render(scene, 256, 256, spp=spp, filter=f).image - ref) ** 2).mean(axis=-1)
        return float(np.sqrt(sq.mean() if where is None else sq[where].mean()))

    assert rms(1, "box") < rms(4, None)
    assert rms(4, "box") < rms(16, None)
    assert rms(1, "box") < 0.5 * rms(1, None)
    assert rms(1, "box", rest) <= rms(16, None, rest)


def test_second_antiderivative_is_derived_and_its_derivative_is_the_triangle():
    u, big_u, growth = derived.second_antiderivative()
    _, t = derived.antiderivative()
    for k in range(0, 41):
        p = sp.Rational(k, 20)
        assert sp.diff(big_u, u).subs(u, p) == t.subs(u, p), p
    assert big_u.subs(u, 0) == 0 and growth == sp.integrate(t, (u, 0, 2))


def test_reflected_footprint_mean_is_the_parallelogram_average():
    """docs/scene.md §13 revision 2: the oracle's mean over a sheared footprint against the checker
    sampled densely over the same parallelogram (an error of the order of the grid's 1/600), and
    exactly S_x·S_y where the parallelogram is an axis-aligned rectangle."""
    rng = np.random.default_rng(5)
    n, grid = 300, 600
    qx, qy = rng.uniform(-6, 6, n), rng.uniform(-6, 6, n)
    jac = np.zeros((2, n, 3))
    jac[:, :, :2] = rng.normal(size=(2, n, 2)) * rng.choice([0.05, 0.5, 1.5], size=(1, n, 1))
    mean = (oracle_box.filtered_base(qx, qy, jac, 1.0, np.zeros(n), reflected=True) - 0.15) / 0.35 - 1
    r_x = (np.abs(jac[0, :, 0]) + np.abs(jac[1, :, 0])) / 2
    r_y = (np.abs(jac[0, :, 1]) + np.abs(jac[1, :, 1])) / 2
    counts = np.minimum(np.floor(qx + r_x) - np.floor(qx - r_x), np.floor(qy + r_y) - np.floor(qy - r_y))
    exact = counts <= 1
    assert exact.mean() > 0.5
    s = (np.arange(grid) + 0.5) / grid - 0.5
    su, sv = np.meshgrid(s, s)
    for i in np.flatnonzero(exact)[:60]:
        x = qx[i] + jac[0, i, 0] * su + jac[1, i, 0] * sv
        y = qy[i] + jac[0, i, 1] * su + jac[1, i, 1] * sv
        dense = (np.sign(np.sin(np.pi * x)) * np.sign(np.sin(np.pi * y))).mean()
        assert abs(dense - mean[i]) < 8 / grid, (i, dense, mean[i])
    square = np.zeros((2, n, 3))
    square[0, :, 0], square[1, :, 1] = rng.uniform(0.1, 2.5, n), rng.uniform(0.1, 2.5, n)
    sheared = oracle_box.filtered_base(qx, qy, square, 1.0, np.zeros(n), reflected=True)
    box = oracle_box.filtered_base(qx, qy, square, 1.0, np.zeros(n))
    np.testing.assert_allclose(sheared, box, rtol=1e-12, atol=0)
