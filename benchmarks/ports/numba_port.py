"""SPEC's numeric caster as scalar numba code: one pixel per call, `prange` over rows.

Written the way a performance-minded numba user would: plain float locals,
no allocation in the pixel loop, the bounces as a loop (radiance = Σ of each
level's shading times the product of the reflectivities before it) so that
everything inlines into the row loop, `parallel=True`, and no `fastmath`
(which would assume away the NaNs and infinities the ledger relies on).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from benchmarks.ports.scene_arrays import flatten
from symcompile.result import Render

INF = math.inf


@numba.njit(inline="always")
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


@numba.njit(inline="always")
def _blocked(px, py, pz, wx, wy, wz, cx, cy, cz, r):
    a2 = wx * wx + wy * wy + wz * wz
    qx, qy, qz = px - cx, py - cy, pz - cz
    b2 = qx * wx + qy * wy + qz * wz
    c2 = qx * qx + qy * qy + qz * qz - r * r
    return b2 * b2 - a2 * c2 >= 0 and b2 < 0 and a2 + b2 > 0


@numba.njit(inline="always")
def _pixel(x, y, e, centres, radii, b_on, floor_on, lpos, lcol, lon, ambient, albedo, kr, kd, ks, shin, alpha,
           phong, selftest, eps, depth):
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
            r = radii[surf]
            nx, ny, nz = (px - centres[surf, 0]) / r, (py - centres[surf, 1]) / r, (pz - centres[surf, 2]) / r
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
            if phong:
                rx, ry, rz = 2 * mu * nx - wx, 2 * mu * ny - wy, 2 * mu * nz - wz
                cs = rx * wvx + ry * wvy + rz * wvz
            else:
                hx, hy, hz = wx + wvx, wy + wvy, wz + wvz
                cs = (nx * hx + ny * hy + nz * hz) / math.sqrt(hx * hx + hy * hy + hz * hz)
            spec = max(0.0, cs) ** shin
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


@numba.njit(parallel=True)
def _render(width, height, e, centres, radii, b_on, floor_on, lpos, lcol, lon, ambient, albedo, kr, kd, ks,
            shin, alpha, phong, selftest, eps, depth, half, cx, cy, radiance, pcode, rcode, tvals):
    size = 2.0 * half / min(width, height)
    for j in numba.prange(height):
        y = cy - (j + 0.5 - height / 2) * size
        for i in range(width):
            x = cx + (i + 0.5 - width / 2) * size
            r, g, b, pc, rc, t0, t1 = _pixel(x, y, e, centres, radii, b_on, floor_on, lpos, lcol, lon, ambient,
                                             albedo, kr, kd, ks, shin, alpha, phong, selftest, eps, depth)
            radiance[j, i, 0], radiance[j, i, 1], radiance[j, i, 2] = r, g, b
            pcode[j, i], rcode[j, i] = pc, rc
            if tvals.shape[0]:
                tvals[j, i, 0], tvals[j, i, 1] = t0, t1


def render_numba(scene, width: int, height: int, with_t: bool = False) -> Render:
    import time

    f = flatten(scene)
    radiance = np.empty((height, width, 3))
    pcode = np.empty((height, width), dtype=np.uint8)
    rcode = np.empty((height, width), dtype=np.uint8)
    tvals = np.empty((height, width, 2) if with_t else (0, 0, 2))
    start = time.perf_counter()
    _render(width, height, f["e"], f["centres"], f["radii"], f["b_on"], f["floor_on"], f["lpos"], f["lcol"],
            f["lon"], f["ambient"], f["albedo"], f["kr"], f["kd"], f["ks"], f["shin"], f["alpha"], f["phong"],
            f["selftest"], f["eps"], f["depth"], f["half"], f["cx"], f["cy"], radiance, pcode, rcode, tvals)
    return Render(radiance, pcode, rcode, tvals if with_t else None, "numba", time.perf_counter() - start)
