"""The scene's kernel, read top to bottom: derive → the pipeline → the one C emitter.

`generate(variant, fingerprint)` is the whole compiler front half for a scene
variant: `derive_kernel` → the pipeline with the scene's options
(`passes/pipeline.py`: dead code → value numbering → joint cse → hoisting) →
C text (`emit/emitter.py`, the emitter `symcompile.compile` uses too).  The text is
a pure function of the variant and of the source that generates it, so
regeneration is byte-identical; the header records that source's fingerprint
(given by the store, `jit/store.py`) so that a stale committed kernel is
recognised.
"""

from __future__ import annotations

from symcompile.derive.chambers import derive_kernel
from symcompile.emit.emitter import emit_c as emit_loop
from symcompile.ir import Kernel
from symcompile.passes import pipeline
from symcompile.variant import Variant


def optimise(kernel: Kernel) -> Kernel:
    """A derived scene kernel through the pipeline with the scene's options."""
    return pipeline.run(kernel, pipeline.SCENE)


def emit_c(kernel: Kernel, variant: Variant, fingerprint: str) -> str:
    """The C text of one optimised scene kernel."""
    return emit_loop(kernel, [
        f"symcompile kernel {variant.name} — generated from the sympy front end, do not edit.",
        f"front end {fingerprint}; regenerate with `python build.py`.",
        f"model={variant.model} selftest={variant.selftest} depth={variant.depth} assembly={variant.assembly}"
        + ("" if variant.filter is None else f" filter={variant.filter}"),
    ])


def generate(variant: Variant, fingerprint: str) -> str:
    """derive → pipeline → C text, for one variant; `fingerprint` goes into the header."""
    return emit_c(optimise(derive_kernel(variant)), variant, fingerprint)
