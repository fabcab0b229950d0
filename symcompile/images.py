"""PNG output through Pillow: images in [0, 1], masks, side-by-side panels."""

from __future__ import annotations

import io
import os

import numpy as np

from symcompile.scene import write_atomic

NAN_COLOUR = (255, 0, 255)  # NaN pixels are painted, never hidden


def to_rgb8(image: np.ndarray) -> np.ndarray:
    """(H, W, 3) floats in [0, 1] (or (H, W) grey / bool) → uint8 RGB; NaN → magenta."""
    image = np.asarray(image, dtype=np.float64)
    if image.ndim == 2:
        image = np.repeat(image[..., None], 3, axis=-1)
    nan = np.isnan(image).any(axis=-1)
    rgb = np.round(np.clip(np.where(nan[..., None], 0.0, image), 0.0, 1.0) * 255).astype(np.uint8)
    rgb[nan] = NAN_COLOUR
    return rgb


def png_bytes(image: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(to_rgb8(image), "RGB").save(buf, format="PNG")
    return buf.getvalue()


def save_png(path: str | os.PathLike[str], image: np.ndarray) -> None:
    """Write an image (see `to_rgb8`) as PNG, atomically."""
    write_atomic(path, png_bytes(image))


def side_by_side(*panels: np.ndarray, gap: int = 4) -> np.ndarray:
    """Panels of equal height, left to right, on a white gap; each converted by `to_rgb8`."""
    rgb = [to_rgb8(p).astype(np.float64) / 255 for p in panels]
    h = max(p.shape[0] for p in rgb)
    parts = []
    for p in rgb:
        pad = np.ones((h, p.shape[1], 3))
        pad[: p.shape[0]] = p
        parts += [pad, np.ones((h, gap, 3))]
    return np.concatenate(parts[:-1], axis=1)
