"""The memory guard: a render that cannot fit is refused before allocating, and the estimate is honest.

The estimates are held to what tracemalloc measures (numpy reports its
allocations to it): the guard must never under-estimate, nor refuse renders
for twice what they need.
"""

from __future__ import annotations

import time
import tracemalloc

import numpy as np
import pytest

from symcompile import Scene, render, render_numeric
from symcompile import memory as mem
from symcompile.memory import available_bytes, check_render_memory, render_bytes


def _peak(call) -> tuple[int, object]:
    """Peak traced bytes of call() above what was allocated before it."""
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        result = call()
        return tracemalloc.get_traced_memory()[1] - base, result
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("call", [
    lambda: render(Scene(), 100_000, 100_000),
    lambda: render(Scene(), 100_000, 100_000, spp=16, with_t=True),
    lambda: render_numeric(Scene(), 100_000, 100_000),
    lambda: render(Scene(), 20_000, 20_000, spp=1024),
], ids=["symbolic", "symbolic-spp16-t", "numeric", "spp1024"])
def test_a_huge_render_is_refused_at_once_naming_sizes_bytes_and_the_chunked_route(call):
    start = time.perf_counter()
    with pytest.raises(ValueError) as err:
        _peak(call)
    assert time.perf_counter() - start < 5.0  # no allocation, no render: it fails before either (generous bound)
    message = str(err.value)
    assert message.startswith("width/height/spp: a ")
    assert " needs " in message and " GiB" in message and " is available (" in message
    assert "symcompile.dask.render_array" in message and "big.zarr" in message


def test_nothing_is_allocated_before_the_refusal():
    peak, _ = _peak(lambda: pytest.raises(ValueError, render_numeric, Scene(), 100_000, 100_000))
    assert peak < 1 << 20


def test_the_guard_compares_the_estimate_with_the_memory_available():
    need = render_bytes(1000, 1000, 1)
    assert need == 1000 * 1000 * mem.OUTPUT_BYTES
    fits = (int(need / mem.USABLE_FRACTION) + 1, "test")
    check_render_memory(1000, 1000, 1, available=fits)  # just fits
    refusal = r"1000x1000 symbolic render at spp 1 needs 24\.8 MiB, but 31 MiB is available \(test;"
    with pytest.raises(ValueError, match=refusal):
        check_render_memory(1000, 1000, 1, available=(fits[0] - 2, "test"))


def test_renders_refuse_by_the_memory_the_process_has(monkeypatch):
    earlier = render(Scene(), 1600, 1600)
    monkeypatch.setattr(mem, "available_bytes", lambda: (64 << 20, "test"))
    assert render(Scene(), 64, 64).radiance.shape == (64, 64, 3)
    with pytest.raises(ValueError, match="1600x1600 symbolic render at spp 1 needs 63.5 MiB, but 64 MiB"):
        render(Scene(), 1600, 1600)
    assert render(Scene(), 1600, 1600, out=earlier).radiance is earlier.radiance  # out=: no new outputs
    with pytest.raises(ValueError, match="256x256 numeric render"):  # the oracle's temporaries count too
        render_numeric(Scene(), 256, 256)


@pytest.mark.parametrize("spp", [0, 2, 1089, 65536, 4.0, True])
def test_spp_is_a_perfect_square_up_to_1024(spp):
    for call in (render, render_numeric):
        with pytest.raises(ValueError, match=r"^spp: must be a perfect square in \[1, 1024\]"):
            call(Scene(), 4, 4, spp=spp)


def test_spp_1024_and_numpy_integers_are_accepted():
    assert render(Scene(), 4, 2, spp=1024).spp == 1024
    assert render_numeric(Scene(), 2, 2, spp=np.int64(1024)).spp == 1024
    assert render(Scene(), 8, 8, spp=np.int64(4), threads=np.int64(2)).spp == 4


# a window where every primary ray hits A and every reflected ray the floor: the oracle's worst case here
BUSY = Scene(magnify=0.03, center=(0.0, -0.9), selftest="hack")


@pytest.mark.parametrize(("size", "spp"), [((300, 200), 1), ((64, 48), 16)])
def test_the_oracle_estimate_holds_its_measured_peak(size, spp):
    peak, out = _peak(lambda: render_numeric(BUSY, *size, spp=spp))
    assert (out.rcode != 0).mean() > 0.99  # the window is as busy as meant
    estimate = render_bytes(*size, spp, pipeline="numeric")
    assert peak <= estimate <= 1.6 * peak


