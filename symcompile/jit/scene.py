"""The scene's kernels: the committed C of `kernels/` when current, built through the one JIT.

`kernels/<variant>.c` is used when its header names the current front end's
fingerprint, else the C is generated now (sympy is imported only then).  The
loaded library is memoised per variant, compiler and flags, so a render pays
no hashing or file reading after the first.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

from symcompile.emit.abi import front_end_fingerprint
from symcompile.jit.build import Library, build
from symcompile.variant import Variant

KERNELS_DIR = Path(__file__).resolve().parents[2] / "kernels"

_memo: dict[tuple, Library] = {}
_memo_lock = threading.Lock()


def committed_path(variant: Variant) -> Path:
    return KERNELS_DIR / f"{variant.name}.c"


def kernel_source(variant: Variant) -> str:
    """The committed C when it is current for this front end, else freshly generated."""
    path = committed_path(variant)
    if path.exists():
        text = path.read_text()
        if f"front end {front_end_fingerprint()};" in text.split("\n", 2)[1]:
            return text
    from symcompile.emit.kernel import generate  # sympy is imported only when needed

    return generate(variant)


def scene_library(variant: Variant, source: str | None = None) -> Library:
    """The built library of a variant (of `source`, when given: a test's or benchmark's C)."""
    if source is not None:
        return build(variant.name, source)
    # compiler() and flags() are functions of these two variables alone; reading them costs ~1.5 µs,
    # building the lists ~5 µs (a small frame's render is tens of µs in all)
    key = (variant, os.environ.get("CC"), os.environ.get("SYMCOMPILE_CFLAGS"), front_end_fingerprint())
    lib = _memo.get(key)
    if lib is None:
        lib = build(variant.name, kernel_source(variant))
        with _memo_lock:
            _memo[key] = lib
    return lib
