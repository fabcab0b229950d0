"""`render()`: the compiled kernel over the whole image, in row bands on threads.

The only module that touches the compiled library.  The kernel writes into
numpy buffers allocated here; each thread renders a band of rows (cffi
releases the GIL for the call), so no Python runs per pixel.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from symcompile.jit.build import build
from symcompile.result import Render, check_size
from symcompile.scene import Scene
from symcompile.variant import ASSEMBLIES, Variant


def available_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def variant_of(scene: Scene, assembly: str = "regularized") -> Variant:
    if assembly not in ASSEMBLIES:
        raise ValueError(f"assembly: must be one of {ASSEMBLIES}, got {assembly!r}")
    return Variant(scene.model, scene.selftest, scene.depth, assembly)


def _parameters(lib, scene: Scene) -> np.ndarray:
    names = lib.ffi.string(lib.lib.symc_param_names()).decode().split()
    values = scene.kernel_values()
    missing = [n for n in names if n not in values]
    if missing:
        raise RuntimeError(f"kernel expects parameters the scene lacks: {missing}")
    return np.array([values[n] for n in names], dtype=np.float64)


def render(scene: Scene, width: int = 256, height: int = 256, *,
           assembly: str = "regularized", threads: int | None = None) -> Render:
    """Render `scene` with the compiled kernel of its variant (built on first use)."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: must be a symcompile.Scene, got {type(scene).__name__}")
    width, height = check_size(width, height)
    if threads is None:
        threads = available_cores()
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads: must be a positive integer, got {threads!r}")
    mod, _ = build(variant_of(scene, assembly))
    ffi, lib = mod.ffi, mod.lib
    params = _parameters(mod, scene)
    radiance = np.empty((height, width, 3), dtype=np.float64)
    pcode = np.empty((height, width), dtype=np.uint8)
    rcode = np.empty((height, width), dtype=np.uint8)
    p_params = ffi.from_buffer("double[]", params)
    p_rad = ffi.from_buffer("double[]", radiance, require_writable=True)
    p_pc = ffi.from_buffer("uint8_t[]", pcode, require_writable=True)
    p_rc = ffi.from_buffer("uint8_t[]", rcode, require_writable=True)

    def band(rows: tuple[int, int]) -> None:
        lib.symc_render(p_params, width, height, rows[0], rows[1], p_rad, p_pc, p_rc)

    # small bands handed out on demand balance rows of unequal cost (spheres vs void)
    step = max(1, -(-height // (threads * 8)))
    spans = [(r, min(r + step, height)) for r in range(0, height, step)]
    start = time.perf_counter()
    if threads == 1 or len(spans) == 1:
        band((0, height))
    else:
        with ThreadPoolExecutor(min(threads, len(spans))) as pool:
            list(pool.map(band, spans))
    seconds = time.perf_counter() - start
    return Render(radiance, pcode, rcode, "symbolic", seconds)
