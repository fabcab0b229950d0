"""The chapter's per-pixel loop (Cell 1 style): the "numeric loop" baseline.

Plain Python scalars, one pixel at a time, every branch a runtime `if`.  It is
kept as the timing baseline the chapter starts from, and it must agree with
the vectorised oracle.  Its arithmetic is generic: with `mpmath` numbers it
evaluates the scene specification at 40 digits, the reference docs/scene.md §9 measures float64 against.
"""

from __future__ import annotations

import math
import time
from types import SimpleNamespace

import numpy as np

from symcompile.result import Render, check_size
from symcompile.scene import Scene

FLOAT = SimpleNamespace(num=float, sqrt=math.sqrt, sin=math.sin, pi=math.pi)


def mp_arithmetic(digits: int = 40) -> SimpleNamespace:
    """mpmath at `digits` significant digits, in a context of its own: `mpmath.mp`'s precision is global, and
    other code (sympy's evalf, its tests) assumes its default."""
    import mpmath

    ctx = mpmath.MPContext()
    ctx.dps = digits
    return SimpleNamespace(num=ctx.mpf, sqrt=ctx.sqrt, sin=ctx.sin, pi=ctx.pi)


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _sub(u, v):
    return [u[0] - v[0], u[1] - v[1], u[2] - v[2]]


def _axpy(k, u, v):  # k·u + v
    return [k * u[0] + v[0], k * u[1] + v[1], k * u[2] + v[2]]


class _Caster:
    def __init__(self, scene: Scene, ar: SimpleNamespace):
        n = ar.num
        self.s, self.ar = scene, ar
        self.eye = [n(0), n(0), n(scene.e)]
        self.spheres = [([n(0), n(0), n(0)], n(scene.R), [n(c) for c in scene.matA], n(scene.krA))]
        if scene.b_on:
            self.spheres.append(([n(c) for c in scene.Cb], n(scene.R2),
                                 [n(c) for c in scene.matB], n(scene.krB)))
        self.lights = [([n(c) for c in pos], [n(c) for c in col]) if on else None
                       for (pos, col), on in zip(scene.lights, scene.lights_on)]

    def roots(self, origin, direction, k):
        centre, r = self.spheres[k][0], self.spheres[k][1]
        oc = _sub(origin, centre)
        a, b, c = _dot(direction, direction), _dot(oc, direction), _dot(oc, oc) - r * r
        disc = b * b - a * c
        if disc < 0:
            return None
        root = self.ar.sqrt(disc)
        return (-b - root) / a, (-b + root) / a

    def nearest(self, origin, direction, spawner):
        """Nearest (t, surface) along the ray, or None; spawner None for the primary."""
        best = None
        st = self.s.selftest
        for k in range(len(self.spheres)):
            if spawner is not None and st == "strict" and k == spawner:
                continue
            roots = self.roots(origin, direction, k)
            if roots is None:
                continue
            near, far = roots
            t = near if near > 0 else (far if spawner is not None and st != "strict" and far > 0 else None)
            if t is not None and (best is None or t < best[0]):
                best = (t, k)
        if self.s.floor_on and not (spawner == 2 and st == "strict"):
            if spawner is None:
                t = self.ar.num(1)
            elif direction[2] < 0:
                t = -origin[2] / direction[2]
                t = t if t > 0 else None
            else:
                t = None
            if t is not None and (best is None or t < best[0]):
                best = (t, 2)
        return best

    def blocked(self, point, light_pos, k):
        centre, r = self.spheres[k][0], self.spheres[k][1]
        w, q = _sub(light_pos, point), _sub(point, centre)
        a2, b2, c2 = _dot(w, w), _dot(q, w), _dot(q, q) - r * r
        return b2 * b2 - a2 * c2 >= 0 and b2 < 0 and a2 + b2 > 0

    def shade(self, surf, point, normal, view, albedo):
        s, ar = self.s, self.ar
        colour = [ar.num(s.ka) * ar.num(c) for c in s.ambient]
        code = 0
        for li, light in enumerate(self.lights):
            if light is None:
                continue
            pos, col = light
            blockers = [k for k in range(len(self.spheres)) if k != surf]
            if any(self.blocked(point, pos, k) for k in blockers):
                continue
            code |= 1 << (2 + li)
            w = _sub(pos, point)
            wn = ar.sqrt(_dot(w, w))
            w_hat = [c / wn for c in w]
            mu = _dot(normal, w_hat)
            if s.model == "blinn":
                h = [a + b for a, b in zip(w_hat, view)]
                cos_s = _dot(normal, h) / ar.sqrt(_dot(h, h))
            else:
                cos_s = _dot(_axpy(2 * mu, normal, [-c for c in w_hat]), view)
            spec = max(ar.num(0), cos_s) ** ar.num(s.shin)
            for c in range(3):
                colour[c] += col[c] * (ar.num(s.kd) * albedo[c] * max(ar.num(0), mu)
                                       + ar.num(s.ks) * spec)
        return colour, code

    def trace(self, origin, direction, spawner, level):
        """Radiance and chamber code of the ray, plus the first reflected code."""
        s, ar = self.s, self.ar
        found = self.nearest(origin, direction, spawner)
        if found is None:
            return [ar.num(0)] * 3, 0, 0, (ar.num(0), ar.num(0))
        t, surf = found
        point = _axpy(t, direction, origin)
        if surf == 2:
            normal = [ar.num(0), ar.num(0), ar.num(1)]
            positive = not (ar.sin(ar.pi * point[0]) * ar.sin(ar.pi * point[1]) < 0)
            base = ar.num("0.85") if positive else ar.num("0.15")
            albedo = [base * (1 - ar.num(s.alpha))] * 2 + [base]
            kr = ar.num(s.krf)
        else:
            centre, r, albedo, kr = self.spheres[surf]
            normal = [c / r for c in _sub(point, centre)]
            positive = False
        if spawner is None:
            to_eye = _sub(self.eye, point)
        else:
            to_eye = [-c for c in direction]
        norm = ar.sqrt(_dot(to_eye, to_eye))
        view = [c / norm for c in to_eye]
        colour, code = self.shade(surf, point, normal, view, albedo)
        code |= (surf + 1) | (16 if positive else 0)
        reflected_code, t_reflected = 0, ar.num(0)
        if level < s.depth:
            bounce = _axpy(-2 * _dot(direction, normal), normal, direction)
            start = _axpy(ar.num(s.eps), normal, point) if s.selftest == "hack" else point
            inner, reflected_code, _, (t_reflected, _) = self.trace(start, bounce, surf, level + 1)
            colour = [c + kr * i for c, i in zip(colour, inner)]
        return colour, code, reflected_code, (t, t_reflected)


