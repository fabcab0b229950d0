"""The numpy oracle: a vectorised numeric ray caster written from the scene specification (docs/scene.md) alone.

Explicit roots, runtime selection by masks: each level works only on the
pixels whose ray is still alive (index arrays, not a total expression), and
the nearest candidate is picked by `argmin` over a (n, 3) table of ray
parameters — whose first-minimum rule *is* the scene specification's tie order A < B < floor.
It shares no expression code with the symbolic front end (it imports only
`scene`, `result` and `memory`), so the ledger compares two independent implementations.

The caster runs on a `Geometry`, not on a `Scene`, so that docs/scene.md §10's mirrored
scene (which breaks §2's rules on purpose) can be rendered through it.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np

from symcompile.memory import CHUNK_SAMPLES, check_render_memory, check_spp
from symcompile.oracle import box
from symcompile.result import Render, check_size
from symcompile.scene import Scene
from symcompile.variant import check_filter


@dataclasses.dataclass(frozen=True)
class Geometry:
    """The numbers the caster needs, with no validation (see module docstring)."""

    eye: np.ndarray  # (3,)
    centres: np.ndarray  # (2, 3): sphere A, sphere B
    radii: np.ndarray  # (2,)
    present: tuple[bool, bool]  # sphere B and floor
    light_pos: np.ndarray  # (2, 3)
    light_col: np.ndarray  # (2, 3)
    light_on: tuple[bool, bool]
    albedo: np.ndarray  # (2, 3): matA, matB
    kr: np.ndarray  # (3,): krA, krB, krf
    scene: Scene  # the remaining numbers (shading constants, view, variant)
    # where the ε-hack moves the origin: the scene specification's "normal", or the seed's Cell 1 "ray" (ε·V')
    hack_offset: str = "normal"


def geometry_of(scene: Scene) -> Geometry:
    return Geometry(
        eye=np.array([0.0, 0.0, scene.e]),
        centres=np.array([[0.0, 0.0, 0.0], scene.Cb]),
        radii=np.array([scene.R, scene.R2]),
        present=(scene.b_on, scene.floor_on),
        light_pos=np.array([pos for pos, _ in scene.lights]),
        light_col=np.array([col for _, col in scene.lights]),
        light_on=scene.lights_on,
        albedo=np.array([scene.matA, scene.matB]),
        kr=np.array([scene.krA, scene.krB, scene.krf]),
        scene=scene,
    )


def pixel_centres(scene: Scene, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """docs/scene.md §1: image-plane (x, y) of every pixel centre, each (height, width)."""
    half = 1.25 * scene.e * scene.R / np.sqrt(scene.e**2 - scene.R**2) * scene.magnify
    size = 2.0 * half / min(width, height)
    cx, cy = scene.center
    xs = cx + (np.arange(width) + 0.5 - width / 2) * size
    ys = cy - (np.arange(height) + 0.5 - height / 2) * size
    return np.broadcast_to(xs, (height, width)), np.broadcast_to(ys[:, None], (height, width))


def _rowdot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", u, v)


def _roots(origin: np.ndarray, direction: np.ndarray, centre: np.ndarray, radius: float):
    """Near and far roots of |O + tV − C|² = r² (NaN where the ray misses)."""
    a = _rowdot(direction, direction)
    oc = origin - centre
    b = _rowdot(oc, direction)
    c = _rowdot(oc, oc) - radius * radius
    disc = b * b - a * c
    hit = disc >= 0
    root = np.sqrt(np.where(hit, disc, 0.0))
    near = np.where(hit, (-b - root) / a, np.nan)
    far = np.where(hit, (-b + root) / a, np.nan)
    return near, far


def _blocked(point: np.ndarray, w: np.ndarray, centre: np.ndarray, radius: float) -> np.ndarray:
    """The Shadow Lemma (docs/scene.md §5), on segments P → P + w."""
    a2 = _rowdot(w, w)
    q = point - centre
    b2 = _rowdot(q, w)
    c2 = _rowdot(q, q) - radius * radius
    return (b2 * b2 - a2 * c2 >= 0) & (b2 < 0) & (a2 + b2 > 0)


def _shade(g: Geometry, surf: np.ndarray, point: np.ndarray, normal: np.ndarray,
           view: np.ndarray, albedo: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """docs/scene.md §4 shading and the per-light 'not blocked' flags of docs/scene.md §7."""
    sc = g.scene
    colour = np.tile(sc.ka * np.asarray(sc.ambient), (len(surf), 1))
    lit_flags = []
    for k in range(2):
        w = g.light_pos[k] - point
        lit = np.full(len(surf), g.light_on[k])
        # a point on A is tested against B, on B against A, on the floor against both
        lit &= ~((surf != 0) & _blocked(point, w, g.centres[0], g.radii[0]))
        if g.present[0]:
            lit &= ~((surf != 1) & _blocked(point, w, g.centres[1], g.radii[1]))
        w_hat = w / np.sqrt(_rowdot(w, w))[:, None]
        mu = _rowdot(normal, w_hat)
        if sc.model == "blinn":
            h = w_hat + view
            cos_s = _rowdot(normal, h) / np.sqrt(_rowdot(h, h))
        else:
            r = 2.0 * mu[:, None] * normal - w_hat
            cos_s = _rowdot(r, view)
        spec = np.maximum(0.0, cos_s) ** sc.shin
        term = g.light_col[k] * (sc.kd * albedo * np.maximum(0.0, mu)[:, None] + sc.ks * spec[:, None])
        colour += np.where(lit[:, None], term, 0.0)
        lit_flags.append(lit)
    return colour, lit_flags


@dataclasses.dataclass
class _Level:
    alive: np.ndarray  # indices (into the chunk) of rays that hit something
    surf: np.ndarray  # 0 A, 1 B, 2 floor
    point: np.ndarray
    normal: np.ndarray
    direction: np.ndarray
    colour: np.ndarray
    code: np.ndarray
    t: np.ndarray
    # the box filter's differentials (docs/scene.md §13), (2, n, 3) each: dP, dN, and the arriving ray's dV
    d_point: np.ndarray | None = None
    d_normal: np.ndarray | None = None
    d_direction: np.ndarray | None = None


def _surface(g: Geometry, alive, surf, origin, direction, t, view, box_side: float | None = None,
             d_ray: tuple[np.ndarray, np.ndarray] | None = None, reflected: bool = False) -> _Level:
    point = origin + t[:, None] * direction
    normal = np.zeros_like(point)
    normal[:, 2] = 1.0
    for s in (0, 1):
        on = surf == s
        normal[on] = (point[on] - g.centres[s]) / g.radii[s]
    chk = np.sin(np.pi * point[:, 0]) * np.sin(np.pi * point[:, 1])
    positive = ~(chk < 0)
    base = np.where(positive, 0.85, 0.15)
    d_point = d_normal = None
    if box_side is not None and d_ray is not None:
        d_point, d_normal = box.hit_differentials(*d_ray, direction, t, normal, surf, g.radii)
        floor = surf == 2
        base[floor] = box.filtered_base(point[floor, 0], point[floor, 1], d_point[:, floor], box_side, base[floor],
                                        reflected)
    alpha = g.scene.alpha
    albedo = np.stack([base * (1 - alpha), base * (1 - alpha), base], axis=1)
    for s in (0, 1):
        albedo[surf == s] = g.albedo[s]
    colour, lit = _shade(g, surf, point, normal, view, albedo)
    code = (surf + 1) | (lit[0] << 2) | (lit[1] << 3) | (((surf == 2) & positive) << 4)
    return _Level(alive, surf, point, normal, direction, colour, code.astype(np.uint8), t,
                  d_point, d_normal, None if d_ray is None else d_ray[1])


def _nearest(t_table: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows with a finite entry, and the first index of each row's minimum."""
    finite = np.isfinite(t_table)
    has = finite.any(axis=1)
    surf = np.argmin(np.where(finite, t_table, np.inf), axis=1)
    return has, surf


