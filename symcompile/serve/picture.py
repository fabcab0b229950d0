"""What the simulator paints: the |difference| panel on a log colour scale, and the bounce view's gain.

The difference of two float64 pipelines is rounding (1e-16 … 1e-14) almost everywhere; a linear
scale either shows nothing or saturates thousands of pixels.  A log scale from 1e-16 to 1 shows
rounding and real disagreement apart, and the pixels that are not on that scale (identical, branch
flip, NaN) get colours of their own, counted, so that the page's caption can say what it shows.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from symcompile.images import NAN_COLOUR

LOG10_MIN, LOG10_MAX = -16.0, 0.0
# viridis at 0, 1/4, 1/2, 3/4, 1: perceptually ordered, and it holds neither red, magenta nor black
SCALE = ("#440154", "#3b528b", "#21918c", "#5ec962", "#fde725")
IDENTICAL = "#000000"
FLIP = "#ff3b30"
NAN = "#{:02x}{:02x}{:02x}".format(*NAN_COLOUR)  # the colour images.py paints NaNs in


def rgb8(hex_colour: str) -> tuple[int, int, int]:
    value = int(hex_colour.lstrip("#"), 16)
    return value >> 16, (value >> 8) & 255, value & 255


def log_colours(magnitude: np.ndarray) -> np.ndarray:
    """Positive magnitudes → uint8 RGB along SCALE by log10, linear between anchors (as a CSS gradient).

    Magnitudes below 1e-16 take the scale's first colour and above 1 its last; the colour bar's end
    labels say so ("≤ 1e-16", "≥ 1").
    """
    position = np.clip((np.log10(magnitude) - LOG10_MIN) / (LOG10_MAX - LOG10_MIN), 0.0, 1.0)
    stops = np.linspace(0.0, 1.0, len(SCALE))
    anchors = np.array([rgb8(c) for c in SCALE], dtype=np.float64)
    channels = [np.interp(position, stops, anchors[:, k]) for k in range(3)]
    return np.round(np.stack(channels, axis=-1)).astype(np.uint8)


def difference_image(a: np.ndarray, b: np.ndarray, flip_mask: np.ndarray) -> tuple[np.ndarray, dict[str, int]]:
    """Paint max-over-RGB |a − b| of two (H, W, 3) radiances; return the uint8 image and its pixel counts.

    Precedence: branch flip (red: the ledger's flips, every one of them, NaN or not) over NaN in
    either render where the chambers agree (magenta) over identical (black) over the log scale —
    each pixel is in exactly one class, the counts add up to H·W, and the red count is the ledger's.
    """
    diff = np.abs(a - b).max(axis=-1)  # NaN propagates through max
    flip = np.asarray(flip_mask, dtype=bool)
    nan = np.isnan(diff) & ~flip
    identical = (diff == 0) & ~flip  # NaN == 0 is False
    scaled = ~(nan | flip | identical)
    image = np.zeros(diff.shape + (3,), dtype=np.uint8)
    image[scaled] = log_colours(diff[scaled])
    for mask, colour in ((identical, IDENTICAL), (flip, FLIP), (nan, NAN)):
        image[mask] = rgb8(colour)
    counts = {"scale": int(scaled.sum()), "identical": int(identical.sum()),
              "flip": int(flip.sum()), "nan": int(nan.sum())}
    return image, counts


def scale_description() -> dict[str, Any]:
    """The colour scale and the off-scale classes, as the page needs them for its colour bar and caption
    (the keys of `classes` are those of `difference_image`'s counts)."""
    return {"log10_min": LOG10_MIN, "log10_max": LOG10_MAX, "colours": list(SCALE),
            "classes": [{"key": "identical", "colour": IDENTICAL, "name": "black", "label": "identical"},
                        {"key": "flip", "colour": FLIP, "name": "red", "label": "branch flip"},
                        {"key": "nan", "colour": NAN, "name": "magenta", "label": "NaN where the chambers agree"}]}


def auto_gain(*terms: np.ndarray) -> float:
    """The display gain of the bounce view: the largest 1-2-5 step g ≥ 1 with g·p ≤ 1.

    p is the 99.5th percentile of the positive, finite max-over-RGB values of all `terms` (one gain
    for both pipelines, so that they stay comparable); a term with no positive value gets gain 1.
    """
    values = np.concatenate([t.max(axis=-1).ravel() for t in terms])
    values = values[np.isfinite(values) & (values > 0)]
    if values.size == 0:
        return 1.0
    limit = 1.0 / float(np.percentile(values, 99.5))
    if limit <= 1.0:
        return 1.0
    decade = 10.0 ** math.floor(math.log10(limit))
    return max(step * decade for step in (1.0, 2.0, 5.0, 10.0) if step * decade <= limit * (1 + 1e-12))
