"""Frames reduced without float64 radiance: the C pass over a band (rgb8, channel sums), `frame_sums` and
`frame_mean` against `render()`, and the banded rgb8 Zarr store against the local render's rgb8.

On dask's threaded scheduler in this process (fast; `tests/test_dask.py` runs the
same routes on a LocalCluster), with the band made small so that a chunk is many bands.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("dask.array", reason="the [dask] extra is not installed: pip install -e '.[dask]'")
pytest.importorskip("distributed")
zarr = pytest.importorskip("zarr")

import dask  # noqa: E402
import dask.array as da  # noqa: E402

import symcompile.dask as sd  # noqa: E402
from symcompile import Scene, render  # noqa: E402
from symcompile.dask import frames  # noqa: E402
from symcompile.images import to_rgb8  # noqa: E402
from symcompile.result import Render  # noqa: E402
from symcompile.runtime import pixels  # noqa: E402
from symcompile.runtime.frame import render_bands as frame_bands  # noqa: E402

MEAN_RTOL = 1e-12  # the brief's bound; pairwise sums of chunks and bands give ~1e-15


@pytest.fixture(autouse=True)
def threads_and_small_bands(monkeypatch):
    monkeypatch.setattr(frames, "BAND_PIXELS", 300)  # a band of a 64-column chunk is 4 rows: many bands a chunk
    with dask.config.set(scheduler="threads"):
        yield


def test_rgb8_in_c_is_to_rgb8_bit_for_bit_on_every_edge():
    rng = np.random.default_rng(27)
    values = rng.uniform(-0.5, 1.5, (4000, 3))
    ties = (np.arange(256) + 0.5) / 255  # products at (and beside) the .5 ties that round to even
    values[:768] = np.concatenate([ties, np.nextafter(ties, 0), np.nextafter(ties, 1)])[:, None]
    values[800:810] = [[np.nan, 0.5, 0.5], [0.2, np.nan, 1.0], [0.1, 0.2, np.nan], [np.inf, -np.inf, -0.0],
                       [np.nan, np.nan, np.nan], [1.0, 0.0, 1e300], [-1e300, 5e-324, 1 - 2**-53],
                       [np.inf, np.nan, 0.0], [0.5 / 255, 1.5 / 255, 254.5 / 255], [2.5 / 255, 3.5 / 255, 1.0]]
    image = values.reshape(50, 80, 3)
    np.testing.assert_array_equal(pixels.rgb8(image), to_rgb8(image))
    out = np.empty((50, 80, 3), np.uint8)
    assert pixels.rgb8(image, out) is out


def test_channel_sums_are_numpys_and_carry_nans():
    rng = np.random.default_rng(5)
    for n in (0, 1, 3, 127, 128, 129, 1000, 100_003):
        x = rng.uniform(0, 2, (n, 3))
        expected = np.array([np.sum(x[:, k]) for k in range(3)])
        np.testing.assert_allclose(pixels.channel_sums(x), expected, rtol=1e-15, atol=0)
    x = rng.uniform(0, 1, (10, 7, 3))
    x[3, 4, 1] = np.nan
    sums = pixels.channel_sums(x)
    assert np.isnan(sums[1]) and np.isfinite(sums[[0, 2]]).all()


@pytest.mark.parametrize("call,message", [
    (lambda: pixels.channel_sums(np.zeros((4, 2))), "radiance: must be a C-contiguous float64 array of RGB"),
    (lambda: pixels.channel_sums(np.zeros((4, 3), np.float32)), "radiance: must be a C-contiguous float64"),
    (lambda: pixels.channel_sums(np.zeros((4, 6))[:, :3]), "radiance: must be a C-contiguous"),
    (lambda: pixels.rgb8(np.zeros((4, 3)), np.zeros((4, 3))), "out: must be a writable C-contiguous uint8"),
    (lambda: pixels.rgb8(np.zeros((4, 3)), np.zeros((5, 3), np.uint8)), "out: must hold 4 pixels, holds 5"),
])
def test_the_c_pass_refuses_bad_arrays_naming_them(call, message):
    with pytest.raises(ValueError, match=message):
        call()


FRAMES = [  # (scene, width, height, chunks, spp, assembly)
    (Scene(), 203, 157, 64, 1, "regularized"),
    (Scene.preset("mirror"), 131, 97, (40, 33), 4, "regularized"),
    (Scene(selftest="hack", depth=2, model="phong"), 90, 120, (17, 128), 9, "regularized"),
    (Scene.preset("moire"), 37, 9, (1, 5), 1, "regularized"),  # one-pixel-high chunks
    (Scene(), 64, 48, 1000, 1, "regularized"),  # one chunk bigger than the frame
]


@pytest.mark.parametrize("scene,width,height,chunks,spp,assembly", FRAMES,
                         ids=["203x157-c64", "mirror-spp4", "phong-hack-d2-spp9", "moire-1x5", "one-chunk"])
def test_frame_mean_is_the_renders_mean(scene, width, height, chunks, spp, assembly):
    local = render(scene, width, height, spp=spp, assembly=assembly)
    expected = local.radiance.mean(axis=(0, 1))
    mean = sd.frame_mean(scene, width, height, chunks=chunks, spp=spp, assembly=assembly)
    assert mean.shape == (3,) and mean.dtype == np.float64
    np.testing.assert_allclose(mean.compute(), expected, rtol=MEAN_RTOL, atol=0)
    sums = sd.frame_sums(scene, width, height, chunks=chunks, spp=spp, assembly=assembly)
    rows, cols = (chunks, chunks) if isinstance(chunks, int) else chunks
    assert sums.shape == (-(-height // min(rows, height)), -(-width // min(cols, width)), 3)
    block = sums.compute()[-1, -1]  # the last chunk (the frame's bottom-right corner, partial when it does not divide)
    r0, c0 = (sums.shape[0] - 1) * min(rows, height), (sums.shape[1] - 1) * min(cols, width)
    np.testing.assert_allclose(block, local.radiance[r0:, c0:].sum(axis=(0, 1)), rtol=MEAN_RTOL, atol=0)


def test_frame_mean_of_the_raw_assembly_is_nan_as_numpys():
    local = render(Scene(), 64, 48, assembly="raw")
    assert np.isnan(local.radiance).any()
    np.testing.assert_array_equal(sd.frame_mean(Scene(), 64, 48, chunks=16, assembly="raw").compute(),
                                  local.radiance.mean(axis=(0, 1)))


@pytest.mark.parametrize("assembly", ["regularized", "raw"])
def test_banded_rgb8_zarr_store_is_the_local_rgb8_bit_for_bit(tmp_path, assembly):
    scene, width, height = Scene.preset("mirror"), 150, 70
    local = render(scene, width, height, assembly=assembly)
    path = sd.write_zarr(sd.render_array(scene, width, height, chunks=(32, 64), field="rgb8", assembly=assembly),
                         tmp_path / "frame.zarr")
    np.testing.assert_array_equal(zarr.open_array(str(path), mode="r")[:], to_rgb8(local.radiance))
    for field in ("pcode", "rcode"):
        np.testing.assert_array_equal(sd.render_array(scene, width, height, chunks=(32, 64), field=field,
                                                      assembly=assembly).compute(), getattr(local, field))


def test_an_all_black_chunk_is_stored_and_read_back(tmp_path):
    # write_empty_chunks: a chunk equal to the fill value (0) is written too, and reads back the same
    zeros = da.zeros((20, 30, 3), dtype=np.uint8, chunks=(10, 15, 3))
    path = sd.write_zarr(zeros, tmp_path / "black.zarr")
    assert len([f for f in path.rglob("*") if f.is_file() and f.name != "zarr.json"]) == 4  # every chunk stored
    np.testing.assert_array_equal(zarr.open_array(str(path), mode="r")[:], np.zeros((20, 30, 3), np.uint8))


@pytest.mark.parametrize("kwargs,message", [
    ({"scene": "chapter4"}, "scene: must be a symcompile.Scene"),
    ({"width": 0}, "width: must be >= 1"),
    ({"height": 2.5}, "height: must be a positive integer"),
    ({"chunks": 0}, "chunks: must be a positive integer"),
    ({"chunks": (4, -1)}, "chunks: must be a positive integer"),
    ({"spp": 3}, "spp: must be a perfect square"),
    ({"assembly": "smooth"}, "assembly: must be one of"),
    ({"threads": 0}, "threads: must be a positive integer"),
])
@pytest.mark.parametrize("reduction", [sd.frame_mean, sd.frame_sums])
def test_frame_reductions_refuse_bad_arguments_naming_them(reduction, kwargs, message):
    args = {"scene": Scene(), "width": 32, "height": 24, **kwargs}
    with pytest.raises((ValueError, TypeError), match=message):
        reduction(**args)


@pytest.mark.parametrize("spp,threads,assembly", [(1, 1, "regularized"), (1, 2, "raw"), (4, 1, "regularized"),
                                                  (9, 2, "regularized")])
def test_render_bands_are_the_windows_render_bit_for_bit(spp, threads, assembly):
    scene, width, height, window = Scene.preset("mirror"), 160, 120, (13, 110, 7, 150)  # 97 rows: a partial band
    local = render(scene, width, height, spp=spp, assembly=assembly, window=window)
    out = Render(np.empty((10, 143, 3)), np.empty((10, 143), np.uint8), np.empty((10, 143), np.uint8),
                               None, "symbolic", 0.0)
    seen = np.zeros(97, dtype=int)
    for at, band in frame_bands(scene, width, height, window, out, spp=spp, assembly=assembly, threads=threads):
        n = band.radiance.shape[0]
        assert n == min(10, 97 - at) and np.shares_memory(band.radiance, out.radiance)
        np.testing.assert_array_equal(band.radiance, local.radiance[at:at + n])
        np.testing.assert_array_equal(band.pcode, local.pcode[at:at + n])
        np.testing.assert_array_equal(band.rcode, local.rcode[at:at + n])
        seen[at:at + n] += 1
    assert (seen == 1).all()


def test_render_bands_refuses_a_bad_buffer_or_window_naming_it():
    scene = Scene()
    good = render(scene, 40, 4)
    with pytest.raises(ValueError, match="out: must be a Render without t of the window's 30 columns"):
        next(frame_bands(scene, 40, 30, (0, 30, 10, 40), good))
    with pytest.raises(ValueError, match="window: rows must satisfy"):
        next(frame_bands(scene, 40, 30, (0, 31, 0, 40), good))
    shared = Render(good.radiance, good.pcode, good.pcode, None, "symbolic", 0.0)
    with pytest.raises(ValueError, match="out: pcode and rcode share memory"):
        next(frame_bands(scene, 40, 30, (0, 30, 0, 40), shared))
