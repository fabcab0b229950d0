"""Regenerate the committed kernels and prebuild libraries (what `build.py` runs)."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor

from symcompile.jit.scene import KERNELS_DIR, committed_path, scene_library
from symcompile.scene import write_atomic
from symcompile.variant import Variant, all_variants


def regenerate(variants: Iterable[Variant] | None = None, write: bool = True) -> list[Variant]:
    """Generate kernels/<variant>.c for every variant; return those whose bytes differ.

    With `write=False` nothing is written: the result is the list of stale files.
    """
    from symcompile.emit.kernel import generate

    changed = []
    for v in variants or all_variants():
        text = generate(v)
        path = committed_path(v)
        if not path.exists() or path.read_text() != text:
            if write:
                KERNELS_DIR.mkdir(exist_ok=True)
                write_atomic(path, text.encode())
            changed.append(v)
    return changed


def prebuild(variants: Iterable[Variant] | None = None, jobs: int = 2,
             progress: Callable[[str], None] = lambda _: None) -> float:
    """Compile every variant into the cache (compiles run in parallel); returns seconds."""
    start = time.perf_counter()

    def one(v: Variant) -> None:
        t = time.perf_counter()
        path = scene_library(v).path
        progress(f"{v.name:<32} {time.perf_counter() - t:6.2f} s  {path.name}")

    with ThreadPoolExecutor(jobs) as pool:
        list(pool.map(one, list(variants or all_variants())))
    return time.perf_counter() - start
