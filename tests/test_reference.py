"""Against the scene specification (docs/scene.md) evaluated at 40 digits, and the per-pixel loop against the oracle."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

from symcompile import Scene, ledger, render, render_numeric
from symcompile.oracle.numeric import pixel_centres
from symcompile.oracle.per_pixel import mp_arithmetic, render_loop, trace_pixel


@pytest.mark.parametrize("scene", [Scene(), Scene(model="phong", selftest="hack", depth=2),
                                   Scene.preset("mirror")], ids=["chapter4", "phong-hack-d2", "mirror"])
def test_loop_agrees_with_oracle(scene):
    led = ledger(render_loop(scene, 40, 40), render_numeric(scene, 40, 40))
    assert led.interior_max <= 1e-12 and led.flips <= 0.002 * led.pixels


def test_both_pipelines_are_near_a_40_digit_evaluation():
    """docs/scene.md §9: float64 is off by ≈1e-13 on chapter4; the same chambers everywhere sampled."""
    scene, n = Scene(), 128
    xs, ys = pixel_centres(scene, n, n)
    sym, num = render(scene, n, n), render_numeric(scene, n, n)
    dps = mpmath.mp.dps
    ar = mp_arithmetic(40)
    assert ar.num(2).context.dps == 40 and mpmath.mp.dps == dps  # its own context
    rng = np.random.default_rng(7)
    worst = {"symbolic": 0.0, "numeric": 0.0}
    for j, i in rng.integers(0, n, size=(150, 2)):
        colour, pc, rc, _ = trace_pixel(scene, xs[j, i], ys[j, i], ar)
        exact = np.array([float(c) for c in colour])
        for out in (sym, num):
            assert (out.pcode[j, i], out.rcode[j, i]) == (pc, rc)
            worst[out.pipeline] = max(worst[out.pipeline], np.abs(out.radiance[j, i] - exact).max())
    assert max(worst.values()) <= 1e-12
