"""the scene specification's scene as one array program for automatic differentiation: Dr.Jit (drjit.llvm.ad) and JAX.

The gradient peers differentiate this by tracing: every scene number is a variable of the trace
(`params`), so forward mode gives d image / dθ and reverse mode d loss / dθ.  One program, written
once against a small backend (`ops`: select, sqrt, sin, power, constants), so that both tools run
exactly the same arithmetic; it follows docs/scene.md §1–§7 as the numpy oracle does (regularized: every
chamber selected, square roots of max(·, 0)), for blinn/phong, strict/hack and depth 0–2.

Written with the traps of PEERS.md in mind: every constant is a Float64 for Dr.Jit (a Python float in
`dr.select` makes float32), `dr.maximum` is never used on Float64 (a select does its job), and a
highlight's power takes a base that is 1 where the highlight is cut off, so that neither its value nor
its derivative with respect to the shininess is NaN in the branch the select drops; square roots
and divisions that a select guards take a harmless argument where it drops them (the "double select"
that reverse mode needs: a dropped branch's gradient is 0, and 0 · ∞ would be NaN).
"""

from __future__ import annotations

import math
from typing import Any

from symcompile.scene import Scene


class DrJitOps:
    def __init__(self):
        import drjit as dr
        from drjit.llvm.ad import Bool, Float64, UInt32

        self.dr, self.Float64, self.UInt32, self.Bool = dr, Float64, UInt32, Bool

    def c(self, v: float):
        return self.Float64(float(v))

    def select(self, m, a, b):
        return self.dr.select(m, a, b)

    def sqrt(self, x):
        return self.dr.sqrt(x)

    def sin(self, x):
        return self.dr.sin(x)

    def power(self, x, y):
        return self.dr.power(x, y)

    def grid(self, width: int, height: int):
        idx = self.dr.arange(self.UInt32, width * height)
        row = idx // width
        return self.Float64(idx - row * width), self.Float64(row)

    def true(self, like):
        return self.dr.full(self.Bool, True, self.dr.width(like))


class JaxOps:
    def __init__(self):
        import jax

        jax.config.update("jax_enable_x64", True)
        import jax.numpy as jnp

        self.jnp = jnp

    def c(self, v: float):
        return self.jnp.float64(v)

    def select(self, m, a, b):
        return self.jnp.where(m, a, b)

    def sqrt(self, x):
        return self.jnp.sqrt(x)

    def sin(self, x):
        return self.jnp.sin(x)

    def power(self, x, y):
        return self.jnp.power(x, y)

    def grid(self, width: int, height: int):
        jnp = self.jnp
        row, col = jnp.divmod(jnp.arange(width * height), width)
        return col.astype(jnp.float64), row.astype(jnp.float64)

    def true(self, like):
        return self.jnp.ones(like.shape, dtype=bool)


