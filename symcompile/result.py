"""The result of a render, shared by both pipelines (numpy only)."""

from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True)
class Render:
    """SPEC §7: unclipped `radiance` (H, W, 3), chamber codes `pcode`/`rcode` (H, W) uint8.

    `t` (H, W, 2) holds the primary ray's t and the first reflected ray's t'
    (0 where there is no hit); SPEC §10's mirror flip is checked on it.  The
    compiled pipeline fills it only when asked (`render(..., with_t=True)`).
    """

    radiance: np.ndarray
    pcode: np.ndarray
    rcode: np.ndarray
    t: np.ndarray | None
    pipeline: str  # "symbolic" or "numeric"
    seconds: float  # wall time of the render call itself

    @property
    def image(self) -> np.ndarray:
        """`radiance` clipped to [0, 1] (NaNs stay NaN: nothing hides them)."""
        return np.clip(self.radiance, 0.0, 1.0)

    @property
    def shape(self) -> tuple[int, int]:
        return self.pcode.shape  # type: ignore[return-value]


def check_size(width: object, height: object) -> tuple[int, int]:
    """Image sizes are positive integers; the message names the bad one."""
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"{name}: must be a positive integer, got {value!r}")
        if value < 1:
            raise ValueError(f"{name}: must be >= 1, got {value}")
    return int(width), int(height)  # type: ignore[arg-type]