def _primary(g: Geometry, x: np.ndarray, y: np.ndarray, box_side: float | None = None) -> _Level:
    n = len(x)
    direction = np.stack([x, y, np.full(n, -g.eye[2])], axis=1)
    origin = np.broadcast_to(g.eye, (n, 3))
    table = np.full((n, 3), np.inf)
    for s in (0, 1):
        if s == 1 and not g.present[0]:
            continue
        near, _ = _roots(origin, direction, g.centres[s], g.radii[s])
        table[:, s] = np.where(near > 0, near, np.inf)
    if g.present[1]:
        table[:, 2] = 1.0
    has, surf = _nearest(table)
    idx = np.flatnonzero(has)
    t = table[idx, surf[idx]]
    to_eye = g.eye - (origin[idx] + t[:, None] * direction[idx])
    view = to_eye / np.sqrt(_rowdot(to_eye, to_eye))[:, None]
    d_ray = box.primary_differentials(len(idx)) if box_side is not None else None
    return _surface(g, idx, surf[idx], origin[idx], direction[idx], t, view, box_side, d_ray)


def _bounce(g: Geometry, prev: _Level, box_side: float | None = None) -> _Level:
    sc = g.scene
    d, nrm = prev.direction, prev.normal
    direction = d - 2.0 * _rowdot(d, nrm)[:, None] * nrm
    if sc.selftest == "hack":
        origin = prev.point + sc.eps * (nrm if g.hack_offset == "normal" else direction)
    else:
        origin = prev.point
    table = np.full((len(d), 3), np.inf)
    for s in (0, 1):
        if s == 1 and not g.present[0]:
            continue
        near, far = _roots(origin, direction, g.centres[s], g.radii[s])
        if sc.selftest == "strict":
            t = np.where((near > 0) & (prev.surf != s), near, np.inf)
        else:
            t = np.where(near > 0, near, np.where(far > 0, far, np.inf))
        table[:, s] = t
    if g.present[1]:
        down = direction[:, 2] < 0
        tf = np.full(len(d), np.inf)
        tf[down] = -origin[down, 2] / direction[down, 2]
        ok = (tf > 0) & np.isfinite(tf)
        if sc.selftest == "strict":
            ok &= prev.surf != 2
        table[:, 2] = np.where(ok, tf, np.inf)
    has, surf = _nearest(table)
    idx = np.flatnonzero(has)
    t = table[idx, surf[idx]]
    view = -direction[idx] / np.sqrt(_rowdot(direction[idx], direction[idx]))[:, None]
    d_ray = None
    if box_side is not None and prev.d_point is not None:
        d_origin, d_direction = box.reflect_differentials(
            prev.d_point[:, idx], prev.d_normal[:, idx], prev.d_direction[:, idx], d[idx], nrm[idx],
            sc.eps if sc.selftest == "hack" and g.hack_offset == "normal" else None)
        d_ray = (d_origin, d_direction)
    return _surface(g, idx, surf[idx], origin[idx], direction[idx], t, view, box_side, d_ray, reflected=True)


