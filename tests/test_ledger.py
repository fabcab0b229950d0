"""End to end: compiled kernel vs numpy oracle, with docs/scene.md §9's two numbers.

Tolerances are the issue's: default scene and `mirror` at 256², interior
max |ΔI| ≤ 1e-12 and flips ≤ 0.2 %; random valid scenes at 64², ≤ 1e-10 and ≤ 0.5 %.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from symcompile import Scene, ledger, render, render_numeric
from tests.conftest import valid_scenes

VARIANTS = list(itertools.product(("blinn", "phong"), ("strict", "hack"), (0, 1, 2)))


@pytest.mark.parametrize("preset", ["chapter4", "mirror"])
@pytest.mark.parametrize(("model", "selftest", "depth"), VARIANTS)
def test_compiled_matches_oracle(preset, model, selftest, depth):
    scene = Scene.preset(preset).replace(model=model, selftest=selftest, depth=depth)
    sym, num = render(scene, 256, 256, with_t=True), render_numeric(scene, 256, 256)
    led = ledger(sym, num)
    assert led.interior_max <= 1e-12
    assert led.flips <= 0.002 * led.pixels
    agree = ~led.flip_mask
    # ray parameters t and t' too, relatively: a grazing reflected ray's t' = −O_z/V'_z (≈ 80 here)
    # magnifies a one-ulp difference in its origin
    assert (np.abs(sym.t - num.t) / np.maximum(1.0, np.abs(num.t)))[agree].max() <= 1e-12
    # the comparison is not vacuous: every chamber of the primary level is present
    assert set(np.unique(num.pcode & 3)) == {1, 2, 3}
    if depth:
        assert (num.rcode != 0).sum() > 1000


@pytest.mark.parametrize("depth", [1, 2])
def test_selftest_none_differs_only_by_acne(depth):
    """'none' keeps the spawner's ±1e-16 root: pipelines may disagree there, nowhere else."""
    scene = Scene(selftest="none", depth=depth)
    sym, num = render(scene, 256, 256), render_numeric(scene, 256, 256)
    assert np.array_equal(sym.pcode, num.pcode)
    own = (sym.pcode & 3) == (sym.rcode & 3)  # reflected ray re-hit its own sphere
    flipped = sym.rcode != num.rcode
    assert flipped.any() and np.all(own[flipped] | ((num.pcode & 3) == (num.rcode & 3))[flipped])


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(scene=valid_scenes())
def test_random_valid_scenes(scene):
    led = ledger(render(scene, 64, 64), render_numeric(scene, 64, 64))
    assert led.interior_max <= 1e-10
    assert led.flips <= 0.005 * led.pixels


def test_non_square_and_tiny_images_agree():
    scene = Scene.preset("mirror")
    for w, h in ((97, 31), (20, 64), (1, 1)):
        sym, num = render(scene, w, h), render_numeric(scene, w, h)
        assert sym.radiance.shape == (h, w, 3) and sym.pcode.shape == (h, w)
        assert ledger(sym, num).interior_max <= 1e-12


def test_raw_assembly_shows_nans_and_regularized_none():
    scene = Scene()
    raw = render(scene, 128, 128, assembly="raw")
    assert np.isnan(raw.radiance).any(axis=-1).sum() > 0
    for v in itertools.product(("blinn", "phong"), ("strict", "hack", "none"), (0, 1, 2)):
        s = scene.replace(model=v[0], selftest=v[1], depth=v[2])
        assert not np.isnan(render(s, 128, 128).radiance).any()
        assert not np.isnan(render_numeric(s, 128, 128).radiance).any()
    # the ledger does not hide them either
    assert np.isnan(ledger(raw, render_numeric(scene, 128, 128)).interior_max)


def test_bounce_contributes_and_switches_work():
    base = render(Scene(), 64, 64)
    no_bounce = render(Scene(depth=0), 64, 64)
    assert np.abs(base.radiance - no_bounce.radiance).max() > 1e-2
    assert (no_bounce.rcode == 0).all()
    no_b = render(Scene(b_on=False), 64, 64)
    assert not ((no_b.pcode & 3) == 2).any() and not ((no_b.rcode & 3) == 2).any()
    dark = render(Scene(lights_on=(False, False)), 64, 64)
    assert not (dark.pcode & 0b1100).any()
    no_floor = render(Scene(floor_on=False), 64, 64)
    assert not ((no_floor.pcode & 3) == 3).any()
    assert ledger(no_floor, render_numeric(Scene(floor_on=False), 64, 64)).flips == 0


