"""Primary × reflected chambers, self-tests, assembly and depth (docs/scene.md §3–§8).

The kernel is derived as a list of named assignments with every scene number
a symbol, so one compiled variant serves every scene.  A *level* is one
generation of rays (0 = primary, 1 = first bounce, 2 = second bounce); each
level selects its surface chamber (A, B, floor, or nothing) with the scene specification's tie
order, then shades the selected surface.  Only the selection is
assembly-dependent: `regularized` selects (Piecewise, and every discriminant
goes through √max(·, 0)) and marks work that only some chambers need with a
guard, which the emitter may skip for a block of pixels; `raw` multiplies each
chamber by its indicator and takes plain square roots, so an unselected
chamber's NaN reaches the pixel, and evaluates everything everywhere.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Sequence

import sympy as sp
from sympy.logic.boolalg import Boolean

from symcompile.derive import footprint
from symcompile.derive.box import filtered_base
from symcompile.derive.geometry import (
    Vec,
    add,
    dot,
    raw_sqrt,
    reflect,
    regularized_sqrt,
    scale,
    sphere_roots,
    sub,
)
from symcompile.derive.shading import (
    LightSymbols,
    Material,
    checker_albedo,
    checker_base,
    checker_positive,
    shade,
    shadow_blocked,
    tinted,
)
from symcompile.ir import Builder, Kernel, Output
from symcompile.scene import Scene
from symcompile.variant import Variant

FLAG_NAMES = ("b_on", "floor_on", "L0_on", "L1_on")


@dataclasses.dataclass(frozen=True)
class Hit:
    """One level's selected chamber and the geometry of its hit."""

    sel: tuple[Boolean, Boolean, Boolean]  # A, B, floor
    hit: Boolean
    point: Vec
    normal: Vec
    direction: Vec  # the ray's (unnormalised) direction
    view: Vec  # unit vector towards where the ray came from
    positive: Boolean  # checker parity at the point
    lit: tuple[Boolean, ...]
    colour: Vec  # direct shading of the selected surface
    kr: sp.Basic
    t: sp.Basic  # the ray parameter of the hit (0 where there is none)
    diff: footprint.HitDiff | None = None  # d(point, normal)/d(x, y), for the box filter (docs/scene.md §13)


