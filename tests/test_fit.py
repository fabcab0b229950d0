"""`fit`: recovering scene parameters from images (issue 9's tolerances), valid scenes only, the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from symcompile import Scene, fit, render
from symcompile.cli import main
from symcompile.gradients.fit import bounds, load_target
from symcompile.lab.inverse_rendering import COLOURS, b_truth, colour_truth, error


def test_colours_and_mirror_weights_from_a_point_sampled_target():
    start = Scene()
    truth = colour_truth(start)
    seen = []
    result = fit(render(truth, 128, 128), start, COLOURS, callback=lambda i, loss, scene: seen.append((i, loss)))
    assert error(result, truth) <= 1e-8
    assert result.scene.matA == pytest.approx(truth.matA, abs=1e-8)
    assert [i for i, _ in seen] == list(range(len(result.loss)))[: len(seen)] and seen[0][0] == 0
    assert result.loss[0] > 1e-4 and result.loss[-1] < 1e-20
    assert result.iterations == len(result.loss) - 1 and result.seconds > 0


def test_the_floors_mirror_weight_is_refused_where_nothing_is_reflected_and_fitted_where_it_is():
    start = Scene()
    with pytest.raises(ValueError, match="free: krf has no effect on this image"):
        fit(render(colour_truth(start), 32, 32), start, ("krf", "krB", "matB"))
    mirror = Scene.preset("mirror")
    truth = mirror.replace(krf=0.4, krB=0.1, matB=(0.2, 0.5, 0.7))
    assert error(fit(render(truth, 64, 64), mirror, ("krf", "krB", "matB")), truth) <= 1e-8


def test_bs_centre_from_an_antialiased_target_needs_the_boundary_term():
    start = Scene()
    truth = b_truth(start)
    assert np.linalg.norm(np.subtract(truth.Cb, start.Cb)) == pytest.approx(0.05)
    result = fit(render(truth, 128, 128, spp=16), start, ("Cb",), spp=16, max_iterations=12)
    assert error(result, truth) <= 1e-4, result.values


def test_steps_that_leave_the_valid_scenes_are_shortened_not_clamped():
    # the target's B is larger than a B at the start's centre may be (|Cb| > R + R2 needs R2 < 0.4): the fit
    # runs into that rule; the trial scenes beyond it are refused (their steps shortened), none is clamped
    target = render(Scene(Cb=(0.0, 0.0, 1.5), R2=0.45), 48, 48)
    start = Scene(Cb=(0.0, 0.0, 1.4), R2=0.3)
    seen = []
    result = fit(target, start, ("R2",), max_iterations=30, callback=lambda i, loss, scene: seen.append(scene.R2))
    assert result.refused > 0
    assert all(r < 0.4 for r in seen) and 0.39 < result.scene.R2 < 0.4
    assert result.loss[-1] < result.loss[0]


def test_the_largest_radiance_is_reached_by_a_scene_at_the_edge_of_the_working_range():
    """MAX_RADIANCE bounds what a scene can produce: a bright scene in range stays under it."""
    from symcompile.gradients.fit import MAX_RADIANCE

    bright = Scene().replace(ambient=(1e3,) * 3, matA=(1e3,) * 3, matB=(1e3,) * 3, ka=1e3, kd=1e3, ks=1e3,
                             lights=(((5, 5, 10), (1e3,) * 3), ((-6, 2, 8), (1e3,) * 3)), krA=1.0, krB=1.0,
                             krf=1.0, depth=2, shin=1.0)
    peak = render(bright, 48, 48).radiance.max()
    assert 0.05 * MAX_RADIANCE < peak <= MAX_RADIANCE


def test_bounds_are_spec_boxes():
    assert bounds("krf") == (0.0, 1.0) and bounds("matA_g") == (0.0, 1e3) and bounds("L1_b") == (0.0, 1e3)
    assert bounds("R") == (1e-3, 1e3) and bounds("Cb_x") == (-1e4, 1e4) and bounds("shin") == (0.0, 1e4)


@pytest.mark.parametrize("target, match", [
    (np.zeros((8, 8)), "target: must be an \\(H, W, 3\\)"),
    (np.full((8, 8, 3), np.nan), "target: must be finite"),
    (np.full((8, 8, 3), 200, np.uint8), r"target: must be floating-point radiance, got uint8 \(an 8-bit image"),
    (np.ones((8, 8, 3), int), "target: must be floating-point radiance, got int64"),
    # finite but beyond any scene's radiance: it returned after 0 iterations with loss inf and "xtol
    # termination condition is satisfied" (issue 28 item 20)
    (np.full((8, 8, 3), 1e200), r"target: values must lie within ±6.01e\+09, the largest radiance .* got 1e\+200"),
    (np.full((8, 8, 3), -1e150), r"target: values must lie within ±.*, got 1e\+150"),
])
def test_bad_targets_are_refused(target, match):
    with pytest.raises(ValueError, match=match):
        fit(target, Scene(), ("matA",))


@pytest.mark.parametrize("kwargs, error, match", [
    ({"tolerance": "x"}, ValueError, r"^tolerance: must be a number in \(2.2e-16, 1\)"),
    ({"tolerance": 0}, ValueError, "^tolerance: must be a number"),
    ({"tolerance": float("nan")}, ValueError, "^tolerance: must be a number"),
    ({"clip": "no"}, TypeError, "^clip: must be True or False, got str"),  # 'no' clipped, by truthiness
    ({"boundary": None}, TypeError, "^boundary: must be True or False"),
    ({"callback": 3}, TypeError, r"^callback: must be a function callback\(iteration, loss, scene\)"),
])
def test_bad_fit_options_are_refused_before_any_render(kwargs, error, match):
    with pytest.raises(error, match=match):
        fit(np.zeros((8, 8, 3)), Scene(), ("matA",), **kwargs)


def test_a_numpy_true_from_the_callback_stops_and_numpy_integers_count_iterations():
    target = render(Scene().replace(matA=(0.3, 0.3, 0.3)), 16, 16).radiance
    seen = []
    out = fit(target, Scene(), ("matA",), max_iterations=np.int64(5),
              callback=lambda i, loss, s: seen.append(i) or np.float64(loss) < np.float64(1e300))
    assert seen == [0] and "callback" in out.message


def test_cli_fit_refuses_a_16_bit_png(tmp_path):
    from PIL import Image

    ramp = np.linspace(0, 65535, 32 * 32).astype(np.uint16).reshape(32, 32)
    Image.fromarray(ramp).save(tmp_path / "deep.png")
    with pytest.raises(ValueError, match=r"--target: .*deep.png: a I;16 image has more than 8 bits per channel"):
        load_target(str(tmp_path / "deep.png"))


def test_bad_free_names_are_refused():
    with pytest.raises(ValueError, match="free: 'b_on' is a switch"):
        fit(np.zeros((8, 8, 3)), Scene(), ("b_on",))
    with pytest.raises(ValueError, match="free: 'model' is a discrete choice"):
        fit(np.zeros((8, 8, 3)), Scene(), ("matA", "model"))


def test_cli_fit_writes_the_scene_and_the_figure(tmp_path, capsys):
    truth = Scene().replace(matB=(0.2, 0.5, 0.7))
    target = tmp_path / "target.npy"
    np.save(target, render(truth, 32, 32).radiance)
    out = tmp_path / "fitted.json"
    assert main(["fit", "--target", str(target), "--free", "matB", "-o", str(out)]) == 0
    fitted = Scene.load(out)
    assert fitted.matB == pytest.approx(truth.matB, abs=1e-8)
    assert (tmp_path / "fitted.png").stat().st_size > 10_000
    captured = capsys.readouterr()
    assert "iteration 0: loss" in captured.err and "matB_r = " in captured.out
    assert json.loads(out.read_text())["matB"] == list(fitted.matB)


def test_the_projects_own_saved_render_is_a_fit_target(tmp_path, capsys):
    """`symcompile render --save target.npz` then `symcompile fit --target target.npz` failed:
    "cannot identify image file" (issue 28 item 3)."""
    truth = Scene().replace(matB=(0.2, 0.5, 0.7))
    saved = tmp_path / "target.npz"
    assert main(["render", "--width", "32", "--set", "matB=[0.2,0.5,0.7]", "-o", str(tmp_path / "t.png"),
                 "--save", str(saved)]) == 0
    out = tmp_path / "fitted.json"
    assert main(["fit", "--target", str(saved), "--free", "matB", "-o", str(out)]) == 0
    assert Scene.load(out).matB == pytest.approx(truth.matB, abs=1e-8)  # the radiance, not a clipped image
    np.savez(tmp_path / "other.npz", image=np.zeros((4, 4, 3)))
    assert main(["fit", "--target", str(tmp_path / "other.npz"), "--free", "matB", "-o", str(out)]) == 1
    assert "must hold a 'radiance' array (as `symcompile render --save` writes), got image" in capsys.readouterr().err


def test_cli_fit_from_a_png_fits_the_clipped_image(tmp_path):
    from PIL import Image

    truth = Scene().replace(matB=(0.2, 0.5, 0.7))
    image = np.round(np.clip(render(truth, 32, 32).radiance, 0, 1) * 255).astype(np.uint8)
    Image.fromarray(image).save(tmp_path / "target.png")
    out = tmp_path / "fitted.json"
    assert main(["fit", "--target", str(tmp_path / "target.png"), "--free", "matB", "-o", str(out)]) == 0
    assert Scene.load(out).matB == pytest.approx(truth.matB, abs=2e-2)  # 8-bit target: about 1/255


@pytest.mark.parametrize("argv, message", [
    (["--free", "matA", "-o", "x.json"], "--target"),
    (["--target", "missing.npy", "--free", "matA", "-o", "OUT"], "--target: cannot read missing.npy"),
    (["--target", "T", "--free", "b_on", "-o", "OUT"], "--free: 'b_on' is a switch"),
    (["--target", "T", "--free", "matA,,Cb", "-o", "OUT"], "--free: an empty name in 'matA,,Cb'"),
    (["--target", "T", "--free", "matA", "-o", "fitted.txt"], "-o: the fitted scene is a .json file"),
])
def test_cli_fit_errors_are_one_line(tmp_path, capsys, argv, message):
    np.save(tmp_path / "T.npy", np.zeros((4, 4, 3)))
    argv = [a.replace("OUT", str(tmp_path / "o.json")).replace("T", str(tmp_path / "T.npy")) if a in ("T", "OUT")
            else a for a in argv]
    assert main(["fit", *argv]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("symcompile: error: ") and message in err[0]


def test_cli_fit_reports_one_clock_for_its_iterations_and_its_summary(tmp_path, capsys):
    """The iterations said 376 … 392 ms and the summary 33 ms: two clocks, neither named (issue 28 item 6)."""
    import re

    target = tmp_path / "target.npy"
    np.save(target, render(Scene().replace(matB=(0.2, 0.5, 0.7)), 24, 24).radiance)
    assert main(["fit", "--target", str(target), "--free", "matB", "-o", str(tmp_path / "f.json")]) == 0
    captured = capsys.readouterr()
    at = [float(v) for v in re.findall(r"^iteration \d+: loss \S+ \(at ([\d.]+) ms\)$", captured.err, re.M)]
    total, fitting, setup = (float(v) for v in re.search(
        r", ([\d.]+) ms in all: the iterations ([\d.]+) ms, set-up ([\d.]+) ms;", captured.out).groups())
    assert at == sorted(at) and at[-1] <= total * 1.001  # every line on the summary's clock, before its end
    assert abs(fitting + setup - total) <= 0.01 * total + 1
