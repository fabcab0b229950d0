"""The scene's derivative kernels: derived, differentiated, cse'd jointly, compiled, cached.

Three kernels serve a gradient render, all built from the same derivation as
the plain scene kernel (`derive/chambers.py`), through the one pipeline
(`passes/pipeline.py`, the gradient options) and the one emitter:

- the *grid* kernel (one per variant × parameter set): the pixel loop of the
  plain kernel, plus forward-mode tangents of the radiance with respect to the
  chosen scene symbols (`passes/derivatives.py::forward`), stored as one
  output of 3·k values per pixel (k fastest), cse'd over the tangents (the
  values stay as the plain kernel computes them) and hoisted like every
  kernel.  It also stores the second bounce's chamber code (`r2code`,
  optional), which the boundary term needs at depth 2.
- the *probe* kernel (one per variant): the same derivation at arbitrary
  continuous sample coordinates (u, v) given as arrays — the grid's column and
  row indices made real numbers — storing the radiance, the three chamber
  codes, and the value g of every comparison (*atom*) that the chamber
  selection is made of: discriminants, t − t', shadow-feeler signs, the
  checker's sine product, …  A chamber boundary is the zero set of one of them.
- the *velocity* kernel (one per variant × parameter set): one chosen atom g
  per probe and its tangents with respect to u, v and the parameters, from
  which the boundary's normal velocity is formed (`boundary.py`).

The probe kernels are emitted without guards: every value is computed for
every probe, so an atom's value at a point never depends on which other
probes share its vector block (a guarded value skipped for a whole block
reads as 0).  Generating the C takes sympy a few seconds, so the text goes
through the one store of generated C (`jit/store.py`, keyed by the source of
everything that generates it) beside the built library; a warm process loads
both without importing sympy.
"""

from __future__ import annotations

import dataclasses

from symcompile.jit import store
from symcompile.jit.build import Library
from symcompile.variant import Variant

# the probe kernel's atoms: g as text, strict, origins, the parameters g depends on
GRADIENTS = store.Kind("gradients", "symcompile.gradients.derivation",
                       {"atoms": list[tuple[str, bool, list[str], list[str]]]})


@dataclasses.dataclass(frozen=True)
class Compiled:
    """A built kernel and what the runtime needs to know of it (no sympy)."""

    library: Library
    params: tuple[str, ...]  # the scalar vector's names, in order
    # probe kernels: (g as text, strict: truth is g > 0, else g >= 0, origins: 'level:field' it decides,
    # the scene parameters g depends on)
    atoms: tuple[tuple[str, bool, tuple[str, ...], frozenset[str]], ...]


def compiled(kind: str, variant: Variant, names: tuple[str, ...] = ()) -> Compiled:
    """The built kernel of `kind` ('grid', 'probe' or 'velocity'), from the store when it can be."""
    if variant.assembly != "regularized":
        raise ValueError("assembly: gradients need the regularized assembly (raw multiplies NaNs by 0)")
    return store.built(GRADIENTS, f"{variant.name}_{kind}", f"{kind} {variant.name} {','.join(names)}",
                       lambda: _generate(kind, variant, names), _loaded)


def _loaded(lib: Library, source: store.Source) -> Compiled:
    atoms = tuple((g, s, tuple(origins), frozenset(deps)) for g, s, origins, deps in source.meta["atoms"])
    return Compiled(lib, tuple(lib.info["params"]), atoms)


def _generate(kind: str, variant: Variant, names: tuple[str, ...]) -> tuple[str, dict]:
    from symcompile.gradients import derivation  # sympy is imported only here (a cold cache)

    kernel, atoms = derivation.build(kind, variant, names)
    return derivation.emit(kernel, kind, variant, names), {"atoms": atoms}