class _Derivation:
    def __init__(self, variant: Variant, prune: bool = True):
        self.v = variant
        self.prune = prune  # skip work no chamber can use (bit-identical outputs; False: the plain kernel)
        self.b = Builder()
        names = list(Scene().kernel_values())
        self.p = {n: sp.Symbol(n) for n in names}
        self.params = [self.p[n] for n in names]
        self.flags = {self.p[n] for n in FLAG_NAMES}
        self.sqrt = regularized_sqrt if variant.assembly == "regularized" else raw_sqrt
        p = self.p
        self.centres: tuple[Vec, Vec] = ((0, 0, 0), (p["Cb_x"], p["Cb_y"], p["Cb_z"]))
        self.radii = (p["R"], p["R2"])
        self.lights = [LightSymbols((p[f"L{k}_x"], p[f"L{k}_y"], p[f"L{k}_z"]),
                                    (p[f"L{k}_r"], p[f"L{k}_g"], p[f"L{k}_b"]), p[f"L{k}_on"])
                       for k in range(2)]
        self.mat = Material(p["ka"], p["kd"], p["ks"], p["shin"],
                            (p["ambient_r"], p["ambient_g"], p["ambient_b"]))
        # 1/R and 1/R2, named once (hoisted per image): a normal costs multiplies, not divisions
        self.inv_radii = (self.b.let("inv_R", 1 / self.radii[0]), self.b.let("inv_R2", 1 / self.radii[1]))

    # --- assembly ------------------------------------------------------------
    def select(self, cases: Sequence[tuple[Boolean, sp.Basic]]) -> sp.Basic:
        """The value of the one true case, else 0: selected, or summed with indicators."""
        if self.v.assembly == "regularized":
            return sp.Piecewise(*((value, c) for c, value in cases), (0, True))
        return sp.Add(*(sp.Piecewise((1, c), (0, True)) * value for c, value in cases))

    def select_vec(self, cases: Sequence[tuple[Boolean, Vec]]) -> Vec:
        return tuple(self.select([(c, v[k]) for c, v in cases]) for k in range(3))  # type: ignore[return-value]

    def guarded(self, cond: sp.Basic):
        """Mark work as needed only where `cond` holds (regularized only: raw stays total)."""
        if self.v.assembly == "regularized" and isinstance(cond, sp.Symbol):
            return self.b.guard(cond)
        return contextlib.nullcontext()

    # --- chambers ------------------------------------------------------------
    def nearest(self, tag: str, cands: Sequence[tuple[Boolean, sp.Basic]]) -> tuple[Boolean, ...]:
        """Smallest t wins; a tie goes to the lower index (A < B < floor)."""
        sels = []
        for k, (ok, t) in enumerate(cands):
            terms = [ok]
            for j, (ok_j, t_j) in enumerate(cands):
                if j != k:
                    terms.append(sp.Or(sp.Not(ok_j), t < t_j if j < k else t <= t_j))
            sels.append(self.b.let_bool(f"{tag}_sel{'ABF'[k]}", sp.And(*terms)))
        return tuple(sels)

    def surface(self, tag: str, sel: tuple[Boolean, ...], origin: Vec, direction: Vec,
                t: sp.Basic, view: Vec | None = None, ray: footprint.RayDiff | None = None) -> Hit:
        """Geometry, blockers and direct shading of the selected surface.

        `view` is v̂ when the caller has it; otherwise −D/|D| of this ray (docs/scene.md §4's
        reflected v̂), computed where the surface is hit.
        """
        b, p = self.b, self.p
        hit = b.let_bool(f"{tag}_hit", sp.Or(*sel))
        # everything below is selected by `hit`: a block of pixels that all miss skips it
        with self.guarded(hit):
            point = b.let_vec(f"{tag}_P", add(origin, scale(t, direction)))
            normal = b.let_vec(f"{tag}_N", self.select_vec([
                (sel[0], scale(self.inv_radii[0], sub(point, self.centres[0]))),
                (sel[1], scale(self.inv_radii[1], sub(point, self.centres[1]))),
                (sel[2], (0, 0, 1)),
            ]))
            if view is None:  # towards where the ray came from
                inv_vn = b.let(f"{tag}_inv_Vn", 1 / sp.sqrt(dot(direction, direction)))
                view = b.let_vec(f"{tag}_v", scale(-inv_vn, direction))
            positive = checker_positive(b, tag, point, sel[2], self.select, exact_sign=self.prune)
            diff = None
            if ray is not None:  # the box filter: the floor's albedo averaged over the footprint
                diff = footprint.at_hit(b, tag, ray, direction, t, normal, sel, self.inv_radii, self.select_vec)
                radius = footprint.half_widths(b, tag, diff, self.side)
                sides = None if ray.eye else footprint.columns(diff, self.side)
                base = filtered_base(b, f"{tag}_box", point[:2], radius,
                                     checker_base(positive, self.select), sel[2], sides)
                floor_albedo = tinted(p["alpha"], base)
            else:
                floor_albedo = checker_albedo(p["alpha"], positive, self.select)
            albedo = b.let_vec(f"{tag}_rho", self.select_vec([
                (sel[0], (p["matA_r"], p["matA_g"], p["matA_b"])),
                (sel[1], (p["matB_r"], p["matB_g"], p["matB_b"])),
                (sel[2], floor_albedo),
            ]), axes="rgb")
            # blockers: on A test B, on B test A, on the floor test both (docs/scene.md §5)
            test_a = b.let_bool(f"{tag}_testA", sp.Or(sel[1], sel[2]))
            test_b = b.let_bool(f"{tag}_testB", sp.And(p["b_on"], sp.Or(sel[0], sel[2])))
            lit, to_light = [], []
            for k, light in enumerate(self.lights):
                lt = f"{tag}_L{k}"
                w = b.let_vec(f"{lt}_w", sub(light.position, point))
                a2 = b.let(f"{lt}_a2", dot(w, w))
                blocked_a = shadow_blocked(b, f"{lt}_A", point, w, a2, self.centres[0], self.radii[0])
                blocked_b = shadow_blocked(b, f"{lt}_B", point, w, a2, self.centres[1], self.radii[1])
                lit.append(b.let_bool(f"{lt}_lit", sp.And(
                    light.on, sp.Not(sp.And(test_a, blocked_a)), sp.Not(sp.And(test_b, blocked_b)))))
                to_light.append(w)
            colour = shade(b, tag, point, normal, view, albedo, self.lights, lit, to_light,
                           self.mat, self.v.model, self.select)
            kr = b.let(f"{tag}_kr", self.select([(sel[0], p["krA"]), (sel[1], p["krB"]),
                                                 (sel[2], p["krf"])]))
        return Hit(sel, hit, point, normal, direction, view, positive, tuple(lit), colour, kr, t, diff)

    def primary(self) -> Hit:
        """docs/scene.md §3: eye E = (0, 0, e), D = (x, y, −e), floor met at t = 1."""
        b, p = self.b, self.p
        x, y = self.pixel_coordinates()
        eye: Vec = (0, 0, p["e"])
        d: Vec = (x, y, -p["e"])
        # the scene specification's v̂ = (E − P)/|E − P| is −D/|D| exactly (P = E + tD, t > 0): known before any root,
        # it is off the path from the roots to the shading
        view = b.let_vec("p_v", scale(-b.let("p_inv_Dn", 1 / sp.sqrt(dot(d, d))), d))
        cands = []
        for k, tag in enumerate(("p_A", "p_B")):
            roots = sphere_roots(b, tag, eye, d, self.centres[k], self.radii[k], self.sqrt, self.guarded)
            ok = sp.And(roots.meets, roots.near > 0)
            if k == 1:
                ok = sp.And(p["b_on"], ok)
            cands.append((b.let_bool(f"{tag}_ok", ok), roots.near))
        cands.append((p["floor_on"], sp.Integer(1)))
        sel = self.nearest("p", cands)
        t = b.let("p_t", self.select([(s, t) for s, (_, t) in zip(sel, cands)]))
        ray = footprint.primary_ray() if self.v.filter == "box" else None
        return self.surface("p", sel, eye, d, t, view, ray)

    def bounce(self, tag: str, prev: Hit) -> Hit:
        """docs/scene.md §6: the reflected ray from the previous level's hit."""
        b, p = self.b, self.p
        direction = b.let_vec(f"{tag}_V", reflect(prev.direction, prev.normal))
        strict = self.v.selftest == "strict"
        if self.v.selftest == "hack":
            origin = b.let_vec(f"{tag}_O", add(prev.point, scale(p["eps"], prev.normal)))
        else:
            origin = prev.point
        cands = []
        for k, stag in enumerate((f"{tag}_A", f"{tag}_B")):
            # strict: the spawner's roots are never selected, so they are not computed where it spawned
            needed = ((prev.hit, sp.Not(prev.sel[k])) if strict else (prev.hit,)) if self.prune else ()
            roots = sphere_roots(b, stag, origin, direction, self.centres[k], self.radii[k],
                                 self.sqrt, self.guarded, needed)
            terms = [prev.hit, roots.meets]
            if strict:  # the spawner's roots are 0 and negative: excluded exactly
                terms += [sp.Not(prev.sel[k]), roots.near > 0]
                t = roots.near
            else:
                terms.append(sp.Or(roots.near > 0, roots.far > 0))
                t = b.let(f"{stag}_t", self.select([(roots.near > 0, roots.near),
                                                    (sp.Not(roots.near > 0), roots.far)]))
            if k == 1:
                terms.append(p["b_on"])
            cands.append((b.let_bool(f"{stag}_ok", sp.And(*terms)), t))
        # only a downward ray can meet the floor: its division is needed only there
        terms = [prev.hit, p["floor_on"], direction[2] < 0]
        if strict:
            terms.append(sp.Not(prev.sel[2]))
        down = b.let_bool(f"{tag}_F_down", sp.And(*terms))
        with self.guarded(down):
            t_floor = b.let(f"{tag}_F_t", -origin[2] / direction[2])
        cands.append((b.let_bool(f"{tag}_F_ok", sp.And(down, t_floor > 0)), t_floor))
        sel = self.nearest(tag, cands)
        t = b.let(f"{tag}_t", self.select([(s, t) for s, (_, t) in zip(sel, cands)]))
        ray = None
        if prev.diff is not None:
            with self.guarded(prev.hit):
                ray = footprint.reflected_ray(b, tag, prev.diff, prev.direction, prev.normal,
                                              p["eps"] if self.v.selftest == "hack" else None)
        return self.surface(tag, sel, origin, direction, t, ray=ray)

    # --- pixels, codes and radiance --------------------------------------------
    def pixel_coordinates(self) -> tuple[sp.Basic, sp.Basic]:
        """docs/scene.md §1: the view window, its pixel size and the pixel centre (x, y)."""
        b, p = self.b, self.p
        i, j, W, H = (self.inputs[k] for k in ("i", "j", "W", "H"))
        half = b.let("view_half", sp.Rational(5, 4) * p["e"] * p["R"]
                     / sp.sqrt(p["e"] ** 2 - p["R"] ** 2) * p["magnify"])
        s = b.let("view_s", 2 * half / sp.Min(W, H))
        self.side = s  # a sample's square on the image plane: the kernel's grid is the sample grid
        x = b.let("x", p["cx"] + (i + sp.Rational(1, 2) - W / 2) * s)
        y = b.let("y", p["cy"] - (j + sp.Rational(1, 2) - H / 2) * s)
        return x, y

    def code(self, tag: str, h: Hit) -> sp.Basic:
        """docs/scene.md §7: surface in bits 0–1, lights in bits 2–3, checker parity in bit 4."""
        bit = lambda cond: sp.Piecewise((1, cond), (0, True))  # noqa: E731
        surf = sp.Piecewise((1, h.sel[0]), (2, h.sel[1]), (3, h.sel[2]), (0, True))
        return self.b.let(f"{tag}_code", surf + 4 * bit(sp.And(h.hit, h.lit[0]))
                          + 8 * bit(sp.And(h.hit, h.lit[1])) + 16 * bit(sp.And(h.sel[2], h.positive)))

    def kernel(self) -> Kernel:
        # the image is the loop nest: columns are elements, rows are rows (docs/scene.md §1's i, j, W, H)
        self.inputs = {k: sp.Symbol(k) for k in ("i", "j", "W", "H")}
        levels = [self.primary()]
        for n in range(1, self.v.depth + 1):
            levels.append(self.bounce(f"r{n}", levels[-1]))
        radiance: Vec = (0, 0, 0)
        for h in reversed(levels):  # I(P) = shade(P) + kr(P)·I(Q); the last adds no bounce
            radiance = self.select_vec([(h.hit, add(h.colour, scale(h.kr, radiance)))])
        rgb = tuple(self.b.let(f"out_{ch}", c) for ch, c in zip("rgb", radiance))
        reflected = levels[1] if len(levels) > 1 else None
        outputs = [
            Output("radiance", rgb),
            Output("pcode", (self.code("p", levels[0]),), "u8"),
            Output("rcode", (self.code("r1", reflected) if reflected else sp.Integer(0),), "u8"),
            Output("t", (levels[0].t, reflected.t if reflected else sp.Integer(0)), optional=True),
        ]
        loop = dict(zip(("col", "row", "n_cols", "n_rows"), (self.inputs[k] for k in ("i", "j", "W", "H"))))
        return Kernel(self.v.name, self.params, self.flags, loop, self.b.assignments, outputs)


def derive_kernel(variant: Variant, prune: bool = True) -> Kernel:
    """The kernel of one variant as named sympy assignments (not yet optimised).

    `prune=False` derives the plain kernel, which also computes what no
    chamber can use (the spawner's roots in strict mode, the checker's sines):
    the reference the tests hold the pruned kernel to, bit for bit.
    """
    return _Derivation(variant, prune).kernel()
