"""the scene specification's numeric caster as scalar numba code: one pixel per call, `prange` over rows.

Written the way a performance-minded numba user would: plain float locals,
no allocation in the pixel loop, the bounces as a loop (radiance = Σ of each
level's shading times the product of the reflectivities before it) so that
everything inlines into the row loop, `parallel=True` with small dynamic
chunks of rows (`numba.parallel_chunksize`: the rows differ in cost),
`error_model="numpy"` (IEEE division, no zero-division checks; no division
here can be by zero where its result is used), no `pow()` for an integral
shininess (binary powering; Blinn's highlight as ((N·h)²/(h·h))^(shin/2),
no square root), normals by multiplying with 1/r, the output arrays reused from
the last frame of the same size, and no `fastmath` (which would assume away
the NaNs and infinities the ledger relies on).
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from benchmarks.ports.scene_arrays import flatten
from symcompile.result import Render

INF = math.inf


ROW_CHUNK = 4  # rows a thread claims at a time


@numba.njit(inline="always", error_model="numpy")
def _ipow(x, n):
    """x**n for a whole n >= 1 by binary powering (a few multiplies instead of pow())."""
    result, base = 1.0, x
    while n:
        if n & 1:
            result *= base
        base *= base
        n >>= 1
    return result


@numba.njit(inline="always", error_model="numpy")
def _sphere(ox, oy, oz, vx, vy, vz, cx, cy, cz, r):
    qx, qy, qz = ox - cx, oy - cy, oz - cz
    a = vx * vx + vy * vy + vz * vz
    b = qx * vx + qy * vy + qz * vz
    c = qx * qx + qy * qy + qz * qz - r * r
    disc = b * b - a * c
    if disc < 0:
        return math.nan, math.nan
    s = math.sqrt(disc)
    return (-b - s) / a, (-b + s) / a


@numba.njit(inline="always", error_model="numpy")
def _blocked(px, py, pz, wx, wy, wz, cx, cy, cz, r):
    a2 = wx * wx + wy * wy + wz * wz
    qx, qy, qz = px - cx, py - cy, pz - cz
    b2 = qx * wx + qy * wy + qz * wz
    c2 = qx * qx + qy * qy + qz * qz - r * r
    return b2 * b2 - a2 * c2 >= 0 and b2 < 0 and a2 + b2 > 0


@numba.njit(inline="always", error_model="numpy")
def _pixel(x, y, e, centres, radii, inv_radii, b_on, floor_on, lpos, lcol, lon, ambient, albedo, kr, kd, ks, shin,
           shin_int, half_int, alpha, phong, selftest, eps, depth):
    """One pixel, bounce by bounce in a loop: (r, g, b, code, first reflected code, t, t')."""
    ox, oy, oz, vx, vy, vz = 0.0, 0.0, e, x, y, -e
    spawner = -1
    weight, rr, rg, rb = 1.0, 0.0, 0.0, 0.0
    pcode, rcode, t_prim, t_refl = 0, 0, 0.0, 0.0
    nspheres = 2 if b_on else 1
    for level in range(depth + 1):
        best, surf = INF, -1
        for k in range(nspheres):
            if spawner >= 0 and selftest == 0 and k == spawner:
                continue
            near, far = _sphere(ox, oy, oz, vx, vy, vz, centres[k, 0], centres[k, 1], centres[k, 2], radii[k])
            t = INF
            if near > 0:
                t = near
            elif spawner >= 0 and selftest != 0 and far > 0:
                t = far
            if t < best:
                best, surf = t, k
        if floor_on and not (spawner == 2 and selftest == 0):
            t = INF
            if spawner < 0:
                t = 1.0
            elif vz < 0:
                tf = -oz / vz
                if tf > 0:
                    t = tf
            if t < best:
                best, surf = t, 2
        if surf < 0:
            break
        px, py, pz = ox + best * vx, oy + best * vy, oz + best * vz
        positive = False
        if surf == 2:
            nx, ny, nz = 0.0, 0.0, 1.0
            positive = not (math.sin(math.pi * px) * math.sin(math.pi * py) < 0)
            base = 0.85 if positive else 0.15
            ar, ag, ab = base * (1 - alpha), base * (1 - alpha), base
        else:
            ir = inv_radii[surf]
            nx, ny, nz = (px - centres[surf, 0]) * ir, (py - centres[surf, 1]) * ir, (pz - centres[surf, 2]) * ir
            ar, ag, ab = albedo[surf, 0], albedo[surf, 1], albedo[surf, 2]
        if spawner < 0:
            tx, ty, tz = -px, -py, e - pz
        else:
            tx, ty, tz = -vx, -vy, -vz
        tn = math.sqrt(tx * tx + ty * ty + tz * tz)
        wvx, wvy, wvz = tx / tn, ty / tn, tz / tn
        cr, cg, cb = ambient[0], ambient[1], ambient[2]
        code = surf + 1
        for li in range(2):
            if not lon[li]:
                continue
            lit = True
            for k in range(nspheres):
                if k != surf and _blocked(px, py, pz, lpos[li, 0] - px, lpos[li, 1] - py, lpos[li, 2] - pz,
                                          centres[k, 0], centres[k, 1], centres[k, 2], radii[k]):
                    lit = False
            if not lit:
                continue
            code |= 1 << (2 + li)
            wx, wy, wz = lpos[li, 0] - px, lpos[li, 1] - py, lpos[li, 2] - pz
            wn = math.sqrt(wx * wx + wy * wy + wz * wz)
            wx, wy, wz = wx / wn, wy / wn, wz / wn
            mu = nx * wx + ny * wy + nz * wz
            spec = 0.0
            if phong:
                rx, ry, rz = 2 * mu * nx - wx, 2 * mu * ny - wy, 2 * mu * nz - wz
                cs = rx * wvx + ry * wvy + rz * wvz
                if cs > 0:
                    spec = _ipow(cs, shin_int) if shin_int > 0 else cs ** shin
            else:
                hx, hy, hz = wx + wvx, wy + wvy, wz + wvz
                hn = nx * hx + ny * hy + nz * hz
                if hn > 0:
                    if half_int > 0:  # max(0, N·ĥ)^shin = ((N·h)²/(h·h))^(shin/2)
                        spec = _ipow(hn * hn / (hx * hx + hy * hy + hz * hz), half_int)
                    else:
                        spec = (hn / math.sqrt(hx * hx + hy * hy + hz * hz)) ** shin
            diff = max(0.0, mu)
            cr += lcol[li, 0] * (kd * ar * diff + ks * spec)
            cg += lcol[li, 1] * (kd * ag * diff + ks * spec)
            cb += lcol[li, 2] * (kd * ab * diff + ks * spec)
        if positive:
            code |= 16
        rr, rg, rb = rr + weight * cr, rg + weight * cg, rb + weight * cb
        if level == 0:
            pcode, t_prim = code, best
        elif level == 1:
            rcode, t_refl = code, best
        weight *= kr[surf]
        dn = vx * nx + vy * ny + vz * nz
        vx, vy, vz = vx - 2 * dn * nx, vy - 2 * dn * ny, vz - 2 * dn * nz
        ox, oy, oz = px, py, pz
        if selftest == 1:
            ox, oy, oz = px + eps * nx, py + eps * ny, pz + eps * nz
        spawner = surf
    return rr, rg, rb, pcode, rcode, t_prim, t_refl


@numba.njit(parallel=True, error_model="numpy")
def _render(width, height, e, centres, radii, inv_radii, b_on, floor_on, lpos, lcol, lon, ambient, albedo, kr, kd,
            ks, shin, shin_int, half_int, alpha, phong, selftest, eps, depth, half, cx, cy, radiance, pcode, rcode,
            tvals):
    size = 2.0 * half / min(width, height)
    for j in numba.prange(height):
        y = cy - (j + 0.5 - height / 2) * size
        for i in range(width):
            x = cx + (i + 0.5 - width / 2) * size
            r, g, b, pc, rc, t0, t1 = _pixel(x, y, e, centres, radii, inv_radii, b_on, floor_on, lpos, lcol, lon,
                                             ambient, albedo, kr, kd, ks, shin, shin_int, half_int, alpha, phong,
                                             selftest, eps, depth)
            radiance[j, i, 0], radiance[j, i, 1], radiance[j, i, 2] = r, g, b
            pcode[j, i], rcode[j, i] = pc, rc
            if tvals.shape[0]:
                tvals[j, i, 0], tvals[j, i, 1] = t0, t1


def _whole(v: float) -> int:
    """v as a whole exponent for binary powering, or 0 where pow() is needed."""
    return int(v) if v == int(v) and 1 <= v <= 1024 else 0


_reused: dict[tuple[int, int, bool], tuple[np.ndarray, ...]] = {}


def render_numba(scene, width: int, height: int, with_t: bool = False, reuse: bool = False) -> Render:
    """The render; with `reuse`, into the arrays of the last frame of this size (then overwritten)."""
    f = flatten(scene)
    key = (width, height, with_t)
    if reuse and key in _reused:
        radiance, pcode, rcode, tvals = _reused[key]
    else:
        radiance = np.empty((height, width, 3))
        pcode = np.empty((height, width), dtype=np.uint8)
        rcode = np.empty((height, width), dtype=np.uint8)
        tvals = np.empty((height, width, 2) if with_t else (0, 0, 2))
        if reuse:
            _reused[key] = radiance, pcode, rcode, tvals
    shin = float(f["shin"])
    half_int = _whole(shin / 2) if not f["phong"] else 0
    start = time.perf_counter()
    with numba.parallel_chunksize(ROW_CHUNK):
        _render(width, height, f["e"], f["centres"], f["radii"], 1.0 / f["radii"], f["b_on"], f["floor_on"],
                f["lpos"], f["lcol"], f["lon"], f["ambient"], f["albedo"], f["kr"], f["kd"], f["ks"], shin,
                _whole(shin), half_int, f["alpha"], f["phong"], f["selftest"], f["eps"], f["depth"], f["half"],
                f["cx"], f["cy"], radiance, pcode, rcode, tvals)
    return Render(radiance, pcode, rcode, tvals if with_t else None, "numba", time.perf_counter() - start)
