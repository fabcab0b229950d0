"""SPEC's numeric caster as one fused Dr.Jit wavefront (drjit.llvm, Float64).

Every branch is a `dr.select` over all pixels; the whole image is one traced
kernel that Dr.Jit JIT-compiles with LLVM and runs on all cores.  Written with
the traps of PEERS.md in mind: constants are wrapped as Float64 (Python floats
in `dr.select` would make float32), `dr.maximum` on Float64 is replaced by a
select, and timings end after `dr.sync_thread()` and the copy into numpy
arrays — the same deliverable as every other row.
"""

from __future__ import annotations

import time

import drjit as dr
import numpy as np
from drjit.llvm import Bool, Float64, UInt32

from benchmarks.ports.scene_arrays import flatten
from symcompile.result import Render


def F(v: float) -> Float64:
    return Float64(float(v))


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _pos0(x):
    return dr.select(x > 0, x, F(0.0))


def _roots(o, v, c, r):
    q = [o[k] - F(c[k]) for k in range(3)]
    a, b, cc = _dot(v, v), _dot(q, v), _dot(q, q) - F(r * r)
    disc = b * b - a * cc
    hit = disc >= 0
    s = dr.sqrt(dr.select(hit, disc, F(0.0)))
    return hit, (-b - s) / a, (-b + s) / a


def _blocked(p, w, c, r):
    a2 = _dot(w, w)
    q = [p[k] - F(c[k]) for k in range(3)]
    b2, c2 = _dot(q, w), _dot(q, q) - F(r * r)
    return (b2 * b2 - a2 * c2 >= 0) & (b2 < 0) & (a2 + b2 > 0)


def _surface(f, alive, surf, o, v, t, view):
    """Shade the selected surface (surf 0 A, 1 B, 2 floor); returns colour, code, point, normal."""
    p = [o[k] + t * v[k] for k in range(3)]
    on = [alive & (surf == s) for s in range(3)]
    n = []
    for k in range(3):
        nk = F(1.0 if k == 2 else 0.0)
        for s in (0, 1):
            nk = dr.select(on[s], (p[k] - F(f["centres"][s][k])) / F(f["radii"][s]), nk)
        n.append(nk)
    positive = ~(dr.sin(F(np.pi) * p[0]) * dr.sin(F(np.pi) * p[1]) < 0)
    base = dr.select(positive, F(0.85), F(0.15))
    a = f["alpha"]
    albedo = [base * F(1 - a), base * F(1 - a), base]
    for s in (0, 1):
        albedo = [dr.select(on[s], F(f["albedo"][s][k]), albedo[k]) for k in range(3)]
    colour = [F(f["ambient"][k]) + F(0.0) * t for k in range(3)]
    code = dr.select(alive, UInt32(surf) + 1, UInt32(0))
    for li in range(2):
        if not f["lon"][li]:
            continue
        w = [F(f["lpos"][li][k]) - p[k] for k in range(3)]
        lit = Bool(alive)
        lit &= ~(~on[0] & _blocked(p, w, f["centres"][0], f["radii"][0]))
        if f["b_on"]:
            lit &= ~(~on[1] & _blocked(p, w, f["centres"][1], f["radii"][1]))
        inv = 1.0 / dr.sqrt(_dot(w, w))
        wh = [w[k] * inv for k in range(3)]
        mu = _dot(n, wh)
        if f["phong"]:
            rr = [F(2.0) * mu * n[k] - wh[k] for k in range(3)]
            cs = _dot(rr, view)
        else:
            h = [wh[k] + view[k] for k in range(3)]
            cs = _dot(n, h) / dr.sqrt(_dot(h, h))
        spec = dr.power(_pos0(cs), F(f["shin"]))
        diff = _pos0(mu)
        for k in range(3):
            colour[k] += dr.select(lit, F(f["lcol"][li][k]) * (F(f["kd"]) * albedo[k] * diff + F(f["ks"]) * spec),
                                   F(0.0))
        code |= dr.select(lit, UInt32(1 << (2 + li)), UInt32(0))
    code |= dr.select(on[2] & positive, UInt32(16), UInt32(0))
    return colour, code, p, n


def _nearest(cands):
    """cands: (ok, t) for A, B, floor in index order; first minimum wins."""
    best, surf = F(np.inf), UInt32(3)
    alive = Bool(False)
    for s, (ok, t) in enumerate(cands):
        better = ok & (t < best)
        best = dr.select(better, t, best)
        surf = dr.select(better, UInt32(s), surf)
        alive |= ok
    return alive, surf, best