def test_ledger_counts_flips_and_measures_only_agreeing_pixels():
    from symcompile.result import Render

    def fake(rad, pc, rc):
        return Render(np.array(rad, float).reshape(1, 3, 3), np.array([pc], np.uint8), np.array([rc], np.uint8),
                      np.zeros((1, 3, 2)), "test", 0.0)

    a = fake([[0, 0, 0], [1, 1, 1], [5, 5, 5]], [1, 2, 3], [0, 0, 1])
    b = fake([[0, 0, 1e-9], [1, 1, 1], [0, 0, 0]], [1, 2, 3], [0, 0, 2])  # pixel 2 flips (rcode)
    led = ledger(a, b)
    assert led.flips == 1 and led.flip_mask.tolist() == [[False, False, True]]
    assert led.interior_max == pytest.approx(1e-9)  # the flipped pixel's |ΔI| = 5 is not interior
    nan = fake([[np.nan, 0, 0], [1, 1, 1], [5, 5, 5]], [1, 2, 3], [0, 0, 1])
    assert np.isnan(ledger(nan, a).interior_max)
    with pytest.raises(ValueError, match="size"):
        ledger(a, Render(np.zeros((2, 2, 3)), np.zeros((2, 2), np.uint8), np.zeros((2, 2), np.uint8),
                         np.zeros((2, 2, 2)), "test", 0.0))


def test_renders_say_what_they_are_of_and_the_ledger_refuses_mismatches():
    scene = Scene.preset("mirror")
    sym, num = render(scene, 24, 16, spp=4), render_numeric(scene, 24, 16, spp=4)
    assert (sym.scene, sym.spp, num.scene, num.spp) == (scene, 4, scene, 4)
    assert ledger(sym, num).spp == 4 and ledger(sym, num).scene == scene
    with pytest.raises(ValueError, match=r"^renders differ in samples per pixel: spp 4 vs 1"):
        ledger(sym, render_numeric(scene, 24, 16))
    with pytest.raises(ValueError, match=r"^renders are of different scenes \(they differ in krf, magnify\)"):
        ledger(render(scene, 24, 16), render_numeric(scene.replace(krf=0.9, magnify=1.5), 24, 16))
    from symcompile.runtime import render_values, variant_of

    raw = render_values(variant_of(scene), scene.kernel_values(), 24, 16)  # raw numbers: no scene to compare
    assert raw.scene is None and ledger(raw, render_numeric(scene, 24, 16)).flips == 0
    # not a render at all: named, not an AttributeError from inside
    with pytest.raises(TypeError, match=r"^b: must be a render .* got NoneType"):
        ledger(raw, None)
    with pytest.raises(TypeError, match=r"^a: must be a render .* got ndarray"):
        ledger(raw.radiance, raw)
    with pytest.raises(TypeError, match=r"^progress: must be a function progress\(done, total\), or None; got int"):
        render_numeric(scene, 4, 4, progress=5)


@pytest.mark.parametrize("spp", [4, 9])
def test_supersampled_oracle_is_the_mean_of_the_finer_grid_and_matches_the_kernel(spp):
    scene = Scene.preset("mirror").replace(depth=2)
    k = int(spp**0.5)
    fine, coarse = render_numeric(scene, 20 * k, 12 * k), render_numeric(scene, 20, 12, spp=spp)
    mean = fine.radiance.reshape(12, k, 20, k, 3).mean(axis=(1, 3))
    assert np.allclose(coarse.radiance, mean, rtol=0, atol=1e-15)
    assert np.array_equal(coarse.pcode, fine.pcode[k // 2::k, k // 2::k])
    assert np.array_equal(coarse.t, fine.t[k // 2::k, k // 2::k])
    led = ledger(render(scene, 64, 48, spp=spp), render_numeric(scene, 64, 48, spp=spp))
    assert led.interior_max <= 1e-12 and led.flips <= 0.002 * led.pixels


def test_reprs_are_short_and_name_shape_pipeline_scene_and_numbers():
    scene = Scene.preset("mirror").replace(model="phong")
    sym, num = render(scene, 64, 48, spp=4), render_numeric(scene, 64, 48, spp=4)
    text = repr(sym)
    assert text.startswith("Render(symbolic, 64x48, spp 4, ") and "0 NaN pixels" in text
    assert "scene: phong/strict/depth 1, Cb=(1.7, 0, 0.8), R2=0.5, magnify=2" in text
    assert "with t" in repr(num) and "with t" not in text
    assert "array" not in text and len(text) < 300
    led = ledger(sym, num)
    text = repr(led)
    assert text.startswith("Ledger(symbolic vs numeric, 64x48, spp 4: interior max |ΔI| ")
    assert f"{led.flips} flips" in text and "scene: phong/strict" in text
    assert "array" not in text and len(text) < 300
    assert "NaN pixels" in repr(render(Scene(), 16, 16, assembly="raw"))
