"""Large calls with many outputs (emit/streams.py): stored in groups through a stage, with non-temporal
stores, they give the same bits as stored block by block.

Each kernel is built twice, streaming every call (`-DSYMC_STREAM_BYTES=0`) and never (a threshold
no call reaches), and called on the same values; every output must match bit for bit.  The
cases cover where a group starts (the outputs' place in their cache lines, 0-7 doubles), a
row's elements before the first group and after the last whole block, several tiles and rows,
two threads, and outputs at different places in their lines (not streamed: the fallback).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from symcompile import compile

x, y = sp.symbols("x y")
RNG = np.random.default_rng(7)


def _inline_exprs() -> list[sp.Expr]:
    """> 64 one-value outputs (stored through a table) in one C function."""
    return [sp.sin(x * (k + 1)) * y + k for k in range(90)] + [sp.Integer(k % 2) for k in range(30)] + [x * y]


def _segmented_exprs() -> list[sp.Expr]:
    """The same in segment functions (> 2000 assignments): outputs from slots, numbers and inputs."""
    chain = [x]
    for k in range(700):
        chain.append(sp.sin(chain[-1]) * y + (k % 5))
    return [chain[7 * k] for k in range(100)] + [sp.Integer(k % 3) for k in range(20)] + [y * x + 1, x]


def _builds(monkeypatch, exprs):
    built = []
    for threshold in ("0", "1e300"):
        monkeypatch.setenv("SYMCOMPILE_CFLAGS", f"-DSYMC_STREAM_BYTES={threshold}")
        f = compile([x, y], exprs)
        f(np.zeros(3), np.zeros(3)), f(np.zeros(3), 0.5)  # both patterns built now, under this threshold
        built.append(f)
    monkeypatch.delenv("SYMCOMPILE_CFLAGS")
    return built


def _rows_at(place: int, m: int, n: int, shape: tuple[int, ...] | None = None) -> tuple[np.ndarray, ...]:
    """m outputs of n values in one buffer, each `place` doubles past a cache line's start."""
    stride = -(-n // 8) * 8
    raw = np.empty(m * stride + 16)
    start = (-raw.ctypes.data % 64) // 8 + place
    return tuple(raw[start + k * stride:start + k * stride + n].reshape(shape or (n,)) for k in range(m))


@pytest.fixture(scope="module", params=["inline", "segmented"])
def kernels(request):
    monkeypatch = pytest.MonkeyPatch()
    try:
        exprs = _inline_exprs() if request.param == "inline" else _segmented_exprs()
        yield _builds(monkeypatch, exprs), len(exprs)
    finally:
        monkeypatch.undo()


def _same(a, b) -> bool:
    return all(np.array_equal(np.asarray(p).view(np.uint64), np.asarray(q).view(np.uint64)) for p, q in zip(a, b))


def test_the_streaming_build_stages_and_the_other_does_not_change_the_c(kernels):
    (streaming, plain), _ = kernels
    source = streaming.source(next(iter(streaming._libraries)))
    assert "symc_stage(" in source and "vstream(" in source and "__builtin_ia32_movntpd256" in source
    assert source == plain.source(next(iter(plain._libraries)))  # one C: the threshold is a build flag


@pytest.mark.parametrize("n", [1, 5, 13, 296, 1000, 40_000])
@pytest.mark.parametrize("threads", [1, 2])
def test_fresh_outputs_are_the_same_bits_streamed_or_not(kernels, n, threads):
    """Small fresh arrays lie anywhere in their lines (stored block by block); large ones alike (streamed)."""
    (streaming, plain), _ = kernels
    a, b = RNG.uniform(-2, 2, n), RNG.uniform(-2, 2, n)
    assert _same(streaming(a, b, threads=threads), plain(a, b, threads=threads))


@pytest.mark.parametrize("place", range(8))
def test_outputs_at_every_place_in_their_cache_lines(kernels, place, helpers_join):
    (streaming, plain), m = kernels
    n = 1000  # several tiles: each row of a tile has elements before its first group and after its last
    a, b = RNG.uniform(-2, 2, n), RNG.uniform(-2, 2, n)
    got, want = _rows_at(place, m, n), _rows_at(place, m, n)
    for o in got:
        o.fill(np.nan)
    assert streaming(a, b, out=got, threads=2) is got
    plain(a, b, out=want, threads=2)
    assert _same(got, want)


def test_batches_of_rows_and_outputs_at_mixed_places(kernels, helpers_join):
    (streaming, plain), m = kernels
    a, b = RNG.uniform(-2, 2, (7, 45)), RNG.uniform(-2, 2, (7, 45))  # rows of 45: groups start anywhere
    got, want = _rows_at(3, m, 315, (7, 45)), _rows_at(3, m, 315, (7, 45))
    streaming(a, b, out=got, threads=2)
    plain(a, b, out=want, threads=2)
    assert _same(got, want)
    a, b = RNG.uniform(-2, 2, 300), 0.75
    mixed = tuple(_rows_at(k % 8, 1, 300)[0] for k in range(m))  # not one place: block by block
    want = tuple(np.empty(300) for _ in range(m))
    streaming(a, b, out=mixed)
    plain(a, b, out=want)
    assert _same(mixed, want)


@pytest.mark.parametrize("lanes", [1, 8])
def test_one_and_eight_lanes_stream_the_same_bits(monkeypatch, lanes):
    monkeypatch.setenv("SYMCOMPILE_CFLAGS", f"-USYMC_USE_MVEC -DSYMC_W={lanes} -DSYMC_STREAM_BYTES=0")
    wide = compile([x, y], _inline_exprs())
    monkeypatch.setenv("SYMCOMPILE_CFLAGS", "-USYMC_USE_MVEC -DSYMC_STREAM_BYTES=1e300")
    plain = compile([x, y], _inline_exprs())
    a, b = RNG.uniform(-2, 2, 1000), RNG.uniform(-2, 2, 1000)
    got, want = _rows_at(3, 121, 1000), _rows_at(3, 121, 1000)
    wide(a, b, out=got)
    plain(a, b, out=want)
    assert _same(got, want)


def test_fresh_outputs_of_a_streaming_call_start_at_cache_lines():
    from symcompile.emit.streams import STREAM_BYTES, fresh_outputs

    n = STREAM_BYTES // (8 * 100) + 1
    big = fresh_outputs([((n,), False)] * 100 + [((n,), True), ((n, 2, 3), False)], many=True)
    assert all(a.ctypes.data % 64 == 0 and a.shape == (n,) and a.dtype == np.float64 for a in big[:100])
    assert big[100].dtype == bool and big[101].shape == (n, 2, 3) and big[101].ctypes.data % 64 == 0
    for k, a in enumerate(big[:100]):  # no two overlap
        a.fill(k)
    assert all((a == k).all() for k, a in enumerate(big[:100])) and all(a.flags.c_contiguous for a in big)
    small = fresh_outputs([((10,), False)] * 100, many=True)
    assert all(a.base is None for a in small)  # plain numpy arrays below the threshold
