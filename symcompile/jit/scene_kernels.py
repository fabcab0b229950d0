"""The scene's kernels: the committed C of `kernels/` when current, built through the one store.

`kernels/<variant>.c` is used when its header names the current fingerprint
of the scene's generator (`emit/scene_kernel.py` and everything it imports), else the
C is generated now (sympy is imported only then) and recorded in the cache
like every other generated C (`jit/store.py`).  The loaded library is
memoised by the store, so a render pays no hashing or file reading after the
first.
"""

from __future__ import annotations

from pathlib import Path

from symcompile.jit import store
from symcompile.jit.build import Library, build
from symcompile.variant import Variant

KERNELS_DIR = Path(__file__).resolve().parents[2] / "kernels"
SCENE = store.Kind("scene", "symcompile.emit.scene_kernel", committed=KERNELS_DIR)


def committed_path(variant: Variant) -> Path:
    return store.committed_path(SCENE, variant.name)


def generate(variant: Variant) -> str:
    """The variant's C generated now (what `kernels/` must hold), its header naming the current fingerprint."""
    from symcompile.emit import scene_kernel  # sympy is imported only when needed

    return scene_kernel.generate(variant, store.fingerprint(SCENE))


def _generated(variant: Variant) -> tuple[str, dict]:
    return generate(variant), {}


def kernel_source(variant: Variant) -> str:
    """The committed C when it is current, else the recorded or freshly generated C."""
    return store.source(SCENE, variant.name, variant.name, lambda: _generated(variant)).c


def scene_library(variant: Variant, source: str | None = None) -> Library:
    """The built library of a variant (of `source`, when given: a test's or benchmark's C)."""
    if source is not None:
        return build(variant.name, source)
    return store.built(SCENE, variant.name, variant.name, lambda: _generated(variant))
