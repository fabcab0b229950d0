"""The chapter's two-number ledger (docs/scene.md §9): interior max |ΔI| and branch flips."""

from __future__ import annotations

import dataclasses
from typing import Protocol

import numpy as np

from symcompile.scene import Scene


class _Rendered(Protocol):
    radiance: np.ndarray
    pcode: np.ndarray
    rcode: np.ndarray


@dataclasses.dataclass(frozen=True, repr=False)
class Ledger:
    interior_max: float  # largest |Δradiance| over agreeing pixels (NaN if a NaN is there)
    flips: int  # pixels whose primary or reflected chamber differs
    flip_mask: np.ndarray  # (H, W) bool, True where a pixel flipped
    pixels: int
    pipelines: tuple[str, str] = ("?", "?")  # what was compared with what
    scene: Scene | None = None  # the scene both renders are of, where they say so
    spp: int = 1
    filter: str | None = None  # the filter both renders used (docs/scene.md §13)

    @property
    def flip_fraction(self) -> float:
        return self.flips / self.pixels

    def __str__(self) -> str:
        return (f"interior max |ΔI| = {self.interior_max:.3e}   "
                f"branch flips = {self.flips} of {self.pixels} ({100 * self.flip_fraction:.3f}%)")

    def __repr__(self) -> str:
        h, w = self.flip_mask.shape
        scene = "unknown" if self.scene is None else self.scene.summary()
        spp = f"spp {self.spp}" + ("" if self.filter is None else f", filter {self.filter}")
        return (f"Ledger({self.pipelines[0]} vs {self.pipelines[1]}, {w}x{h}, {spp}: "
                f"interior max |ΔI| {self.interior_max:.3e}, {self.flips} flips "
                f"({100 * self.flip_fraction:.3f}%), scene: {scene})")


def _origin(render: _Rendered) -> tuple[Scene | None, int, str | None]:
    return getattr(render, "scene", None), int(getattr(render, "spp", 1)), getattr(render, "filter", None)


def ledger(a: _Rendered, b: _Rendered) -> Ledger:
    """Compare two renders of the same scene, grid and samples per pixel.

    A pixel agrees when both its pcode and rcode are equal; NaNs are not
    hidden: a NaN in an agreeing pixel makes `interior_max` NaN.  Renders that
    say which scene they are of (`Render.scene`) must say the same one, and
    their `spp` must agree: comparing anything else measures nothing.
    """
    for name, r in (("a", a), ("b", b)):
        if not all(isinstance(getattr(r, k, None), np.ndarray) for k in ("radiance", "pcode", "rcode")):
            raise TypeError(f"{name}: must be a render (a symcompile.Render, or radiance, pcode and rcode "
                            f"arrays), got {type(r).__name__}")
    if a.pcode.shape != b.pcode.shape:
        raise ValueError(f"renders differ in size: {a.pcode.shape} vs {b.pcode.shape}")
    (scene_a, spp_a, filter_a), (scene_b, spp_b, filter_b) = _origin(a), _origin(b)
    if spp_a != spp_b:
        raise ValueError(f"renders differ in samples per pixel: spp {spp_a} vs {spp_b}")
    if filter_a != filter_b:
        raise ValueError(f"renders differ in filter: {filter_a!r} vs {filter_b!r}; the ledger compares two "
                         "renders made alike")
    if scene_a is not None and scene_b is not None and scene_a != scene_b:
        changed = [f.name for f in dataclasses.fields(Scene) if getattr(scene_a, f.name) != getattr(scene_b, f.name)]
        raise ValueError(f"renders are of different scenes (they differ in {', '.join(changed)}): "
                         "the ledger compares two renders of one scene")
    agree = (a.pcode == b.pcode) & (a.rcode == b.rcode)
    diff = np.abs(a.radiance - b.radiance).max(axis=-1)  # NaN propagates through max
    interior = float(np.max(diff[agree], initial=0.0))
    pipelines = (str(getattr(a, "pipeline", "?")), str(getattr(b, "pipeline", "?")))
    return Ledger(interior, int((~agree).sum()), ~agree, int(agree.size), pipelines,
                  scene_a if scene_a is not None else scene_b, spp_a, filter_a)
