"""`fit(target, scene, free=…)`: inverse rendering by Gauss–Newton with the compiled Jacobian.

The residual is the radiance of the scene minus the target, every pixel and
channel; its Jacobian is a gradient render (`render.py`: interior term, plus
the boundary term at spp > 1).  The optimiser is scipy's trust-region
reflective least squares (`least_squares(method="trf")`), a Levenberg–
Marquardt-like Gauss–Newton method that takes bounds.

Staying inside valid scenes (docs/scene.md §2): the rules that are boxes on one
parameter (albedos, colours and ka, kd, ks ≥ 0, mirror weights and α in
[0, 1], radii and e in [1e-3, 1e3], …) are given to the optimiser as bounds,
and its iterates stay strictly inside them.  The rules that tie parameters
together (spheres disjoint, the eye and the lights outside them, B above the
floor, e > R) are checked by building the trial `Scene`: a trial point that
breaks one gets a non-finite residual, and trf answers that by shrinking its
trust region to a quarter of the step and trying again — the step is
shortened, never clamped into another scene.  A fitted scene is a valid
`Scene` by construction.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from symcompile.gradients.names import expand
from symcompile.gradients.render import render_gradient
from symcompile.memory import check_spp
from symcompile.result import Render
from symcompile.scene import MAX_COLOUR, MAX_COORDINATE, SCALAR_RANGE, Scene, SceneError

UNIT_INTERVAL = ("krA", "krB", "krf", "alpha")


@dataclasses.dataclass(frozen=True)
class FitResult:
    """What a fit found: the fitted scene, and how it got there.

    `loss` is the mean squared radiance residual (over pixels and channels) at
    the start and after every iteration (accepted step); `iterations` counts
    those steps; `seconds` is the wall time of the whole fit.
    """

    scene: Scene
    iterations: int
    loss: list[float]
    seconds: float
    free: tuple[str, ...]
    values: dict[str, float]
    evaluations: int  # renders of the residual, accepted or not
    refused: int  # trial points outside the valid scenes (steps shortened)
    message: str

    def __repr__(self) -> str:
        return (f"FitResult({len(self.free)} parameters, {self.iterations} iterations, loss {self.loss[0]:.3g} → "
                f"{self.loss[-1]:.3g}, {self.seconds:.3g} s)")


def bounds(name: str) -> tuple[float, float]:
    """docs/scene.md §2's box for one scalar parameter (its working range; open ends are kept by trf's interior
    steps)."""
    if name in SCALAR_RANGE:
        low, high, _ = SCALAR_RANGE[name]
        return low, high
    if name in UNIT_INTERVAL:
        return 0.0, 1.0
    base, _, part = name.rpartition("_")
    if base in ("ambient", "matA", "matB") or (base in ("L0", "L1") and part in "rgb"):
        return 0.0, MAX_COLOUR
    return -MAX_COORDINATE, MAX_COORDINATE  # Cb, light positions, cx, cy


# The largest radiance a scene in the working range can produce, per channel (docs/scene.md §2, §4, §6):
# shade ≤ ka·ambient + Σ over 2 lights of colour·(kd·albedo·1 + ks·1), every factor at most MAX_COLOUR,
# and with mirror weights ≤ 1 a pixel adds at most two bounces' shades to its own.  A target beyond it
# cannot be matched, and its squared residuals overflow: the fit would stop at once with loss inf.
MAX_RADIANCE = 3 * (MAX_COLOUR**2 + 2 * MAX_COLOUR * (MAX_COLOUR**2 + MAX_COLOUR))


def _target(target: Any) -> np.ndarray:
    radiance = target.radiance if isinstance(target, Render) else target
    radiance = np.asarray(radiance)
    if radiance.ndim != 3 or radiance.shape[2] != 3 or radiance.shape[0] < 1 or radiance.shape[1] < 1:
        raise ValueError(f"target: must be an (H, W, 3) radiance array or a Render, got shape {radiance.shape}")
    if not np.issubdtype(radiance.dtype, np.number) or np.iscomplexobj(radiance):
        raise ValueError(f"target: must hold real numbers, got {radiance.dtype}")
    if not np.issubdtype(radiance.dtype, np.floating):  # an 8-bit image's 0…255 fitted as radiance means nothing
        raise ValueError(f"target: must be floating-point radiance, got {radiance.dtype} (an 8-bit image array: "
                         "pass image / 255.0 and fit with clip=True)")
    radiance = radiance.astype(np.float64)
    if not np.isfinite(radiance).all():
        raise ValueError("target: must be finite (it holds NaN or infinite values)")
    largest = float(np.abs(radiance).max())
    if largest > MAX_RADIANCE:
        raise ValueError(f"target: values must lie within ±{MAX_RADIANCE:.3g}, the largest radiance a scene in "
                         f"the working range can produce (docs/scene.md §2), got {largest:.3g}")
    return radiance


def load_target(path: str) -> np.ndarray:
    """A target image from a file: .npy holds (H, W, 3) radiance, .npz the arrays `symcompile render
    --save` writes (its `radiance`); an image file (PNG, …) holds the displayed image, 8 bits per
    channel, read as values in [0, 1] (fit it with `clip=True`)."""
    from pathlib import Path

    suffix = Path(path).suffix.lower()
    try:
        if suffix == ".npy":
            return _target(np.load(path, allow_pickle=False))
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as arrays:
                if "radiance" not in arrays.files:
                    raise ValueError(f"a .npz target must hold a 'radiance' array (as `symcompile render --save` "
                                     f"writes), got {', '.join(arrays.files) or 'no arrays'}")
                return _target(arrays["radiance"])
        from PIL import Image

        with Image.open(path) as image:
            if image.mode not in ("RGB", "RGBA", "L", "LA", "P", "1", "CMYK", "YCbCr"):  # 16-bit, 32-bit, float
                raise ValueError(f"a {image.mode} image has more than 8 bits per channel, which converting to RGB "
                                 "would clip; save the radiance as .npy instead")
            return np.asarray(image.convert("RGB"), dtype=np.float64) / 255.0
    except OSError as err:
        raise ValueError(f"--target: cannot read {path}: {getattr(err, 'strerror', None) or err}") from None
    except ValueError as err:
        raise ValueError(f"--target: {path}: {err}") from None


def fit(target: Any, scene: Scene, free: Any, spp: int = 1, *, boundary: bool = True, max_iterations: int = 50,
        threads: int | None = None, callback: Callable[[int, float, Scene], Any] | None = None,
        tolerance: float = 1e-15, clip: bool = False) -> FitResult:
    """Fit the `free` parameters of `scene` so that its render matches `target` (least squares).

    `target`: an (H, W, 3) radiance array or a `Render`; it is rendered at
    `spp` (a perfect square).  `free`: parameter names as for `render(grad=…)`
    (vector names expand).  `boundary=False` drops the boundary term from
    the Jacobian at spp > 1 (to measure what it is worth).  `callback(iteration,
    loss, scene)` is called at the start and after every iteration; returning
    True stops the fit.  `tolerance` is scipy's ftol/xtol/gtol.  `clip=True`
    fits the displayed image (radiance clipped to [0, 1], as in a PNG) instead
    of the radiance: where a pixel is clipped its derivative is 0.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: must be a symcompile.Scene, got {type(scene).__name__}")
    from scipy.optimize import least_squares  # the [fit] extra

    goal = _target(target)
    height, width = goal.shape[:2]
    names = expand(free, "free")
    k = check_spp(spp)
    if isinstance(max_iterations, (bool, np.bool_)) or not isinstance(max_iterations, (int, np.integer)) \
            or max_iterations < 1:
        raise ValueError(f"max_iterations: must be a positive integer, got {max_iterations!r}")
    max_iterations = int(max_iterations)
    for option, flag in (("boundary", boundary), ("clip", clip)):
        if not isinstance(flag, (bool, np.bool_)):
            raise TypeError(f"{option}: must be True or False, got {type(flag).__name__} {flag!r:.20}")
    if (isinstance(tolerance, (bool, np.bool_)) or not isinstance(tolerance, (int, float, np.integer, np.floating))
            or not math.isfinite(tolerance) or not np.finfo(float).eps < tolerance < 1):
        raise ValueError(f"tolerance: must be a number in (2.2e-16, 1) (scipy's ftol/xtol/gtol), got {tolerance!r}")
    if callback is not None and not callable(callback):
        raise TypeError(f"callback: must be a function callback(iteration, loss, scene), or None; "
                        f"got {type(callback).__name__}")
    start_values = scene.kernel_values()
    x0 = np.array([start_values[n] for n in names])
    box = np.array([bounds(n) for n in names]).T
    outside = (x0 < box[0]) | (x0 > box[1])
    if outside.any():
        raise ValueError(f"scene: {names[int(np.argmax(outside))]} lies outside its docs/scene.md §2 range")
    count = goal.size
    state: dict[str, Any] = {"x": None, "jac": None, "loss_at": None, "evaluations": 0, "refused": 0, "loss": []}
    began = time.perf_counter()

    def scene_at(x: np.ndarray) -> Scene | None:
        try:
            return scene.with_parameters(dict(zip(names, map(float, x))))
        except SceneError:
            return None

    def residual(x: np.ndarray) -> np.ndarray:
        state["evaluations"] += 1
        trial = scene_at(x)
        if trial is None:  # outside the valid scenes: trf shortens its step and tries again
            state["refused"] += 1
            return np.full(count, np.inf)
        out = render_gradient(trial, width, height, names, spp=k * k, threads=threads, boundary_term=boundary)
        jac = next(iter(out.grad.values())).base.reshape(count, len(names))
        value = out.radiance.ravel()
        if clip:
            jac = np.where(((value >= 0.0) & (value <= 1.0))[:, None], jac, 0.0)
            value = np.clip(value, 0.0, 1.0)
        r = value - goal.ravel()
        state.update(x=x.copy(), jac=jac, loss_at=float(np.mean(r * r)))
        return r

    def jacobian(x: np.ndarray) -> np.ndarray:
        """Called once per accepted point: the iteration's progress is reported here."""
        if state["x"] is None or not np.array_equal(state["x"], x):
            residual(x)
        if not state["loss"]:  # the start: a parameter the image does not depend on cannot be fitted
            dead = [n for n, col in zip(names, state["jac"].T) if not col.any()]
            if dead:
                raise ValueError(f"free: {', '.join(dead)} {'has' if len(dead) == 1 else 'have'} no effect on "
                                 "this image (the derivative is 0 at every pixel): cannot be fitted")
        state["loss"].append(state["loss_at"])
        iteration = len(state["loss"]) - 1
        said = None if callback is None else callback(iteration, state["loss_at"], scene_at(x))
        if isinstance(said, (bool, np.bool_)) and said:  # True or numpy's True (a comparison's result) stops
            raise _Stop(x, "stopped by the callback")
        if iteration >= max_iterations:
            raise _Stop(x, f"stopped after max_iterations = {max_iterations}")
        return state["jac"]

    try:
        found = least_squares(residual, x0, jac=jacobian, bounds=(box[0], box[1]), method="trf",
                              x_scale="jac", ftol=tolerance, xtol=tolerance, gtol=tolerance,
                              max_nfev=20 * max_iterations)
        x, message = found.x, str(found.message)
    except _Stop as stop:
        x, message = stop.x, stop.message
    final = scene_at(x)
    if state["x"] is None or not np.array_equal(state["x"], x):
        residual(x)
    if state["loss_at"] != state["loss"][-1]:
        state["loss"].append(state["loss_at"])
    return FitResult(final, len(state["loss"]) - 1, state["loss"], time.perf_counter() - began, names,
                     dict(zip(names, map(float, x))), state["evaluations"], state["refused"], message)


class _Stop(Exception):
    def __init__(self, x: np.ndarray, message: str):
        super().__init__(message)
        self.x, self.message = x.copy(), message
