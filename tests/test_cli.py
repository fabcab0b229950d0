"""The `symcompile` command: PNGs, the ledger, scene files, clear one-line errors."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from symcompile import Scene, render
from symcompile.cli import main


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "symcompile.cli", *args], capture_output=True, text=True)


def test_render_writes_the_png_of_the_image(tmp_path):
    out = tmp_path / "c4.png"
    assert main(["render", "-o", str(out), "--width", "48", "--height", "40"]) == 0
    png = np.asarray(Image.open(out))
    assert png.shape == (40, 48, 3)
    expected = np.round(render(Scene(), 48, 40).image * 255).astype(np.uint8)
    assert np.array_equal(png, expected)


def test_render_numeric_preset_and_overrides(tmp_path, capsys):
    out = tmp_path / "m.png"
    assert main(["render", "-o", str(out), "--preset", "mirror", "--pipeline", "numeric",
                 "--width", "32", "--set", "krf=0.9", "--model", "phong"]) == 0
    assert "numeric render" in capsys.readouterr().out
    assert Image.open(out).size == (32, 32)


def test_raw_nans_are_painted_and_counted(tmp_path, capsys):
    out = tmp_path / "raw.png"
    assert main(["render", "-o", str(out), "--assembly", "raw", "--width", "32"]) == 0
    printed = capsys.readouterr().out
    count = int(printed.split(", ")[-1].split()[0])
    png = np.asarray(Image.open(out))
    assert count > 0 and (png == [255, 0, 255]).all(axis=-1).sum() >= count


def test_ledger_prints_both_numbers(capsys):
    assert main(["ledger", "--width", "64", "--selftest", "hack"]) == 0
    text = capsys.readouterr().out
    assert "interior max |ΔI|:" in text and "branch flips:      0 of 4096" in text
    value = float(text.split("interior max |ΔI|:")[1].split()[0])
    assert 0 <= value <= 1e-12


def test_scene_file_round_trip(tmp_path):
    path = tmp_path / "s.json"
    assert main(["scene", "--preset", "moire", "-o", str(path)]) == 0
    assert Scene.load(path) == Scene.preset("moire")
    assert main(["render", "--scene", str(path), "-o", str(tmp_path / "s.png"), "--width", "16"]) == 0


@pytest.mark.parametrize(("args", "needle"), [
    (["render", "-o", "x.png", "--set", "R=-1"], "R: "),
    (["render", "-o", "x.png", "--width", "0"], "width: "),
    (["render", "-o", "x.png", "--set", "colour=3"], "colour: "),
    (["render", "-o", "x.png", "--set", "krf"], "--set: "),
    (["render", "-o", "x.png", "--pipeline", "numeric", "--assembly", "raw"], "--assembly: "),
    (["render", "-o", "x.png", "--scene", "/nonexistent/scene.json"], "No such file"),
])
def test_errors_are_one_clear_line_and_nonzero(args, needle, tmp_path):
    done = subprocess.run([sys.executable, "-m", "symcompile.cli", *args], capture_output=True,
                          text=True, cwd=tmp_path)
    assert done.returncode == 1
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("symcompile: error: ") and needle in lines[0]
    assert not (tmp_path / "x.png").exists()


def test_unknown_choice_is_a_usage_error():
    done = run("render", "-o", "x.png", "--model", "lambert")
    assert done.returncode == 2 and "invalid choice" in done.stderr
