"""The simulator's request handling, free of any web framework.

`parse` turns untrusted request parameters into a validated scene (or raises
`RequestError` naming the parameter); `render_frame` renders both pipelines,
their difference and the ledger; `probe` decodes one pixel of a stored frame.
"""

from __future__ import annotations

import base64
import collections
import dataclasses
import itertools
import math
import threading
from typing import Any

import numpy as np

from symcompile import Scene, SceneError, ledger, render, render_numeric
from symcompile.images import png_bytes
from symcompile.oracle.numeric import pixel_centres
from symcompile.scene import PRESETS

MIN_SIZE, MAX_SIZE = 64, 512  # the resolution control's range; bounds each request's memory
VIEWS = ("full", "bounce")
FRAMES_KEPT = 4
SURFACES = {0: "void", 1: "sphere A", 2: "sphere B", 3: "floor"}


class RequestError(ValueError):
    def __init__(self, parameter: str, message: str):
        super().__init__(f"{parameter}: {message}")
        self.parameter = parameter


@dataclasses.dataclass(frozen=True)
class Request:
    scene: Scene
    size: int
    view: str


def _choice(name: str, value: Any, allowed: tuple) -> Any:
    if value not in allowed:
        raise RequestError(name, f"must be one of {list(allowed)}, got {value!r}")
    return value


def _float(name: str, value: Any) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise RequestError(name, f"must be a number, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(number):
        raise RequestError(name, f"must be a finite number, got {value!r}")
    return number


def _int(name: str, value: Any) -> int:
    number = _float(name, value)
    if number != int(number):
        raise RequestError(name, f"must be an integer, got {value!r}")
    return int(number)


SCENE_FIELDS = {"model": "model", "selftest": "selftest", "depth": "depth", "krf": "krf", "alpha": "alpha",
                "magnify": "magnify"}
KNOWN = {"preset", "size", "view", "cx", "cy", *SCENE_FIELDS}


def parse(params: dict[str, Any]) -> Request:
    """Validate request parameters; nothing is clamped, anything wrong is refused by name."""
    unknown = sorted(set(params) - KNOWN)
    if unknown:
        raise RequestError(unknown[0], f"is not a parameter (known: {', '.join(sorted(KNOWN))})")
    preset = _choice("preset", params.get("preset", "chapter4"), PRESETS)
    size = _int("size", params.get("size", 256))
    if not MIN_SIZE <= size <= MAX_SIZE:
        raise RequestError("size", f"must lie in [{MIN_SIZE}, {MAX_SIZE}], got {size}")
    view = _choice("view", params.get("view", "full"), VIEWS)
    changes: dict[str, Any] = {}
    for key, field in SCENE_FIELDS.items():
        if key in params:
            value = params[key]
            changes[field] = (_int(key, value) if key == "depth"
                              else value if key in ("model", "selftest") else _float(key, value))
    scene = Scene.preset(preset)
    if "cx" in params or "cy" in params:
        changes["center"] = (_float("cx", params.get("cx", scene.center[0])),
                             _float("cy", params.get("cy", scene.center[1])))
    try:
        scene = scene.replace(**changes)
    except SceneError as err:
        raise RequestError(err.parameter, err.rule) from None
    return Request(scene, size, view)


def data_url(image: np.ndarray) -> str:
    return "data:image/png;base64," + base64.b64encode(png_bytes(image)).decode()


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
        self._lock = threading.Lock()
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


def _difference(sym, num, flips: np.ndarray) -> np.ndarray:
    diff = np.abs(sym.radiance - num.radiance).max(axis=-1) * 1e15
    image = np.repeat(np.clip(diff, 0.0, 1.0)[..., None], 3, axis=-1)
    image[flips] = 1.0  # branch flips in white
    return image


def render_frame(req: Request, store: FrameStore) -> dict[str, Any]:
    n, scene = req.size, req.scene
    sym, num = render(scene, n, n), render_numeric(scene, n, n)
    led = ledger(sym, num)
    ms = {"symbolic": sym.seconds * 1e3, "numeric": num.seconds * 1e3}
    shown = {"symbolic": sym.radiance, "numeric": num.radiance}
    if req.view == "bounce":  # the reflected term alone: I(depth) − I(depth 0)
        flat = scene.replace(depth=0)
        sym0, num0 = render(flat, n, n), render_numeric(flat, n, n)
        shown = {"symbolic": sym.radiance - sym0.radiance, "numeric": num.radiance - num0.radiance}
        ms = {"symbolic": ms["symbolic"] + sym0.seconds * 1e3, "numeric": ms["numeric"] + num0.seconds * 1e3}
    fid = store.add(Frame(req, sym, num, shown))
    return {
        "frame": fid, "size": n, "view": req.view,
        "symbolic": {"png": data_url(np.clip(shown["symbolic"], 0, 1)), "ms": ms["symbolic"]},
        "numeric": {"png": data_url(np.clip(shown["numeric"], 0, 1)), "ms": ms["numeric"]},
        "difference": {"png": data_url(_difference(sym, num, led.flip_mask))},
        "ledger": {"interior_max": led.interior_max, "flips": led.flips, "pixels": led.pixels},
        "scene": req.scene.to_dict(),
    }


def decode(code: int) -> dict[str, Any]:
    """A chamber code of SPEC §7 in words."""
    surface = SURFACES[code & 3]
    return {"code": code, "surface": surface,
            "light0": bool(code & 4), "light1": bool(code & 8),
            "checker": ("positive" if code & 16 else "negative") if surface == "floor" else None}


def probe(store: FrameStore, params: dict[str, Any]) -> dict[str, Any]:
    unknown = sorted(set(params) - {"frame", "i", "j"})
    if unknown:
        raise RequestError(unknown[0], "is not a parameter (known: frame, i, j)")
    for name in ("frame", "i", "j"):
        if name not in params:
            raise RequestError(name, "is required")
    frame = store.get(_int("frame", params["frame"]))
    n = frame.request.size
    i, j = _int("i", params["i"]), _int("j", params["j"])
    for name, v in (("i", i), ("j", j)):
        if not 0 <= v < n:
            raise RequestError(name, f"must lie in [0, {n - 1}], got {v}")
    xs, ys = pixel_centres(frame.request.scene, n, n)
    return {
        "i": i, "j": j, "x": float(xs[j, i]), "y": float(ys[j, i]),
        "primary": decode(int(frame.symbolic.pcode[j, i])),
        "reflected": decode(int(frame.symbolic.rcode[j, i])),
        "primary_numeric": decode(int(frame.numeric.pcode[j, i])),
        "reflected_numeric": decode(int(frame.numeric.rcode[j, i])),
        "rgb": {"symbolic": [float(c) for c in frame.shown["symbolic"][j, i]],
                "numeric": [float(c) for c in frame.shown["numeric"][j, i]]},
    }


def presets() -> dict[str, Any]:
    return {name: Scene.preset(name).to_dict() for name in PRESETS}
