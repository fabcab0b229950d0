"""The laboratory's invariants (not its exact values), the `lab` command, the notebook."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from symcompile import Scene, render, render_numeric
from symcompile.cli import main
from symcompile.lab import acne, census, mirror, moire, nan

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("pipeline", ["symbolic", "numeric"])
def test_mirror_flip_holds_on_the_mirror_preset(pipeline):
    m = mirror.measure(Scene.preset("mirror"), 128, pipeline)
    assert m["pixels"] > 0
    assert m["max_dt"] <= 1e-12
    assert m["max_dcolour"] <= 1e-10 and m["same_surface"]


def test_mirror_check_is_vacuous_on_chapter4():
    assert mirror.measure(Scene(), 128, "symbolic")["pixels"] == 0


def test_raw_nans_and_none_after_regularization():
    c = nan.census(Scene(), 64)
    assert c["raw"]["total"] > 0 and c["regularized"]["total"] == 0


@pytest.mark.parametrize("fn", [render, render_numeric], ids=["symbolic", "numeric"])
def test_acne_needs_no_selftest(fn):
    assert acne.acne_mask(fn(Scene(selftest="none"), 96, 96)).sum() > 0
    assert acne.acne_mask(fn(Scene(selftest="strict"), 96, 96)).sum() == 0
    assert acne.acne_mask(fn(Scene(selftest="hack"), 96, 96)).sum() == 0


@pytest.mark.parametrize("scene", list(moire.WINDOWS.values()), ids=list(moire.WINDOWS))
def test_stratified_spp_lowers_moire_error(scene):
    ref = render(scene, 48, 48, spp=256).radiance
    err = {spp: np.sqrt(np.mean((render(scene, 48, 48, spp=spp).radiance - ref) ** 2)) for spp in (1, 16)}
    assert err[16] < err[1]


def test_spp_is_validated_and_averages_strata():
    with pytest.raises(ValueError, match="^spp:"):
        render(Scene(), 8, 8, spp=3)
    fine = render(Scene(), 16, 16)
    coarse = render(Scene(), 8, 8, spp=4)  # 2×2 strata = the pixels of the 2× finer grid
    assert np.allclose(coarse.radiance, fine.radiance.reshape(8, 2, 8, 2, 3).mean(axis=(1, 3)), rtol=0, atol=1e-15)


def test_census_of_the_reflected_discriminant():
    d_refl, disc = census._composed_reflection()
    n_sub, ops_cse = census._cse_ops(disc)
    import sympy as sp

    assert all(sp.count_ops(c) > 50 for c in d_refl)
    assert n_sub > 0 and ops_cse < sp.count_ops(disc)


def test_lab_command_writes_json_and_figures(tmp_path, capsys):
    assert main(["lab", "nan", "--out", str(tmp_path), "--size", "32"]) == 0
    data = json.loads((tmp_path / "nan.json").read_text())
    assert data["numbers"]["blinn/d1"]["raw"]["total"] > 0
    assert (tmp_path / "nan.png").stat().st_size > 0
    assert "Cell 7a" in capsys.readouterr().out


def test_lab_readme_section_is_regenerated_in_place(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("# x\n\nintro\n")
    for _ in range(2):
        assert main(["lab", "mirror", "--out", str(tmp_path / "r"), "--size", "64", "--readme", str(readme)]) == 0
    text = readme.read_text()
    assert text.count("<!-- lab:begin") == 1 and "floor→sphere px" in text and text.startswith("# x")


def test_lab_rejects_bad_size(capsys):
    assert main(["lab", "nan", "--size", "0"]) == 1
    assert "--size" in capsys.readouterr().err


def test_notebook_executes_headless(tmp_path):
    import nbclient
    import nbformat

    nb = nbformat.read(ROOT / "notebooks" / "chapter4.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "interior max |ΔI|" in text and "Cell 8" in text
    assert (tmp_path / "lab-results-notebook" / "mirror.png").exists()