@pytest.mark.parametrize(("spp", "with_t", "threads"), [(16, True, 1), (4, False, 1), (9, False, 2)])
def test_the_compiled_estimate_holds_its_measured_peak(spp, with_t, threads):
    render(Scene(), 8, 8, spp=spp, with_t=with_t)  # the kernel loaded before measuring
    peak, _ = _peak(lambda: render(Scene(), 1000, 64, spp=spp, with_t=with_t, threads=threads))
    estimate = render_bytes(1000, 64, spp, with_t=with_t, threads=threads)
    assert peak <= estimate
    if threads == 1:  # with two threads a second band may or may not be in flight at the peak
        assert estimate <= 1.3 * peak


def test_available_memory_reads_meminfo_and_the_tightest_cgroup(tmp_path):
    real = available_bytes()
    assert real is not None and 0 < real[0] and real[1]
    meminfo = tmp_path / "meminfo"
    meminfo.write_text("MemTotal:  8000000 kB\nMemAvailable:  4000000 kB\n")
    proc = tmp_path / "cgroup"
    root = tmp_path / "sys"
    assert available_bytes(meminfo, proc, root) == (4_096_000_000, "MemAvailable")
    # cgroup v2: a limit on the parent of this process's group, less its usage plus reclaimable cache
    proc.write_text("0::/outer/inner\n")
    (root / "outer" / "inner").mkdir(parents=True)
    (root / "outer" / "inner" / "memory.max").write_text("max\n")
    (root / "outer" / "memory.max").write_text(f"{1 << 30}\n")
    (root / "outer" / "memory.current").write_text(f"{800 << 20}\n")
    (root / "outer" / "memory.stat").write_text(f"anon 1\ninactive_file {100 << 20}\n")
    assert available_bytes(meminfo, proc, root) == (324 << 20, "the cgroup's memory limit less its usage")
    # cgroup v1, unlimited: MemAvailable again
    proc.write_text("4:memory:/job\n")
    (root / "memory" / "job").mkdir(parents=True)
    (root / "memory" / "job" / "memory.limit_in_bytes").write_text("9223372036854771712\n")
    (root / "memory" / "job" / "memory.usage_in_bytes").write_text("12345\n")
    assert available_bytes(meminfo, proc, root) == (4_096_000_000, "MemAvailable")


def test_a_compiled_call_whose_outputs_cannot_fit_is_refused_naming_the_arguments():
    """numpy's MemoryError came out of the output allocation (emit/streams.py) for 1e5 × 1e5 points."""
    import sympy as sp

    from symcompile import compile
    from symcompile.memory import check_call_memory

    x, y = sp.symbols("x y")
    f = compile([x, y], [x * y, x > y])
    with pytest.raises(ValueError, match=r"^arguments: the outputs for the broadcast shape \(1000000, 1000000\) "
                                         r"need 8.19 TiB, but .* is available"):
        f(np.ones((10**6, 1)), np.ones((1, 10**6)))
    product, bigger = f(np.ones((300, 1)), np.arange(3.0))
    assert product.shape == bigger.shape == (300, 3) and bigger.dtype == bool
    check_call_memory((2**23,), 64 << 20, available=(81 << 20, "made up"))  # fits in 80 % of it
    with pytest.raises(ValueError, match=r"need 64 MiB, but 64 MiB is available \(made up; the guard allows 80%"):
        check_call_memory((2**23,), 64 << 20, available=(64 << 20, "made up"))


def test_the_cli_names_what_it_adds_to_the_renders_own_memory(tmp_path, capsys):
    """For one 100000² frame Python said 242 GiB and the CLI 335 GiB, with no reason given (issue 28 item 7)."""
    from symcompile.cli import main
    from symcompile.images import write_bytes
    from symcompile.memory import human

    with pytest.raises(ValueError) as err:
        render(Scene(), 100_000, 100_000)
    own = human(render_bytes(100_000, 100_000))
    assert f" needs {own}, but " in str(err.value) and "pip install -e '.[dask]' in the checkout" in str(err.value)
    assert main(["render", "--width", "100000", "-o", str(tmp_path / "x.png")]) == 1
    png = write_bytes(100_000, 100_000, "PNG")
    total = human(render_bytes(100_000, 100_000) + png)
    assert f" needs {total} ({own} for the render, {human(png)} for writing the PNG image), but " \
        in capsys.readouterr().err
