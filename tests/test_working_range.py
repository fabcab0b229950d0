"""Scenes at the corners of docs/scene.md §2's working range render cleanly in both pipelines.

The oracle's overflow/invalid warnings of the issue came from scenes outside
the range (magnify 1e300, a centre at 1e200: the quadratics' b² − ac overflow
to inf − inf); inside it the largest intermediate stays near 1e60.  Here every
warning is an error, so a leak — or a real NaN behind one — fails the test.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from symcompile import Scene, ledger, render, render_numeric


def _light(pos, colour=(1.0, 1.0, 1.0)):
    return (pos, colour)


FAR_LIGHTS = (_light((1e4, 1e4, 1e4)), _light((-1e4, 2e3, 5e3)))
CORNERS = {
    "tiny A, far eye, narrowest window": dict(R=1e-3, e=1e3, magnify=1e-4, b_on=False),
    "widest window, far off centre": dict(magnify=1e4, center=(1e4, -1e4)),
    "brightest everything": dict(lights=(_light((1e4, 1e4, 1e4), (1e3,) * 3), _light((-1e4, -1e4, 1e-3), (1e3,) * 3)),
                                 ka=1e3, kd=1e3, ks=1e3, ambient=(1e3,) * 3, matA=(1e3,) * 3, matB=(1e3,) * 3),
    "largest B, farthest": dict(Cb=(1e4, 1e4, 1e4), R2=1e3, magnify=1e4),
    "largest A": dict(R=5e2, e=1e3, Cb=(8e2, 0.0, 1e3), R2=1e2, lights=FAR_LIGHTS),
    "sharpest highlight": dict(shin=1e4),
    "dullest highlight, largest eps": dict(shin=1e-300, eps=0.1),
    # hack with eps → 0 is selftest none: acne, which the pipelines may see differently (docs/scene.md §6)
    "smallest eps": dict(eps=5e-324),
    "light just above the floor": dict(lights=(_light((3.0, 0.0, 1e-300)), _light((-6.0, 2.0, 8.0)))),
    # e → R: the eye on A's surface; a limit of the rules, ill conditioned (pixels flip), checked for NaNs only
    "eye one ulp above A": dict(R=math.nextafter(1e3, 0), e=1e3, b_on=False, lights=FAR_LIGHTS),
    "eye one ulp above a tiny A": dict(R=1e-3, e=math.nextafter(1e-3, 1), b_on=False, magnify=1e4),
}
WELL_CONDITIONED = [name for name in CORNERS if "ulp" not in name and name != "smallest eps"]
VARIANTS = [("blinn", "strict", 2), ("phong", "hack", 2), ("blinn", "none", 1)]


@pytest.mark.parametrize("corner", list(CORNERS))
def test_corner_scenes_render_without_warnings_or_nans(corner):
    for model, selftest, depth in VARIANTS:
        scene = Scene(**CORNERS[corner]).replace(model=model, selftest=selftest, depth=depth)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a RuntimeWarning from numpy fails here
            num = render_numeric(scene, 33, 31)
            sym = render(scene, 33, 31)
        for out in (num, sym):
            assert np.isfinite(out.radiance).all(), (corner, model, selftest, depth, out.pipeline)
        if corner in WELL_CONDITIONED and selftest != "none":
            led = ledger(sym, num)
            scale = max(1.0, float(np.abs(num.radiance).max()))  # radiance reaches 1e9 in the brightest corner
            assert led.interior_max <= 1e-12 * scale, (corner, led)
            assert led.flips <= 0.01 * led.pixels, (corner, led)
