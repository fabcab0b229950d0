"""Image output through Pillow: images in [0, 1], masks, side-by-side panels; the format a file name asks for."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from symcompile.scene import write_atomic

NAN_COLOUR = (255, 0, 255)  # NaN pixels are painted, never hidden
BAND_PIXELS = 1 << 16  # to_rgb8 converts this many pixels at a time: its float temporaries stay small
TO_RGB8_BAND_BYTES = 8 << 20  # … a few float64 copies of one such band, beside the uint8 result
# Peak bytes per pixel of writing an image, over what the caller holds: the 8-bit RGB array (3), Pillow's
# copy of it (4: RGBX) and the encoded bytes (about 3 for noise); measured (peak RSS, 2048² and 3072² noise)
# at 7.1-8.1 for PNG, JPEG, TIFF, BMP and PPM, and 42 for lossless WebP (libwebp's own buffers).
WRITE_BYTES_PER_PIXEL = {"WEBP": 48}
DEFAULT_WRITE_BYTES_PER_PIXEL = 10

# file name suffix → Pillow format, and the options each is written with (8-bit RGB, lossless where it can be)
_SUFFIXES = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".tif": "TIFF", ".tiff": "TIFF", ".bmp": "BMP",
             ".webp": "WEBP", ".ppm": "PPM"}
_OPTIONS: dict[str, dict[str, object]] = {"JPEG": {"quality": 95, "subsampling": 0}, "WEBP": {"lossless": True}}


def to_rgb8(image: np.ndarray) -> np.ndarray:
    """(H, W, 3) floats in [0, 1] (or (H, W) grey / bool) → uint8 RGB; NaN → magenta.

    Converted in bands of rows, so a large image costs its 3 bytes per pixel
    and not several float64 copies of itself.
    """
    image = np.asarray(image)
    height, width = image.shape[:2]
    out = np.empty((height, width, 3), dtype=np.uint8)
    rows = max(1, BAND_PIXELS // max(1, width))
    for r0 in range(0, height, rows):
        band = np.asarray(image[r0:r0 + rows], dtype=np.float64)
        if band.ndim == 2:
            band = np.repeat(band[..., None], 3, axis=-1)
        nan = np.isnan(band).any(axis=-1)
        rgb = np.round(np.clip(np.where(nan[..., None], 0.0, band), 0.0, 1.0) * 255).astype(np.uint8)
        rgb[nan] = NAN_COLOUR
        out[r0:r0 + rows] = rgb
    return out


def image_formats() -> dict[str, str]:
    """The file name suffixes this Pillow can write, and their formats."""
    from PIL import Image, features

    Image.init()
    return {suffix: fmt for suffix, fmt in _SUFFIXES.items()
            if fmt in Image.SAVE and (fmt != "WEBP" or features.check("webp"))}


def image_format(path: str | os.PathLike[str], parameter: str = "path") -> str:
    """The Pillow format a file name's suffix names; ValueError naming `parameter` for any other suffix."""
    suffix = Path(path).suffix.lower()
    formats = image_formats()
    if suffix not in formats:
        known = ", ".join(sorted(formats))
        got = f"suffix {suffix!r}" if suffix else "no suffix"
        raise ValueError(f"{parameter}: an image file name must end in one of {known}; {os.fspath(path)} has {got}")
    return formats[suffix]


def image_bytes(image: np.ndarray, fmt: str = "PNG") -> bytes:
    """An image (see `to_rgb8`) encoded in a Pillow format."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(to_rgb8(image), "RGB").save(buf, format=fmt, **_OPTIONS.get(fmt, {}))
    return buf.getvalue()


def write_bytes(width: int, height: int, fmt: str) -> int:
    """Memory that writing a width × height image in `fmt` takes at its peak (for the memory guard)."""
    return width * height * WRITE_BYTES_PER_PIXEL.get(fmt, DEFAULT_WRITE_BYTES_PER_PIXEL)


def png_bytes(image: np.ndarray) -> bytes:
    return image_bytes(image, "PNG")


def save_image(path: str | os.PathLike[str], image: np.ndarray, parameter: str = "path") -> None:
    """Write an image in the format its suffix names (.png, .jpg, .tif, .bmp, .webp, .ppm), atomically.

    Errors name `parameter`: an unknown suffix, or a size the format cannot hold
    (JPEG stops at 65,500 pixels a side, WebP at 16,383).
    """
    fmt = image_format(path, parameter)
    try:
        data = image_bytes(image, fmt)
    except (OSError, ValueError) as err:  # Pillow's "image too large for this format"
        height, width = np.shape(image)[:2]
        raise ValueError(f"{parameter}: cannot write a {width}x{height} image as {fmt}: {err}") from None
    write_atomic(path, data)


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
