"""The simulator's request handling, free of any web framework.

`parse` turns untrusted request parameters into a validated scene (or raises `RequestError` naming
the parameter); `render_frame` renders both pipelines, their difference and the ledger;
`probe` decodes one pixel of a stored frame.  Every answer is plain JSON: a NaN (a raw-assembly
frame has thousands) is sent as null next to a count or a flag that says so, never hidden.
"""

from __future__ import annotations

import base64
import collections
import dataclasses
import itertools
import math
from typing import Any

import numpy as np

from symcompile import Scene, SceneError, ledger, render, render_numeric
from symcompile.images import png_bytes
from symcompile.locks import ProcessLock
from symcompile.oracle.numeric import pixel_centres
from symcompile.scene import DEPTHS, MODELS, PRESETS, SELFTESTS
from symcompile.serve import picture
from symcompile.serve.params import RequestError, choice, integer, number, only
from symcompile.variant import ASSEMBLIES

__all__ = ["RequestError", "Request", "parse", "FrameStore", "render_frame", "probe", "presets"]

MIN_SIZE, MAX_SIZE = 64, 512  # the resolution control's range; bounds each request's memory
VIEWS = ("full", "bounce")
FRAMES_KEPT = 4
MAX_FRAME_ID = 2**53
SURFACES = {0: "void", 1: "sphere A", 2: "sphere B", 3: "floor"}
# docs/scene.md §2's working range for the numbers a request may set (checked here, before any Scene is made)
RANGES = {"krf": (0.0, 1.0), "alpha": (0.0, 1.0), "magnify": (1e-4, 1e4), "cx": (-1e4, 1e4), "cy": (-1e4, 1e4)}
FILTERS = ("none", "box")  # the request's spelling of render(filter=None | "box"), docs/scene.md §13
KNOWN = {"preset", "size", "view", "assembly", "filter", "model", "selftest", "depth", *RANGES}


@dataclasses.dataclass(frozen=True)
class Request:
    scene: Scene
    size: int
    view: str
    assembly: str
    filter: str | None = None


def parse(params: dict[str, Any]) -> Request:
    """Validate request parameters; nothing is clamped, anything wrong is refused by name."""
    only(params, KNOWN)
    scene = Scene.preset(choice("preset", params.get("preset", "chapter4"), PRESETS))
    size = integer("size", params.get("size", 256), MIN_SIZE, MAX_SIZE)
    view = choice("view", params.get("view", "full"), VIEWS)
    assembly = choice("assembly", params.get("assembly", "regularized"), ASSEMBLIES)
    filt = choice("filter", params.get("filter", "none"), FILTERS)
    if filt == "box" and assembly != "regularized":
        raise RequestError("filter", "'box' needs the regularized assembly (raw shows docs/scene.md §8's NaNs)")
    changes: dict[str, Any] = {}
    for key, allowed in (("model", MODELS), ("selftest", SELFTESTS)):
        if key in params:
            changes[key] = choice(key, params[key], allowed)
    if "depth" in params:
        changes["depth"] = integer("depth", params["depth"], min(DEPTHS), max(DEPTHS))
    for key in ("krf", "alpha", "magnify"):
        if key in params:
            changes[key] = number(key, params[key], *RANGES[key])
    if "cx" in params or "cy" in params:
        changes["center"] = tuple(number(key, params[key], *RANGES[key]) if key in params else scene.center[k]
                                  for k, key in enumerate(("cx", "cy")))
    try:
        scene = scene.replace(**changes)
    except SceneError as err:
        raise RequestError(err.parameter, err.rule) from None
    return Request(scene, size, view, assembly, None if filt == "none" else filt)


def data_url(image: np.ndarray) -> str:
    """A PNG data URL of a float image in [0, 1] (NaN → magenta) or of a uint8 RGB image."""
    if image.dtype == np.uint8:
        image = image / 255.0
    return "data:image/png;base64," + base64.b64encode(png_bytes(image)).decode()


def finite_or_none(value: float) -> float | None:
    """JSON has no NaN: a NaN (or ±inf) goes out as null, and the response says why next to it."""
    return value if math.isfinite(value) else None


@dataclasses.dataclass
class Frame:
    request: Request
    symbolic: Any
    numeric: Any
    shown: dict[str, np.ndarray]