def trace_pixel(scene: Scene, x, y, ar: SimpleNamespace = FLOAT):
    """Radiance (3 numbers), pcode, rcode and (t, t') of the primary ray through (x, y)."""
    caster = _Caster(scene, ar)
    return caster.trace(caster.eye, [ar.num(x), ar.num(y), -caster.eye[2]], None, 0)


def render_loop(scene: Scene, width: int = 64, height: int = 64) -> Render:
    """The whole image, one pixel at a time in Python floats."""
    width, height = check_size(width, height)
    start = time.perf_counter()
    caster = _Caster(scene, FLOAT)
    half = 1.25 * scene.e * scene.R / math.sqrt(scene.e**2 - scene.R**2) * scene.magnify
    size = 2.0 * half / min(width, height)
    radiance = np.zeros((height, width, 3))
    pcode = np.zeros((height, width), dtype=np.uint8)
    rcode = np.zeros((height, width), dtype=np.uint8)
    tvals = np.zeros((height, width, 2))
    for j in range(height):
        y = scene.center[1] - (j + 0.5 - height / 2) * size
        for i in range(width):
            x = scene.center[0] + (i + 0.5 - width / 2) * size
            colour, pcode[j, i], rcode[j, i], tvals[j, i] = caster.trace(
                caster.eye, [x, y, -scene.e], None, 0)
            radiance[j, i] = colour
    return Render(radiance, pcode, rcode, tvals, "loop", time.perf_counter() - start)