def render_drjit(scene, width: int, height: int, numpy_outputs_timed: bool = True, with_t: bool = False) -> Render:
    """The render; its `seconds` end after the numpy outputs exist, or at `dr.sync_thread()`.

    Like `render()`, the rays' t and t' are only produced when asked for.
    """
    f = flatten(scene)
    start = time.perf_counter()
    size = 2.0 * f["half"] / min(width, height)
    idx = dr.arange(UInt32, width * height)
    i, j = Float64(idx % width), Float64(idx // width)
    x = F(f["cx"]) + (i + F(0.5 - width / 2)) * F(size)
    y = F(f["cy"]) - (j + F(0.5 - height / 2)) * F(size)
    e = f["e"]
    o = [F(0.0) * x, F(0.0) * x, F(e) + F(0.0) * x]
    v = [x, y, F(-e) + F(0.0) * x]
    cands = []
    for s in (0, 1):
        hit, near, _ = _roots(o, v, f["centres"][s], f["radii"][s])
        cands.append((hit & (near > 0) & Bool(s == 0 or bool(f["b_on"])), near))
    cands.append((Bool(bool(f["floor_on"])) | (x != x), F(1.0)))
    alive, surf, t = _nearest(cands)
    p_to_eye = [o[k] + t * v[k] for k in range(3)]
    to_eye = [-p_to_eye[0], -p_to_eye[1], F(e) - p_to_eye[2]]
    inv = 1.0 / dr.sqrt(_dot(to_eye, to_eye))
    colour, pcode, p, n = _surface(f, alive, surf, o, v, t, [c * inv for c in to_eye])
    levels = [(alive, surf, colour)]
    rcode, t_refl, t_prim = dr.zeros(UInt32, width * height), F(0.0) * x, dr.select(alive, t, F(0.0))
    for level in range(f["depth"]):
        prev_alive, prev_surf = alive, surf
        dn = _dot(v, n)
        v = [v[k] - F(2.0) * dn * n[k] for k in range(3)]
        o = [p[k] + F(f["eps"]) * n[k] for k in range(3)] if f["selftest"] == 1 else p
        cands = []
        for s in (0, 1):
            hit, near, far = _roots(o, v, f["centres"][s], f["radii"][s])
            ok = prev_alive & hit & Bool(s == 0 or bool(f["b_on"]))
            if f["selftest"] == 0:
                cands.append((ok & (near > 0) & (prev_surf != s), near))
            else:
                cands.append((ok & ((near > 0) | (far > 0)), dr.select(near > 0, near, far)))
        tf = -o[2] / v[2]
        okf = prev_alive & (v[2] < 0) & (tf > 0) & Bool(bool(f["floor_on"]))
        if f["selftest"] == 0:
            okf &= prev_surf != 2
        cands.append((okf, tf))
        alive, surf, t = _nearest(cands)
        inv = 1.0 / dr.sqrt(_dot(v, v))
        colour, code, p, n = _surface(f, alive, surf, o, v, t, [-c * inv for c in v])
        levels.append((alive, surf, colour))
        if level == 0:
            rcode, t_refl = code, dr.select(alive, t, F(0.0))
    radiance = [F(0.0) * x for _ in range(3)]
    for alive_k, surf_k, colour_k in reversed(levels):
        kr = dr.select(surf_k == 0, F(f["kr"][0]), dr.select(surf_k == 1, F(f["kr"][1]), F(f["kr"][2])))
        radiance = [dr.select(alive_k, colour_k[c] + kr * radiance[c], F(0.0)) for c in range(3)]
    dr.eval(*radiance, pcode, rcode, *((t_prim, t_refl) if with_t else ()))
    dr.sync_thread()
    synced = time.perf_counter() - start
    # the same deliverable as every other row: numpy arrays.  `.numpy()` is a zero-copy view
    # (np.array(x) would copy element by element); the stacks interleave channels as render() does
    rad = np.stack([c.numpy() for c in radiance], axis=-1).reshape(height, width, 3)
    tv = np.stack([t_prim.numpy(), t_refl.numpy()], axis=-1).reshape(height, width, 2) if with_t else None
    pc = pcode.numpy().astype(np.uint8).reshape(height, width)
    rc = rcode.numpy().astype(np.uint8).reshape(height, width)
    return Render(rad, pc, rc, tv, "drjit", time.perf_counter() - start if numpy_outputs_timed else synced)