def scene_values(scene: Scene) -> dict[str, float]:
    """The differentiable numbers of a scene, by `Scene.parameter_names()`."""
    values = scene.kernel_values()
    return {name: values[name] for name in Scene.parameter_names()}


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def trace(ops: Any, p: dict[str, Any], scene: Scene, width: int, height: int) -> tuple:
    """The radiance (r, g, b), each a flat array of width·height pixels, of the scene (docs/scene.md) with numbers `p`.

    `scene` supplies only what is not differentiable: the flags, model, selftest and depth.
    """
    c = ops.c
    zero, one = c(0.0), c(1.0)
    col, row = ops.grid(width, height)
    half = c(1.25) * p["e"] * p["R"] / ops.sqrt(p["e"] * p["e"] - p["R"] * p["R"]) * p["magnify"]
    s = c(2.0) * half / c(min(width, height))
    x = p["cx"] + (col + c(0.5 - width / 2)) * s
    y = p["cy"] - (row + c(0.5 - height / 2)) * s
    centres = [(zero, zero, zero), (p["Cb_x"], p["Cb_y"], p["Cb_z"])]
    radii = [p["R"], p["R2"]]
    lights = [((p[f"L{k}_x"], p[f"L{k}_y"], p[f"L{k}_z"]), (p[f"L{k}_r"], p[f"L{k}_g"], p[f"L{k}_b"]))
              for k in range(2)]
    strict = scene.selftest == "strict"

    def roots(o, v, k):
        oc = [o[i] - centres[k][i] for i in range(3)]
        a, b = _dot(v, v), _dot(oc, v)
        disc = b * b - a * (_dot(oc, oc) - radii[k] * radii[k])
        meets = disc >= 0
        # sqrt(max(disc, 0)) as two selects: the root of a miss is 0, and its derivative is not 0/0
        root = ops.select(meets, ops.sqrt(ops.select(meets, disc, one)), zero)
        return meets, (-b - root) / a, (-b + root) / a

    def nearest(cands):
        best, surf, alive = None, None, None
        for k, ok, t in cands:  # A, B, floor: the first minimum wins (the scene specification's tie order)
            if best is None:
                best, surf, alive = ops.select(ok, t, c(math.inf)), ops.select(ok, c(k), c(3.0)), ok
                continue
            better = ok & (t < best)
            best, surf, alive = ops.select(better, t, best), ops.select(better, c(k), surf), alive | ok
        return alive, surf, best

    def shade(alive, surf, o, v, t, view):
        pt = [o[i] + t * v[i] for i in range(3)]
        on = [alive & (surf == c(k)) for k in range(3)]
        normal = []
        for i in range(3):
            n = c(1.0 if i == 2 else 0.0)
            n = ops.select(on[1], (pt[i] - centres[1][i]) / radii[1], n)
            normal.append(ops.select(on[0], (pt[i] - centres[0][i]) / radii[0], n))
        chk = ops.sin(c(math.pi) * pt[0]) * ops.sin(c(math.pi) * pt[1])
        base = ops.select(~(chk < 0), c(0.85), c(0.15))
        albedo = [base * (one - p["alpha"]), base * (one - p["alpha"]), base]
        for k, name in ((1, "matB"), (0, "matA")):
            albedo = [ops.select(on[k], p[f"{name}_{ch}"], albedo[i]) for i, ch in enumerate("rgb")]
        colour = [p["ka"] * p[f"ambient_{ch}"] + zero * t for ch in "rgb"]
        test_a = on[1] | on[2]
        test_b = on[0] | on[2]
        for k, (pos, rgb) in enumerate(lights):
            if not scene.lights_on[k]:
                continue
            w = [pos[i] - pt[i] for i in range(3)]
            a2 = _dot(w, w)
            lit = alive
            for s_, test in ((0, test_a), (1, test_b)):
                if s_ == 1 and not scene.b_on:
                    continue
                q = [pt[i] - centres[s_][i] for i in range(3)]
                b2, c2 = _dot(q, w), _dot(q, q) - radii[s_] * radii[s_]
                blocked = (b2 * b2 - a2 * c2 >= 0) & (b2 < 0) & (a2 + b2 > 0)
                lit = lit & ~(test & blocked)
            inv = one / ops.sqrt(a2)
            wh = [w[i] * inv for i in range(3)]
            mu = _dot(normal, wh)
            if scene.model == "blinn":
                h = [wh[i] + view[i] for i in range(3)]
                cos = _dot(normal, h) / ops.sqrt(_dot(h, h))
            else:
                cos = _dot([c(2.0) * mu * normal[i] - wh[i] for i in range(3)], view)
            up = cos > 0
            spec = ops.select(up, ops.power(ops.select(up, cos, one), p["shin"]), zero)
            diffuse = ops.select(mu > 0, mu, zero)
            for i in range(3):
                term = rgb[i] * (p["kd"] * albedo[i] * diffuse + p["ks"] * spec)
                colour[i] = ops.select(lit, colour[i] + term, colour[i])
        return colour, pt, normal

    eye = (zero, zero, p["e"])
    v = [x, y, -p["e"] + zero * x]
    cands = []
    for k in (0, 1):
        if k == 1 and not scene.b_on:
            continue
        meets, near, _ = roots(eye, v, k)
        cands.append((k, meets & (near > 0), near))
    if scene.floor_on:
        cands.append((2, ops.true(x), one + zero * x))
    alive, surf, t = nearest(cands)
    inv_d = one / ops.sqrt(_dot(v, v))
    colour, pt, normal = shade(alive, surf, eye, v, ops.select(alive, t, zero), [-v[i] * inv_d for i in range(3)])
    levels = [(alive, surf, colour)]
    for _ in range(scene.depth):
        dn = c(2.0) * _dot(v, normal)
        v = [v[i] - dn * normal[i] for i in range(3)]
        o = pt if scene.selftest != "hack" else [pt[i] + p["eps"] * normal[i] for i in range(3)]
        cands = []
        for k in (0, 1):
            if k == 1 and not scene.b_on:
                continue
            meets, near, far = roots(o, v, k)
            if strict:
                cands.append((k, alive & meets & (near > 0) & (surf != c(k)), near))
            else:
                cands.append((k, alive & meets & ((near > 0) | (far > 0)), ops.select(near > 0, near, far)))
        if scene.floor_on:
            down = v[2] < 0
            tf = -o[2] / ops.select(down, v[2], -one)
            okf = alive & down & (tf > 0)
            if strict:
                okf = okf & (surf != c(2.0))
            cands.append((2, okf, tf))
        alive, surf, t = nearest(cands)
        inv_v = one / ops.sqrt(_dot(v, v))
        colour, pt, normal = shade(alive, surf, o, v, ops.select(alive, t, zero), [-v[i] * inv_v for i in range(3)])
        levels.append((alive, surf, colour))
    radiance = [zero * x, zero * x, zero * x]
    kr = [p["krA"], p["krB"], p["krf"]]
    for alive_k, surf_k, colour_k in reversed(levels):
        kr_k = ops.select(surf_k == c(0.0), kr[0], ops.select(surf_k == c(1.0), kr[1], kr[2]))
        radiance = [ops.select(alive_k, colour_k[i] + kr_k * radiance[i], zero) for i in range(3)]
    return tuple(radiance)