def _render_chunk(g: Geometry, x: np.ndarray, y: np.ndarray, box_side: float | None = None):
    """`box_side`: the side of a sample's square for the box filter (docs/scene.md §13), None: point samples."""
    n = len(x)
    levels = [_primary(g, x, y, box_side)]
    for _ in range(g.scene.depth):
        levels.append(_bounce(g, levels[-1], box_side))
    # I(P) = shade(P) + kr(P)·I(Q), from the last level back to the primary
    carried = np.zeros((0, 3))
    carried_at = np.zeros(0, dtype=np.intp)
    for lvl in reversed(levels):
        radiance = lvl.colour.copy()
        radiance[carried_at] += g.kr[lvl.surf[carried_at]][:, None] * carried
        carried, carried_at = radiance, lvl.alive
    out = np.zeros((n, 3))
    out[carried_at] = carried
    pcode = np.zeros(n, dtype=np.uint8)
    pcode[levels[0].alive] = levels[0].code
    rcode = np.zeros(n, dtype=np.uint8)
    tvals = np.zeros((n, 2))
    tvals[levels[0].alive, 0] = levels[0].t
    if len(levels) > 1:
        rcode[levels[0].alive[levels[1].alive]] = levels[1].code
        tvals[levels[0].alive[levels[1].alive], 1] = levels[1].t
    return out, pcode, rcode, tvals


