"""The result of a render, shared by both pipelines (numpy only)."""

from __future__ import annotations

import dataclasses

import numpy as np

from symcompile.scene import Scene


@dataclasses.dataclass(frozen=True, repr=False)
class Render:
    """docs/scene.md §7: unclipped `radiance` (H, W, 3), chamber codes `pcode`/`rcode` (H, W) uint8.

    `t` (H, W, 2) holds the primary ray's t and the first reflected ray's t'
    (0 where there is no hit); docs/scene.md §10's mirror flip is checked on it.  The
    compiled pipeline fills it only when asked (`render(..., with_t=True)`).
    `scene` and `spp` say what was rendered, so that `ledger()` can refuse to
    compare renders of different things; `scene` is None for a render of raw
    numbers (docs/scene.md §10's mirrored scene) or of another program.  `grad` holds
    the derivatives a gradient render was asked for (views of one (H, W, 3, k)
    array), else None.
    """

    radiance: np.ndarray
    pcode: np.ndarray
    rcode: np.ndarray
    t: np.ndarray | None
    pipeline: str  # "symbolic" or "numeric"
    seconds: float  # wall time of the render call itself
    scene: Scene | None = None
    spp: int = 1
    # d radiance / d parameter, (H, W, 3) per scalar name, of a gradient render (render(..., grad=…))
    grad: dict[str, np.ndarray] | None = None
    filter: str | None = None  # the floor's albedo: None the point sample, "box" the footprint's mean

    @property
    def image(self) -> np.ndarray:
        """`radiance` clipped to [0, 1] (NaNs stay NaN: nothing hides them)."""
        return np.clip(self.radiance, 0.0, 1.0)

    @property
    def shape(self) -> tuple[int, int]:
        return self.pcode.shape  # type: ignore[return-value]

    def with_origin(self, scene: Scene | None, spp: int, filter: str | None = None) -> Render:
        """The same arrays, labelled with the scene, samples per pixel and filter they are a render of."""
        return dataclasses.replace(self, scene=scene, spp=int(spp), filter=filter)

    def __repr__(self) -> str:
        h, w = self.shape
        rows = max(1, (1 << 20) // max(1, w))  # counted in bands: a repr must not allocate a large image
        nan = sum(int(np.isnan(self.radiance[r:r + rows]).any(axis=-1).sum()) for r in range(0, h, rows))
        t = "" if self.t is None else ", with t"
        if self.grad is not None:
            t += f", grad for {len(self.grad)} parameters"
        scene = "raw numbers" if self.scene is None else self.scene.summary()
        if self.filter is not None:
            t += f", filter {self.filter}"
        return (f"Render({self.pipeline}, {w}x{h}, spp {self.spp}{t}, {self.seconds * 1e3:.3g} ms, "
                f"{nan} NaN pixels, scene: {scene})")


def check_size(width: object, height: object) -> tuple[int, int]:
    """Image sizes are positive integers (Python or numpy); the message names the bad one."""
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"{name}: must be a positive integer, got {value!r}")
        if value < 1:
            raise ValueError(f"{name}: must be >= 1, got {value}")
    return int(width), int(height)  # type: ignore[arg-type]
