"""The memory guard: refuse a render the machine cannot hold, before allocating any of it.

`render(scene, 100000, 100000)` needs 260 GB; numpy's MemoryError (or the OOM
killer, half a minute later) is no way to say so.  The estimate is what each
pipeline allocates, per pixel and per sample — the outputs, the optional t
array, the compiled pipeline's supersampling bands (one per thread) and the
numpy oracle's temporaries, which `tests/test_memory_guard.py` measures with
tracemalloc and holds this estimate to — and it is compared with the memory the
process may use: /proc/meminfo's MemAvailable and, where one is set, the
cgroup's limit less its usage.  Images too big for memory are rendered in
chunks (the Dask/Zarr route named in the error).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

MAX_SPP = 1024  # samples per pixel: a 32×32 stratified grid, beyond which averaging buys nothing visible
USABLE_FRACTION = 0.8  # of the memory available: the estimate is not exact and other processes grow too

# The two pipelines' working sets are set here, beside the estimates that count them (the pipelines
# import them from this module): rows of output the compiled render supersamples at a time, and the
# samples the numpy oracle's caster takes per pass (bounding its temporaries on any image).
SUPERSAMPLE_BAND = 16
CHUNK_SAMPLES = 65_536

OUTPUT_BYTES = 3 * 8 + 1 + 1  # per pixel: radiance (3 float64), pcode, rcode
T_BYTES = 2 * 8  # per pixel: t and t' (float64)
# The oracle's peak temporaries per sample in one pass of its caster (CHUNK_SAMPLES samples), as
# measured with tracemalloc: 494 B at depth 0, 625 B with every ray alive at level 1 (hack selftest),
# about 750 B with every ray alive at level 2; plus the sample coordinates and indices.
NUMERIC_SAMPLE_BYTES = 850
# The compiled pipeline's band of k×k samples per pixel, besides the fine-grid arrays themselves: the
# mean's result and buffers, measured with tracemalloc at 45-135 B per output pixel of a band at widths
# 200-400 (spp 4-64), most of it a fixed cost of numpy's buffered reduction: counted as below, per band.
SUPERSAMPLE_EXTRA_BYTES = 48  # per output pixel of a band
SUPERSAMPLE_FIXED_BYTES = 512 << 10  # per band in flight

CHUNKED_ROUTE = ("render it in chunks, never whole in one process: symcompile.dask.render_array(scene, width, "
                 "height, chunks=2048) in Python, or `symcompile render --width W --height H -o big.zarr "
                 "[--chunks 2048] [--scheduler local:N]` (pip install -e '.[dask]' in the checkout); or choose a "
                 "smaller size")


def check_spp(spp: object) -> int:
    """k of spp = k²: samples per pixel are a k×k stratified grid, so a perfect square in [1, MAX_SPP]."""
    if (isinstance(spp, (bool, np.bool_)) or not isinstance(spp, (int, np.integer))
            or not 1 <= spp <= MAX_SPP or math.isqrt(int(spp)) ** 2 != spp):
        raise ValueError(f"spp: must be a perfect square in [1, {MAX_SPP}] (1, 4, 9, 16, …, 1024), got {spp!r}")
    return math.isqrt(int(spp))


def render_bytes(width: int, height: int, spp: int = 1, *, pipeline: str = "symbolic", with_t: bool = False,
                 threads: int = 1, outputs: bool = True) -> int:
    """Bytes a render allocates at its peak (`outputs=False`: into an earlier render's arrays, `out=`)."""
    pixels = width * height
    if pipeline == "numeric":
        # the oracle always returns t; a pass of its caster takes whole pixels, at least one
        chunk = min(pixels, max(1, CHUNK_SAMPLES // spp)) * spp
        return pixels * (OUTPUT_BYTES + T_BYTES) + chunk * NUMERIC_SAMPLE_BYTES
    per_pixel = OUTPUT_BYTES + (T_BYTES if with_t else 0)
    total = pixels * per_pixel if outputs else 0
    if spp > 1:
        rows = min(SUPERSAMPLE_BAND, height)
        bands = min(threads, -(-height // SUPERSAMPLE_BAND))  # bands in flight at once
        total += bands * (rows * width * (spp * per_pixel + SUPERSAMPLE_EXTRA_BYTES) + SUPERSAMPLE_FIXED_BYTES)
    return total


def _read_int(path: Path) -> int | None:
    try:
        text = path.read_text().strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def _cgroup_dirs(proc_cgroup: Path, root: Path) -> list[Path]:
    """The memory cgroup folders of this process and their ancestors (v2 and v1)."""
    try:
        lines = proc_cgroup.read_text().splitlines()
    except OSError:
        return []
    dirs = []
    for line in lines:
        if line.count(":") < 2:
            continue
        _, controllers, rel = line.split(":", 2)
        if controllers == "":  # v2: one unified hierarchy
            base = root
        elif "memory" in controllers.split(","):
            base = root / "memory"
        else:
            continue
        here = base / rel.lstrip("/")
        if not here.is_dir():  # a cgroup namespace shows its own root at "/"
            here = base
        while True:
            dirs.append(here)
            if here == base:
                break
            here = here.parent
    return dirs


def _cgroup_available(proc_cgroup: Path, root: Path) -> int | None:
    """The tightest cgroup limit less usage (reclaimable page cache counted as free), or None."""
    best = None
    for d in _cgroup_dirs(proc_cgroup, root):
        for limit_file, usage_file, cache_key in (("memory.max", "memory.current", "inactive_file"),
                                                  ("memory.limit_in_bytes", "memory.usage_in_bytes",
                                                   "total_inactive_file")):
            limit, usage = _read_int(d / limit_file), _read_int(d / usage_file)
            if limit is None or usage is None or limit >= 1 << 60:  # "max" or v1's "unlimited"
                continue
            cache = 0
            try:
                for line in (d / "memory.stat").read_text().splitlines():
                    key, _, value = line.partition(" ")
                    if key == cache_key and value.isdigit():
                        cache = int(value)
            except OSError:
                pass
            free = max(0, limit - usage + cache)
            best = free if best is None else min(best, free)
    return best


def available_bytes(meminfo: Path = Path("/proc/meminfo"), proc_cgroup: Path = Path("/proc/self/cgroup"),
                    cgroup_root: Path = Path("/sys/fs/cgroup")) -> tuple[int, str] | None:
    """Memory this process may still use, and where the number comes from; None where unknown.

    (The paths are parameters so that a test can give a made-up machine.)
    """
    found: list[tuple[int, str]] = []
    try:
        for line in meminfo.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                found.append((int(line.split()[1]) * 1024, "MemAvailable"))
    except (OSError, ValueError, IndexError):
        pass
    cgroup = _cgroup_available(proc_cgroup, cgroup_root)
    if cgroup is not None:
        found.append((cgroup, "the cgroup's memory limit less its usage"))
    return min(found) if found else None


def human(n: int) -> str:
    """Bytes in binary units, three significant figures."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{n} B"
        n /= 1024  # type: ignore[assignment]
    raise AssertionError  # pragma: no cover


ALWAYS_FITS = 8 << 20  # bytes: a render this small (512² and below) is not checked against the memory


def check_render_memory(width: int, height: int, spp: int = 1, *, pipeline: str = "symbolic",
                        with_t: bool = False, threads: int = 1, outputs: bool = True, extra: int = 0,
                        extra_for: str = "the caller's own arrays", available: tuple[int, str] | None = None) -> None:
    """Raise ValueError naming width/height/spp, the bytes needed and available, if the render cannot fit.

    Sizes are already validated.  `extra` adds the caller's own allocations (the
    CLI's image encoding), which the message names as `extra_for`; `available`
    replaces the measured memory (tests).
    Where the available memory is unknown (not Linux) nothing is refused.
    """
    own = render_bytes(width, height, spp, pipeline=pipeline, with_t=with_t, threads=threads, outputs=outputs)
    need = own + extra
    if available is None and need < ALWAYS_FITS:
        return  # reading /proc and the cgroup files costs ~1.5 ms: more than a small frame's render
    have = available_bytes() if available is None else available
    if have is None:
        return
    bytes_free, source = have
    if need > USABLE_FRACTION * bytes_free:
        raise ValueError(
            f"width/height/spp: a {width}x{height} {pipeline} render at spp {spp} needs {human(need)}"
            f"{f' ({human(own)} for the render, {human(extra)} for {extra_for})' if extra else ''}, "
            f"but {human(bytes_free)} is available ({source}; the guard allows {USABLE_FRACTION:.0%} of it): "
            f"{CHUNKED_ROUTE}")


def check_call_memory(shape: tuple[int, ...], nbytes: int, available: tuple[int, str] | None = None) -> None:
    """A compiled function's fresh outputs, `nbytes` for the broadcast `shape`, against the memory available:
    a ValueError naming the arguments, before numpy's MemoryError (or the OOM killer) would say it worse."""
    if available is None and nbytes < ALWAYS_FITS:
        return
    have = available_bytes() if available is None else available
    if have is None:
        return
    bytes_free, source = have
    if nbytes > USABLE_FRACTION * bytes_free:
        raise ValueError(
            f"arguments: the outputs for the broadcast shape {shape} need {human(nbytes)}, but {human(bytes_free)} "
            f"is available ({source}; the guard allows {USABLE_FRACTION:.0%} of it): call on smaller pieces, "
            "or pass dask arrays (pip install -e '.[dask]' in the checkout) to compute them chunk by chunk")
