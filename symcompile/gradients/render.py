"""`render(scene, W, H, grad=names)`: the image and its exact derivatives in one compiled pass.

At spp = 1 the grid kernel (`kernel.py`) runs over the image like the plain
kernel and stores, beside the radiance and the codes, d radiance / dθ for
every chosen θ: point samples are piecewise smooth in θ, and this is their
derivative wherever the pixel's chambers do not change.

At spp = k² > 1 the pixel is the average of its k×k strata, and its
derivative has two parts (Reynolds transport): the average of the strata's
interior derivatives, computed here on the k-times finer grid in bands of
rows exactly as `render` supersamples, and the boundary term of the chamber
boundaries that cross the pixel, added by `boundary.py` from the fine grid's
chamber codes.
"""

from __future__ import annotations

import time

import numpy as np

from symcompile.gradients import boundary
from symcompile.gradients.kernels import compiled
from symcompile.gradients.names import expand
from symcompile.memory import SUPERSAMPLE_BAND, check_render_memory, check_spp
from symcompile.result import Render, check_size
from symcompile.runtime.calls import Call, check_threads, share
from symcompile.runtime.frame import output_buffers, variant_of
from symcompile.scene import Scene


def scalars_for(params: tuple[str, ...], values: dict[str, float]) -> np.ndarray:
    return np.array([values[n] for n in params], dtype=np.float64)


def _jacobian_out(out: Render | None, shape: tuple[int, ...], names: tuple[str, ...]) -> np.ndarray:
    """A fresh (H, W, 3, k) array, or the one behind an earlier gradient render's `grad` views."""
    if out is None:
        return np.empty(shape)
    if out.grad is None or tuple(out.grad) != names:
        raise ValueError(f"out: a gradient render needs an earlier Render with grad for {names}, "
                         f"got grad for {None if out.grad is None else tuple(out.grad)}")
    base = next(iter(out.grad.values())).base
    if not isinstance(base, np.ndarray) or base.shape != shape or not base.flags.c_contiguous \
            or not base.flags.writeable:
        raise ValueError(f"out: its grad arrays must be views of one writable (H, W, 3, k) = {shape} array")
    return base


def render_gradient(scene: Scene, width: int, height: int, grad: object, *, spp: int = 1,
                    threads: int | None = None, with_t: bool = False, out: Render | None = None,
                    boundary_term: bool = True) -> Render:
    """The render of `scene` with `Render.grad[name]` = d radiance / d name, (H, W, 3), per scalar name.

    `boundary_term=False` leaves the boundary term out at spp > 1 (the
    interior average alone: what automatic differentiation of the samples gives).
    """
    return gradient_parts(scene, width, height, grad, spp=spp, threads=threads, with_t=with_t, out=out,
                          boundary_term=boundary_term)[0]


def gradient_parts(scene: Scene, width: int, height: int, grad: object, *, spp: int = 1,
                   threads: int | None = None, with_t: bool = False, out: Render | None = None,
                   boundary_term: bool = True) -> tuple[Render, boundary.Boundary | None]:
    """`render_gradient`, and the boundary term's own record (None at spp = 1 or without it)."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: must be a symcompile.Scene, got {type(scene).__name__}")
    names = expand(grad)
    width, height = check_size(width, height)
    threads, k = check_threads(threads), check_spp(spp)
    nk = len(names)
    grad_bytes = height * width * 3 * nk * 8
    band_bytes = (SUPERSAMPLE_BAND * k) * (width * k) * (3 * nk + 3) * 8 * min(threads, 4) if k > 1 else 0
    codes_bytes = 3 * height * width * k * k if k > 1 else 0
    check_render_memory(width, height, k * k, with_t=with_t, threads=threads, outputs=out is None,
                        extra=(grad_bytes if out is None else 0) + band_bytes + codes_bytes,
                        extra_for="the derivatives and their supersampling bands")
    variant = variant_of(scene)
    grid = compiled("grid", variant, names)
    radiance, pcode, rcode, tvals = output_buffers(height, width, with_t, out)
    jac = _jacobian_out(out, (height, width, 3, nk), names)
    values = scene.kernel_values()
    scalars = scalars_for(grid.params, values)

    start = time.perf_counter()
    edges = None
    if k == 1:
        Call(grid.library, scalars, (), (), (radiance, pcode, rcode, tvals, None, jac)).run(
            height, width, (0, height, 0, width), threads)
    else:
        codes = np.empty((height * k, width * k, 3), dtype=np.uint8)

        def band(a: int) -> None:
            b = min(a + SUPERSAMPLE_BAND, height)
            n = b - a
            rad = np.empty((n * k, width * k, 3))
            pc, rc, r2 = (np.empty((n * k, width * k), dtype=np.uint8) for _ in range(3))
            tv = np.empty((n * k, width * k, 2)) if with_t else None
            jf = np.empty((n * k, width * k, 3, nk))
            Call(grid.library, scalars, (), (), (rad, pc, rc, tv, r2, jf)).run(
                height * k, width * k, (a * k, b * k, 0, width * k))
            radiance[a:b] = rad.reshape(n, k, width, k, 3).mean(axis=(1, 3))
            jac[a:b] = jf.reshape(n, k, width, k, 3, nk).mean(axis=(1, 3))
            mid = k // 2  # codes and t of the stratum at (or right of) the pixel centre, as render()
            pcode[a:b], rcode[a:b] = pc[mid::k, mid::k], rc[mid::k, mid::k]
            if tv is not None:
                tvals[a:b] = tv[mid::k, mid::k]
            codes[a * k:b * k] = np.stack([pc, rc, r2], axis=-1)

        share(band, range(0, height, SUPERSAMPLE_BAND), threads)
        if boundary_term:
            edges = boundary.term(variant, names, values, codes, k)
            jac += edges.jacobian
    seconds = time.perf_counter() - start
    result = Render(radiance, pcode, rcode, tvals, "symbolic", seconds, spp=k * k,
                    grad={name: jac[..., n] for n, name in enumerate(names)})
    return result.with_origin(scene, k * k), edges
