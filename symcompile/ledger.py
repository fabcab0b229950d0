"""The chapter's two-number ledger (SPEC §9): interior max |ΔI| and branch flips."""

from __future__ import annotations

import dataclasses
from typing import Protocol

import numpy as np


class _Rendered(Protocol):
    radiance: np.ndarray
    pcode: np.ndarray
    rcode: np.ndarray


@dataclasses.dataclass(frozen=True)
class Ledger:
    interior_max: float  # largest |Δradiance| over agreeing pixels (NaN if a NaN is there)
    flips: int  # pixels whose primary or reflected chamber differs
    flip_mask: np.ndarray  # (H, W) bool, True where a pixel flipped
    pixels: int

    @property
    def flip_fraction(self) -> float:
        return self.flips / self.pixels

    def __str__(self) -> str:
        return (f"interior max |ΔI| = {self.interior_max:.3e}   "
                f"branch flips = {self.flips} of {self.pixels} ({100 * self.flip_fraction:.3f}%)")


def ledger(a: _Rendered, b: _Rendered) -> Ledger:
    """Compare two renders of the same scene and grid.

    A pixel agrees when both its pcode and rcode are equal; NaNs are not
    hidden: a NaN in an agreeing pixel makes `interior_max` NaN.
    """
    if a.pcode.shape != b.pcode.shape:
        raise ValueError(f"renders differ in size: {a.pcode.shape} vs {b.pcode.shape}")
    agree = (a.pcode == b.pcode) & (a.rcode == b.rcode)
    diff = np.abs(a.radiance - b.radiance).max(axis=-1)  # NaN propagates through max
    interior = float(np.max(diff[agree], initial=0.0))
    return Ledger(interior, int((~agree).sum()), ~agree, int(agree.size))