class FrameStore:
    """The last few frames, so that the hover probe reads what the page shows."""

    def __init__(self, keep: int = FRAMES_KEPT):
        self._frames: collections.OrderedDict[int, Frame] = collections.OrderedDict()
        self._ids = itertools.count(1)
        self._lock = ProcessLock()
        self._keep = keep

    def add(self, frame: Frame) -> int:
        with self._lock:
            fid = next(self._ids)
            self._frames[fid] = frame
            while len(self._frames) > self._keep:
                self._frames.popitem(last=False)
            return fid

    def get(self, fid: int) -> Frame:
        with self._lock:
            if fid not in self._frames:
                raise RequestError("frame", f"no frame {fid} (only the last {self._keep} are kept)")
            return self._frames[fid]


def _nan_pixels(radiance: np.ndarray) -> int:
    return int(np.isnan(radiance).any(axis=-1).sum())


def render_frame(req: Request, store: FrameStore) -> dict[str, Any]:
    """Both pipelines (the numpy oracle has no raw assembly: it is always regularized), the difference
    of their full renders, the ledger; in the bounce view the pictures show I(depth) − I(depth 0)."""
    n, scene = req.size, req.scene
    f = req.filter
    sym, num = render(scene, n, n, assembly=req.assembly, filter=f), render_numeric(scene, n, n, filter=f)
    led = ledger(sym, num)
    ms = {"symbolic": sym.seconds * 1e3, "numeric": num.seconds * 1e3}
    shown = {"symbolic": sym.radiance, "numeric": num.radiance}
    gain = 1.0
    if req.view == "bounce":
        flat = scene.replace(depth=0)
        sym0 = render(flat, n, n, assembly=req.assembly, filter=f)
        num0 = render_numeric(flat, n, n, filter=f)
        shown = {"symbolic": sym.radiance - sym0.radiance, "numeric": num.radiance - num0.radiance}
        ms = {"symbolic": ms["symbolic"] + sym0.seconds * 1e3, "numeric": ms["numeric"] + num0.seconds * 1e3}
        gain = picture.auto_gain(shown["symbolic"], shown["numeric"])
    fid = store.add(Frame(req, sym, num, shown))
    difference, painted = picture.difference_image(sym.radiance, num.radiance, led.flip_mask)
    return {
        "frame": fid, "size": n, "view": req.view, "assembly": req.assembly, "filter": f or "none", "gain": gain,
        **{name: {"png": data_url(np.clip(shown[name] * gain, 0, 1)), "ms": ms[name],
                  "nan_pixels": _nan_pixels(shown[name])} for name in ("symbolic", "numeric")},
        "difference": {"png": data_url(difference), "painted": painted, "scale": picture.scale_description()},
        "ledger": {"interior_max": finite_or_none(led.interior_max), "flips": led.flips, "pixels": led.pixels},
        "scene": req.scene.to_dict(),
    }


def decode(code: int) -> dict[str, Any]:
    """A chamber code of docs/scene.md §7 in words."""
    surface = SURFACES[code & 3]
    return {"code": code, "surface": surface,
            "light0": bool(code & 4), "light1": bool(code & 8),
            "checker": ("positive" if code & 16 else "negative") if surface == "floor" else None}


def _rgb(triple: np.ndarray) -> list[float | None]:
    return [finite_or_none(float(c)) for c in triple]


def probe(store: FrameStore, params: dict[str, Any]) -> dict[str, Any]:
    """One pixel of a stored frame; RGB is what the pictures show before the display gain."""
    only(params, ("frame", "i", "j"))
    for name in ("frame", "i", "j"):
        if name not in params:
            raise RequestError(name, "is required")
    frame = store.get(integer("frame", params["frame"], 1, MAX_FRAME_ID))
    n = frame.request.size
    i, j = integer("i", params["i"], 0, n - 1), integer("j", params["j"], 0, n - 1)
    xs, ys = pixel_centres(frame.request.scene, n, n)
    return {
        "i": i, "j": j, "x": float(xs[j, i]), "y": float(ys[j, i]),
        "primary": decode(int(frame.symbolic.pcode[j, i])),
        "reflected": decode(int(frame.symbolic.rcode[j, i])),
        "primary_numeric": decode(int(frame.numeric.pcode[j, i])),
        "reflected_numeric": decode(int(frame.numeric.rcode[j, i])),
        "rgb": {name: _rgb(frame.shown[name][j, i]) for name in ("symbolic", "numeric")},
        "nan": {name: bool(np.isnan(frame.shown[name][j, i]).any()) for name in ("symbolic", "numeric")},
    }


def presets() -> dict[str, Any]:
    return {name: Scene.preset(name).to_dict() for name in PRESETS}