def _samples(scene: Scene, width: int, height: int, k: int, p0: int, p1: int) -> tuple[np.ndarray, np.ndarray]:
    """Image-plane (x, y) of the k×k strata of output pixels p0..p1 (row-major), stratum-row-major.

    The strata of a pixel are the pixels of the k-times finer grid of the same
    window (as the compiled pipeline takes them); for k = 1 these are exactly
    `pixel_centres`' numbers.
    """
    half = 1.25 * scene.e * scene.R / np.sqrt(scene.e**2 - scene.R**2) * scene.magnify
    fine_w, fine_h = width * k, height * k
    size = 2.0 * half / min(fine_w, fine_h)
    j, i = np.divmod(np.arange(p0, p1), width)
    if k > 1:
        stratum_row, stratum_col = np.divmod(np.arange(k * k), k)
        i = (i[:, None] * k + stratum_col).ravel()  # (pixel, stratum), strata row-major
        j = (j[:, None] * k + stratum_row).ravel()
    cx, cy = scene.center
    return cx + (i + 0.5 - fine_w / 2) * size, cy - (j + 0.5 - fine_h / 2) * size


def render_geometry(g: Geometry, width: int, height: int, spp: int = 1,
                    progress: Callable[[int, int], None] | None = None, filter: str | None = None) -> Render:
    """The oracle on a raw `Geometry` (used directly for docs/scene.md §10's mirrored scene).

    Pixels go through the caster in flat chunks of about CHUNK_SAMPLES samples,
    so its temporaries stay bounded whatever the width.  With spp = k² > 1 the
    radiance is the mean of the pixel's k×k strata, its codes and t those of
    the stratum at (or right of) the pixel centre, as in the compiled pipeline.
    `progress(done, total)` is called after each chunk, in pixels.  `filter="box"`: docs/scene.md §13.
    """
    width, height = check_size(width, height)
    k = check_spp(spp)
    check_filter(filter)
    box_side = None
    if filter == "box":  # a sample's square: the pixel of the k-times finer grid (§1)
        sc = g.scene
        half = 1.25 * sc.e * sc.R / np.sqrt(sc.e**2 - sc.R**2) * sc.magnify
        box_side = 2.0 * half / min(width * k, height * k)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: must be a function progress(done, total), or None; got {type(progress).__name__}")
    check_render_memory(width, height, k * k, pipeline="numeric")
    start = time.perf_counter()
    total = width * height
    radiance = np.empty((total, 3))
    pcode = np.empty(total, dtype=np.uint8)
    rcode = np.empty(total, dtype=np.uint8)
    tvals = np.empty((total, 2))
    step = max(1, CHUNK_SAMPLES // (k * k))
    centre = (k // 2) * k + k // 2  # index of the centre stratum within a pixel's k×k
    for p0 in range(0, total, step):
        p1 = min(p0 + step, total)
        rad, pc, rc, tv = _render_chunk(g, *_samples(g.scene, width, height, k, p0, p1), box_side)
        if k == 1:
            radiance[p0:p1], pcode[p0:p1], rcode[p0:p1], tvals[p0:p1] = rad, pc, rc, tv
        else:
            radiance[p0:p1] = rad.reshape(p1 - p0, k * k, 3).mean(axis=1)
            pcode[p0:p1] = pc[centre :: k * k]
            rcode[p0:p1] = rc[centre :: k * k]
            tvals[p0:p1] = tv[centre :: k * k]
        if progress is not None:
            progress(p1, total)
    return Render(radiance.reshape(height, width, 3), pcode.reshape(height, width), rcode.reshape(height, width),
                  tvals.reshape(height, width, 2), "numeric", time.perf_counter() - start, spp=k * k,
                  filter=filter)


def render_numeric(scene: Scene, width: int = 256, height: int = 256, *, spp: int = 1,
                   progress: Callable[[int, int], None] | None = None, filter: str | None = None) -> Render:
    """Render `scene` with the numpy oracle (spp = k² strata per pixel, `filter` as `render`)."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene: must be a symcompile.Scene, got {type(scene).__name__}")
    out = render_geometry(geometry_of(scene), width, height, spp, progress, filter)
    return out.with_origin(scene, out.spp, out.filter)
