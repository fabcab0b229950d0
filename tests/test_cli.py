"""The `symcompile` command: PNGs, the ledger, scene files, clear one-line errors."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import symcompile
from symcompile import Scene, cli, render
from symcompile.cli import main
from symcompile.images import to_rgb8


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
    (["render", "-o", "x.png", "--set", "depth=2", "--depth", "0"], "--set depth=… and --depth both set depth"),
    (["render", "-o", "x.png", "--set", "krf=0.5", "--set", "krf=0.6"], "--set: krf is set twice"),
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
    # one line and exit 1, as the README promises for every error (argparse's own way is a usage dump, exit 2)
    assert done.returncode == 1 and "invalid choice" in done.stderr
    assert done.stderr.strip().splitlines() == [
        "symcompile: error: --model: invalid choice: 'lambert' (choose from 'blinn', 'phong')"]


def test_help_and_version_exit_zero():
    done = run("render", "--help")
    assert done.returncode == 0 and done.stdout.startswith("usage: symcompile render") and "--spp" in done.stdout
    done = run("--version")
    assert done.returncode == 0 and done.stdout.strip() == f"symcompile {symcompile.__version__}"


def _error(capsys, args: list[str]) -> str:
    """Run in-process; the one stderr line of a failing command."""
    assert main(args) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("symcompile: error: "), lines
    return lines[0].removeprefix("symcompile: error: ")


@pytest.fixture()
def files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "adir").mkdir()
    (tmp_path / "binary.json").write_bytes(bytes(range(256)))
    (tmp_path / "afile").write_text("not a folder")
    return tmp_path


@pytest.mark.parametrize(("args", "message"), [
    (["--scene", "nosuch.json"], "--scene: cannot read nosuch.json: No such file or directory"),
    (["--scene", "adir"], "--scene: cannot read adir: Is a directory"),
    (["--scene", "binary.json"], "--scene: binary.json is not UTF-8 text (a scene file is JSON)"),
    (["-o", "adir"], "-o: adir is a folder; name a file to write"),
    (["-o", "missing/x.png"], "-o: folder missing does not exist (create it first)"),
    (["-o", "afile/x.png"], "-o: afile is not a folder"),
    (["-o", "x.txt"], "-o: an image file name must end in one of .bmp, .jpeg, .jpg, .png, .ppm, .tif, .tiff"),
    (["-o", "x"], "-o: an image file name must end in one of"),
    (["--save", "x.txt"], "--save: must name a .npz file, got x.txt"),
    (["--save", "adir"], "--save: adir is a folder; name a file to write"),
    (["--spp", "3"], "spp: must be a perfect square in [1, 1024]"),
    (["--spp", "65536"], "spp: must be a perfect square in [1, 1024]"),
    (["--width", "100000"], "width/height/spp: a 100000x100000 symbolic render at spp 1 needs "),
    (["--width", "20000", "--pipeline", "numeric"], "width/height/spp: a 20000x20000 numeric render"),
    (["--set", "R=nan"], "R: must be a finite real number, got 'nan'"),
    (["--set", "R=NaN"], "R: must be a finite real number, got nan"),
    (["--set", "Cb=abc"], "Cb: must be a sequence of 3 numbers, got 'abc'"),
    (["--set", "magnify=1e300"], "magnify: must lie in [0.0001, 10000] (docs/scene.md §2 working range), got 1e+300"),
    (["--width", "abc"], "--width: invalid int value: 'abc'"),
    (["--threads", "0"], "--threads: must be a positive integer, got 0"),
    (["--filter", "gauss"], "--filter: invalid choice: 'gauss' (choose from 'none', 'box')"),
    (["--filter", "box", "--assembly", "raw"], "--filter: box needs --assembly regularized"),
    (["--filter", "box", "-o", "x.zarr"], "--filter: box is for a render in this process"),
])
def test_bad_input_is_one_line_naming_the_parameter(files, capsys, args, message):
    if "-o" not in args:
        args = ["-o", "x.png", *args]
    assert _error(capsys, ["render", *args]).startswith(message)
    assert sorted(p.name for p in files.iterdir()) == ["adir", "afile", "binary.json"]  # nothing written


def test_scene_has_no_size_options_and_refuses_bad_outputs(files, capsys):
    assert _error(capsys, ["scene", "--width", "3"]) == "unrecognized arguments: --width 3"
    assert _error(capsys, ["scene", "-o", "adir"]) == "-o: adir is a folder; name a file to write"
    assert _error(capsys, ["scene", "-o", "no/s.json"]).startswith("-o: folder no does not exist")


@pytest.mark.parametrize(("cache", "message"), [
    ("afile", "SYMCOMPILE_CACHE: {root}/afile is not a folder"),
    ("afile/sub", "SYMCOMPILE_CACHE: cannot create {root}/afile/sub: {root}/afile is not a folder"),
])
def test_an_unusable_kernel_cache_is_named(files, capsys, monkeypatch, cache, message):
    monkeypatch.setenv("SYMCOMPILE_CACHE", str(files / cache))
    assert _error(capsys, ["render", "-o", "x.png", "--width", "8"]) == message.format(root=files)
    assert _error(capsys, ["ledger", "--width", "8"]) == message.format(root=files)


def test_an_os_error_inside_the_cache_is_named(tmp_path, monkeypatch):
    from symcompile.cli.common import cache_error as _cache_error

    monkeypatch.setenv("SYMCOMPILE_CACHE", str(tmp_path / "ro"))
    err = PermissionError(13, "Permission denied", str(tmp_path / "ro" / "_symc_x.so"))
    assert _cache_error(err) == f"SYMCOMPILE_CACHE: cannot use {tmp_path / 'ro'}: Permission denied"
    assert _cache_error(PermissionError(13, "Permission denied", "/elsewhere")) is None


@pytest.mark.parametrize(("name", "fmt"), [("a.jpg", "JPEG"), ("a.JPEG", "JPEG"), ("a.tif", "TIFF"),
                                           ("a.bmp", "BMP"), ("a.webp", "WEBP"), ("a.ppm", "PPM")])
def test_the_suffix_picks_the_image_format(tmp_path, capsys, name, fmt):
    out = tmp_path / name
    assert main(["render", "-o", str(out), "--width", "24", "--height", "16"]) == 0
    with Image.open(out) as img:
        assert img.format == fmt and img.size == (24, 16) and img.mode == "RGB"
        if fmt != "JPEG":  # lossless: the very pixels of the PNG
            assert np.array_equal(np.asarray(img), to_rgb8(render(Scene(), 24, 16).radiance))


def test_save_writes_every_array_of_the_render(tmp_path, capsys):
    out, arrays = tmp_path / "r.png", tmp_path / "r.npz"
    assert main(["render", "-o", str(out), "--save", str(arrays), "--width", "20", "--height", "12",
                 "--spp", "4", "--preset", "mirror"]) == 0
    expected = render(Scene.preset("mirror"), 20, 12, spp=4, with_t=True)
    with np.load(arrays) as saved:
        assert sorted(saved) == ["pcode", "radiance", "rcode", "t"]
        for name in saved:
            assert np.array_equal(saved[name], getattr(expected, name)), name
    assert not list(tmp_path.glob(".*tmp"))  # written atomically
    printed = capsys.readouterr().out
    assert f"(arrays in {arrays})" in printed and " ms" in printed


def test_ledger_spp_and_timings_in_ms(capsys):
    assert main(["ledger", "--width", "32", "--spp", "4"]) == 0
    text = capsys.readouterr().out
    assert "32x32 spp 4\n" in text and "branch flips:      0 of 1024" in text
    last = text.strip().splitlines()[-1]
    assert last.startswith("symbolic ") and last.endswith(" ms") and ", numeric " in last


def test_slow_work_is_announced_and_timed_on_stderr(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(cli.common, "SLOW_SECONDS", 0.0)
    assert main(["render", "-o", str(tmp_path / "a.png"), "--width", "16", "--pipeline", "numeric"]) == 0
    err = capsys.readouterr().err
    assert "rendering 16x16 (numeric, spp 1) …" in err and "rendered 16x16 (numeric) in " in err
    assert f"writing {tmp_path / 'a.png'} …" in err and f"wrote {tmp_path / 'a.png'} in " in err


def test_show_prints_the_generated_c_the_assignments_and_the_census(capsys):
    from symcompile.jit.scene_kernels import committed_path
    from symcompile.variant import Variant

    variant = Variant(depth=0)
    assert main(["show", variant.name, "--what", "c"]) == 0
    assert capsys.readouterr().out == committed_path(variant).read_text() + "\n"
    assert main(["show", variant.name]) == 0
    text = capsys.readouterr().out
    for title in ("generated C", "assignments after the passes", "census"):
        assert f"// ===== {variant.name}: {title}" in text
    census_lines = text.split(": census =====\n")[1].splitlines()
    assert census_lines[0].startswith("derived ") and census_lines[1].startswith("after the passes ")
    assert "DAG " in census_lines[1] and " = " in text.split("assignments after the passes")[1]
    assert _error(capsys, ["show", "blinn_strict_d9_regularized"]).startswith("VARIANT: must be MODEL_SELFTEST")


def test_a_reader_that_closes_the_pipe_ends_the_command_quietly():
    """`symcompile show … | head -1` said "symcompile: error: [Errno 32] Broken pipe" and exited 1."""
    proc = subprocess.Popen([sys.executable, "-m", "symcompile.cli", "scene"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the command prints
    stderr = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == cli.BROKEN_PIPE and stderr == ""


def test_the_ledger_explains_a_nan_and_says_what_a_flip_is(capsys):
    """Under the raw assembly the ledger printed `nan` and a flip count with no word of either (item 4)."""
    assert main(["ledger", "--assembly", "raw", "--width", "32"]) == 0
    out = capsys.readouterr().out
    interior = next(line for line in out.splitlines() if line.startswith("interior max"))
    assert interior.startswith("interior max |ΔI|: nan (NaN radiance in pixels whose chambers agree: ")
    assert " in the numeric render; the raw assembly multiplies a NaN by 0" in interior
    assert "a flip is a pixel whose primary or reflected chamber differs between the pipelines" in out
    assert main(["ledger", "--width", "32"]) == 0
    assert "NaN radiance" not in capsys.readouterr().out


def test_depth_three_is_explained_where_it_is_named(capsys):
    """`show … _d3_` worked and its error listed depth 0|1|2|3, while `render --depth 3` was refused with no
    word why (issue 28 item 6)."""
    assert main(["show", "nope"]) == 1
    assert "depth 0|1|2|3: 3 is only the mirror flip's kernel, docs/scene.md §10" in capsys.readouterr().err
    assert main(["render", "--depth", "3", "-o", "x.png"]) == 1
    assert "--depth: invalid choice: 3" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["render", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "a depth-3 kernel exists only for the mirror flip, docs/scene.md §10" in help_text


def test_filter_box_renders_and_ledgers(files, capsys):
    assert main(["ledger", "--preset", "moire", "--filter", "box", "--width", "48"]) == 0
    out = capsys.readouterr().out
    assert "filter=box" in out and "branch flips:      0 of 2304" in out
    value = float(out.split("interior max |ΔI|: ")[1].split()[0])
    assert value <= 1e-12
    assert main(["render", "--preset", "moire", "--filter", "box", "--width", "32", "-o", "f.png",
                 "--save", "f.npz"]) == 0
    point = symcompile.render(symcompile.Scene.preset("moire"), 32, 32).radiance
    saved = np.load(files / "f.npz")["radiance"]
    assert saved.shape == point.shape and not np.array_equal(saved, point)
