"""Regenerate the committed kernels and prebuild libraries (what `build.py` runs)."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor

from symcompile.jit.scene_kernels import KERNELS_DIR, committed_path, generate, scene_library
from symcompile.scene import write_atomic
from symcompile.variant import Variant, all_variants


def regenerate(variants: Iterable[Variant] | None = None, write: bool = True,
               current: Callable[[Variant], None] = lambda _: None) -> list[Variant]:
    """Generate kernels/<variant>.c for every variant; return those whose bytes differ.

    With `write=False` nothing is written: the result is the list of stale files.
    `current(v)` is called as soon as v's file is current (a compile can start).
    """
    changed = []
    for v in variants or all_variants():
        text = generate(v)
        path = committed_path(v)
        if not path.exists() or path.read_text() != text:
            if write:
                KERNELS_DIR.mkdir(exist_ok=True)
                write_atomic(path, text.encode())
            changed.append(v)
        current(v)
    return changed


def _compile_one(v: Variant, progress: Callable[[str], None]) -> None:
    t = time.perf_counter()
    path = scene_library(v).path
    progress(f"{v.name:<32} {time.perf_counter() - t:6.2f} s  {path.name}")


def prebuild(variants: Iterable[Variant] | None = None, jobs: int = 2,
             progress: Callable[[str], None] = lambda _: None) -> float:
    """Compile every variant into the cache (compiles run in parallel); returns seconds."""
    start = time.perf_counter()
    with ThreadPoolExecutor(jobs) as pool:
        list(pool.map(lambda v: _compile_one(v, progress), list(variants or all_variants())))
    return time.perf_counter() - start


def regenerate_and_prebuild(jobs: int = 2, progress: Callable[[str], None] = lambda _: None
                            ) -> tuple[list[Variant], float]:
    """`regenerate()`, each variant's compile starting as soon as its file is current (the
    derivation is Python, the compiles are processes: overlapped, `build.py` from an empty
    cache took 23.8 s one after the other); returns (changed variants, seconds)."""
    start = time.perf_counter()
    with ThreadPoolExecutor(jobs) as pool:
        builds = []
        changed = regenerate(current=lambda v: builds.append(pool.submit(_compile_one, v, progress)))
        for b in builds:
            b.result()
    return changed, time.perf_counter() - start
