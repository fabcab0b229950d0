"""The laboratory's invariants (not its exact values), the `lab` command, the notebook."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from symcompile import Scene, lab, ledger, render, render_numeric
from symcompile.cli import main
from symcompile.lab import acne, census, figures, ledger_table, mirror, moire, nan
from symcompile.lab.common import Result
from symcompile.oracle.numeric import pixel_centres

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


def test_moire_preset_aliases():
    """One sample per pixel on the preset's window is far off the 256-sample mean; 16 samples are not.

    Tolerances: stratified k×k sampling lowers the error of a sub-pixel pattern at least as 1/√spp
    (4x from spp 1 to 16) and of sharp edges as spp^(-3/4) (8x); the reference's own error (spp 256)
    only narrows the gap, so a 3x bound keeps a margin under both.  The absolute bound 0.01 is a
    factor > 10⁵ above a window with nothing to alias (the control: about 3e-8) and below what
    docs/scene.md §11 states for finer pixels (0.024 at 256²; coarser pixels hold more checker periods each).
    """
    m = moire.measure(Scene.preset("moire"), 64, spps=(1, 16), reference_spp=256)
    assert m["reflected_floor_pixels"] > 0 and m["parity_edges"] > 0
    assert m["spp1"]["rms"] > 0.01
    assert m["spp1"]["rms"] > 3 * m["spp16"]["rms"]
    control = moire.measure(moire.WINDOWS[moire.CONTROL], 32, spps=(1,), reference_spp=16)
    assert control["reflected_floor_pixels"] == 0 and control["spp1"]["rms"] < 1e-6


def test_moire_preset_matches_spec_measurement():
    """docs/scene.md §11: RMS |spp 1 − spp 64| ≈ 0.024 at 256².

    Stratified sampling is deterministic (no random numbers), so the value is a function of the scene
    alone, and both pipelines agree to ~1e-14: the only slack needed is the specification's rounding to two figures
    (±0.0005); ±0.001 allows for that and nothing else.
    """
    scene = Scene.preset("moire")
    value = moire.rms(render(scene, 256, 256, spp=1).radiance, render(scene, 256, 256, spp=64).radiance)
    assert abs(value - 0.024) <= 1e-3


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


def test_lab_page_section_is_regenerated_in_place(tmp_path):
    page = tmp_path / "lab.md"
    page.write_text("# x\n\nintro\n")
    for _ in range(2):
        assert main(["lab", "mirror", "--out", str(tmp_path / "r"), "--size", "64", "--page", str(page)]) == 0
    text = page.read_text()
    assert text.count("<!-- lab:begin") == 1 and "floor→sphere px" in text and text.startswith("# x")
    # another experiment's run keeps the mirror entry (it replaced the whole section), in the chapter's order
    assert main(["lab", "nan", "--out", str(tmp_path / "r"), "--size", "16", "--page", str(page)]) == 0
    section = page.read_text().split("<!-- lab:begin")[1].split("<!-- lab:end -->")[0]
    assert section.count("### mirror:") == 1 and section.count("### nan:") == 1
    assert section.index("### mirror:") < section.index("### nan:") and "floor→sphere px" in section
    assert section.count("Measured on ") == 2  # each entry names where, when and at what load it was measured
    assert section.count("load average") == 2


def test_the_lab_page_holds_every_generated_section_and_the_readme_none():
    """The generated sections live in docs/lab.md (regenerated there by `lab … --page docs/lab.md`); the
    README links to the page instead of holding them."""
    page = (ROOT / lab.PAGE).read_text()
    for key in ("lab", "gallery", "ledger-default", "gradients", "fit"):
        assert page.count(f"<!-- {key}:begin") == 1 and page.count(f"<!-- {key}:end -->") == 1, key
    assert ":begin" not in (ROOT / "README.md").read_text()
    assert "docs/lab.md" in (ROOT / "README.md").read_text()


def test_lab_rejects_bad_size(capsys):
    assert main(["lab", "nan", "--size", "0"]) == 1
    assert "--size" in capsys.readouterr().err


def test_lab_checks_its_paths_before_running(tmp_path, capsys):
    """--page (then --readme) was checked after the experiment had run and written (a raw Errno line); --out
    made a whole missing tree; an --out that is a file was a raw Errno 17."""
    (tmp_path / "file").write_text("x")
    for argv, message in ((["--out", str(tmp_path / "no" / "such" / "dir")], "--out: folder "),
                          (["--out", str(tmp_path / "file")], "--out: "),
                          (["--out", str(tmp_path / "o"), "--page", str(tmp_path / "no" / "R.md")], "--page: "),
                          (["--out", str(tmp_path / "o"), "--page", str(tmp_path)], "--page: ")):
        assert main(["lab", "nan", "--size", "8", *argv]) == 1
        captured = capsys.readouterr()
        assert captured.err.startswith(f"symcompile: error: {message}") and captured.err.count("\n") == 1
        assert captured.out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]  # nothing ran, nothing was made


def test_lab_without_matplotlib_names_the_extra(tmp_path, capsys, monkeypatch):
    for name in ("matplotlib", "matplotlib.figure"):
        monkeypatch.setitem(sys.modules, name, None)  # `import matplotlib…` now raises ImportError
    assert main(["lab", "nan", "--out", str(tmp_path), "--size", "8"]) == 1
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and "symcompile[lab]" in captured.err and "matplotlib" in captured.err
    assert captured.out == "" and not list(tmp_path.iterdir())  # stopped before anything ran
    with pytest.raises(ImportError, match="symcompile\\[lab\\]"):
        lab.run("nan", tmp_path, 8)


def test_figure_axes_are_spec_image_plane_coordinates():
    scene = Scene.preset("moire")
    x, y = pixel_centres(scene, 40, 30)
    left, right, bottom, top = figures.extent(scene, 40, 30)
    s = (right - left) / 40
    assert np.isclose((top - bottom) / 30, s)  # square pixels: aspect 1
    assert np.allclose([left + s / 2, right - s / 2, top - s / 2, bottom + s / 2],
                       [x[0, 0], x[0, -1], y[0, 0], y[-1, 0]], rtol=0, atol=1e-12)
    box = figures.bounding_box(np.pad(np.ones((2, 3), bool), ((5, 23), (10, 27))), pad=1)
    sub = figures.extent(scene, 40, 30, box)
    assert np.isclose(sub[0], x[0, box[1].start] - s / 2) and np.isclose(sub[3], y[box[0].start, 0] + s / 2)


def test_figures_have_titles_colour_bars_and_keys(tmp_path):
    fig, axes = figures.figure("a title", "a caption", 1, 2)
    scene = Scene()
    figures.show_map(fig, axes[0, 0], np.array([[0.0, 1e-15], [1e-3, np.nan]]), scene, "map", "|ΔI|", log=True)
    labels = np.array([[0, 1], [1, 1]])
    figures.show_categories(axes[0, 1], labels, {1: ("one", "tab:red"), 0: ("zero", None)}, scene, "key")
    assert fig.get_suptitle() == "a title" and any(t.get_text() == "a caption" for t in fig.texts)
    assert len(axes[0, 0].child_axes) == 1 and not axes[0, 1].child_axes  # the map's colour bar, inset
    assert [t.get_text() for t in axes[0, 1].get_legend().get_texts()] == ["one (3 px)", "zero (1 px)"]
    assert axes[0, 0].get_xlabel() == "x (image plane)" and axes[0, 0].get_title() == "map"
    from PIL import Image

    figures.save(fig, tmp_path / "f.png")
    assert Image.open(tmp_path / "f.png").size == (round(fig.get_figwidth() * figures.DPI),
                                                   round(fig.get_figheight() * figures.DPI))


def test_gallery_and_ledger_blocks_are_regenerated_in_place(tmp_path):
    page = tmp_path / "lab.md"
    page.write_text("# x\n\n## Gallery\n\n<!-- gallery:begin -->\nold\n<!-- gallery:end -->\n\n## tail\n")
    for _ in range(2):
        assert main(["lab", "gallery", "--out", str(tmp_path / "pics"), "--size", "16", "--page", str(page)]) == 0
    text = page.read_text()
    assert text.count("<!-- gallery:begin") == 1 and "old" not in text and text.endswith("## tail\n")
    assert "](pics/gallery.png)" in text and (tmp_path / "pics" / "gallery.png").exists()
    rows = [line.split("|")[1].strip() for line in text.splitlines() if line.startswith("| ")]
    assert rows.count("preset") == 3 and rows.count("raw assembly") == 3 and len(rows) == 2 + 12  # header, rule
    # the ledger block holds what `symcompile ledger` prints (run as `python -m symcompile`), not typed
    result = Result("ledger", "t", [], [], {}, blocks={ledger_table.PAGE_BLOCK: ledger_table.page_block})
    lab.update_page(page, [result], tmp_path)
    led = ledger(render(Scene(), 256, 256), render_numeric(Scene(), 256, 256))
    block = page.read_text().split("<!-- ledger-default:begin")[1].split("<!-- ledger-default:end -->")[0]
    assert f"interior max |ΔI|: {led.interior_max:.3e}" in block and "selftest=hack" in block
    assert page.read_text().count("<!-- gallery:begin") == 1  # the other block is left alone


def test_the_ledger_block_runs_the_command_in_a_child_process():
    """lab/ledger_table.py imported the CLI (which imports the lab): it now runs `python -m symcompile`."""
    import ast

    tree = ast.parse((ROOT / "symcompile" / "lab" / "ledger_table.py").read_text())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not any(name and name.startswith("symcompile.cli") for name in imported)
    assert ledger_table.symcompile_stdout(["--version"]).startswith("symcompile ")
    with pytest.raises(RuntimeError, match="exited 1: symcompile: error: width: "):
        ledger_table.symcompile_stdout(["ledger", "--width", "0"])


def test_committed_notebook_is_executed_and_small():
    import nbformat

    nb = nbformat.read(ROOT / "notebooks" / "chapter4.ipynb", as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and [c.execution_count for c in code] == list(range(1, len(code) + 1))  # run in order, once
    assert all(c.outputs for c in code[1:])  # every cell but the imports shows something
    assert not any(o.output_type == "error" for c in code for o in c.outputs)
    assert (ROOT / "notebooks" / "chapter4.ipynb").stat().st_size < 1_000_000
    assert all(len(o.get("text", "")) < 5000 for c in code for o in c.outputs)  # tables, never arrays


def test_notebook_executes_headless(tmp_path):
    import nbclient
    import nbformat

    nb = nbformat.read(ROOT / "notebooks" / "chapter4.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "interior max |ΔI|" in text and "Cell 8" in text
    assert (tmp_path / "lab-results-notebook" / "mirror.png").exists()


def _captured_figures(monkeypatch) -> list:
    from symcompile.lab import figures

    drawn: list = []
    monkeypatch.setattr(figures, "save", lambda fig, path: drawn.append(fig) or path.name)
    return drawn


def test_the_nan_figures_legend_covers_no_bar(tmp_path, monkeypatch):
    """The legend of nan.png sat on the bars (issue 28 item 10)."""
    pytest.importorskip("matplotlib")
    from symcompile.lab import nan

    drawn = _captured_figures(monkeypatch)
    nan.run(tmp_path, 24)
    [fig] = drawn
    fig.canvas.draw()
    bars_ax = next(ax for ax in fig.axes if ax.patches)
    box = bars_ax.get_legend().get_window_extent()
    assert bars_ax.patches and not any(box.overlaps(bar.get_window_extent()) for bar in bars_ax.patches)


def test_the_convergence_figure_labels_both_panels_with_the_runs_k(monkeypatch, tmp_path):
    """The right panel of gradients_convergence.png said 2×10⁰, 3×10⁰ where the left said 2/4/8 (item 10)."""
    import json

    pytest.importorskip("matplotlib")
    from symcompile.lab import gradients

    numbers = json.loads((ROOT / "docs" / "gradients" / "gradients.json").read_text())["numbers"]
    drawn = _captured_figures(monkeypatch)
    gradients._convergence_figure(tmp_path, numbers["disc"], numbers["boundary"])
    [fig] = drawn
    fig.canvas.draw()
    for ax, rows in zip(fig.axes[:2], (numbers["disc"], numbers["boundary"])):
        ks = sorted({int(r["k"]) for r in rows})
        assert [t.get_text() for t in ax.get_xticklabels()] == [str(k) for k in ks], ax.get_title()


def test_filter_experiment_measures_both_views(tmp_path):
    """The `filter` experiment at a small size: every (filter, spp) row, the figure, sentences from numbers."""
    from symcompile.lab import box_filter

    result = box_filter.run(tmp_path, size=40, spps=(1, 4), reference_spp=16)
    assert len(result.rows) == len(box_filter.VIEWS) * 2 and len(result.headers) == 10
    assert (tmp_path / "box_filter.png").stat().st_size > 10_000
    for label in box_filter.VIEWS:
        runs = result.numbers[label]["runs"]
        assert runs["box_spp1"]["rms"] < runs["none_spp1"]["rms"]  # the moire and mirror floors alias at spp 1
        assert 0 <= runs["box_spp1"]["rms_from_edges"] <= runs["box_spp1"]["rms"]
        box = runs["box_spp1"]  # the two parts add in squares to the whole
        assert abs(box["rms_from_edges"] ** 2 + box["rms_from_rest"] ** 2 - box["rms"] ** 2) <= 1e-12
    assert len(result.findings) == 2 and "box spp 1 RMS" in result.findings[0]


def test_edge_pixels_ignore_checker_parity():
    from symcompile.lab import box_filter

    pcode = np.full((5, 5), 3 | 4, dtype=np.uint8)
    pcode[:, 3:] |= 16  # the checker's parity changes: no edge
    rcode = np.zeros_like(pcode)
    assert not box_filter.edge_pixels(pcode, rcode).any()
    pcode[2, 2] = 1  # sphere A: an edge around it
    assert box_filter.edge_pixels(pcode, rcode).sum() == 9
