"""The sample's footprint on the floor: the Jacobian of a hit with respect to (x, y), ray by ray.

docs/scene.md §13: the derivative of §1, §3 and §6's formulas inside the pixel's chamber, carried as
differentials (dO, dV) of each ray O + t·V, one per image-plane axis.  A hit on the surface with
normal N, where the surface's equation holds at P = O + t·V, moves by dt = −N·(dO + t·dV)/(N·V)
along the ray (the implicit derivative of that equation: for a sphere |P − C|² = r², whose gradient
is along N; for the floor P_z = 0, N = (0, 0, 1)); the reflected ray's differentials are the
derivative of V' = V − 2(V·N)N.  At a floor hit the Jacobian's columns are (dP_x, dP_y), and the
footprint's bounding box has half-widths r = (h/2)·(|∂Q/∂x| + |∂Q/∂y|) per axis.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import sympy as sp
from sympy.logic.boolalg import Boolean

from symcompile.derive.geometry import Vec, add, dot, scale, sub
from symcompile.ir import Builder

SelectVec = Callable[[Sequence[tuple[Boolean, Vec]]], Vec]
ZERO: Vec = (sp.S.Zero, sp.S.Zero, sp.S.Zero)


@dataclasses.dataclass(frozen=True)
class RayDiff:
    """dO and dV of a ray, for dx = 1 and for dy = 1."""

    origin: tuple[Vec, Vec]
    direction: tuple[Vec, Vec]
    eye: bool = False  # the eye's ray: its floor footprint is the sample's square (J = I)


@dataclasses.dataclass(frozen=True)
class HitDiff:
    """dP and dN at a hit, per axis, with the differentials of the ray that arrived."""

    point: tuple[Vec, Vec]
    normal: tuple[Vec, Vec]
    ray: RayDiff


def primary_ray() -> RayDiff:
    """The eye's ray: O = E fixed, D = (x, y, −e), so dO = 0 and dD = (dx, dy, 0)."""
    one, zero = sp.S.One, sp.S.Zero
    return RayDiff((ZERO, ZERO), ((one, zero, zero), (zero, one, zero)), eye=True)


def at_hit(b: Builder, tag: str, ray: RayDiff, direction: Vec, t: sp.Basic, normal: Vec,
           sel: Sequence[Boolean], inv_radii: Sequence[sp.Basic], select_vec: SelectVec) -> HitDiff:
    """dt = −N·(dO + t·dV)/(N·V), dP = dO + t·dV + V·dt; dN = dP/r on a sphere, 0 on the floor."""
    nv = b.let(f"{tag}_dNV", dot(normal, direction))
    points, normals = [], []
    for axis, d_origin, d_direction in zip("xy", ray.origin, ray.direction):
        q = b.let_vec(f"{tag}_dq{axis}", add(d_origin, scale(t, d_direction)))
        dt = b.let(f"{tag}_dt{axis}", -dot(normal, q) / nv)
        dp = b.let_vec(f"{tag}_dP{axis}", add(q, scale(dt, direction)))
        points.append(dp)
        normals.append(b.let_vec(f"{tag}_dN{axis}", select_vec([
            (sel[0], scale(inv_radii[0], dp)), (sel[1], scale(inv_radii[1], dp)), (sel[2], ZERO)])))
    return HitDiff(tuple(points), tuple(normals), ray)  # type: ignore[arg-type]


def reflected_ray(b: Builder, tag: str, hit: HitDiff, direction: Vec, normal: Vec,
                  offset: sp.Basic | None) -> RayDiff:
    """dV' = dV − 2((dV·N + V·dN)·N + (V·N)·dN); dO' = dP, or dP + eps·dN where the origin is offset."""
    vn = dot(direction, normal)
    origins, directions = [], []
    for axis, d_direction, dp, dn in zip("xy", hit.ray.direction, hit.point, hit.normal):
        dvn = dot(d_direction, normal) + dot(direction, dn)
        directions.append(b.let_vec(f"{tag}_dV{axis}", sub(d_direction, scale(2, add(scale(dvn, normal),
                                                                                       scale(vn, dn))))))
        origins.append(dp if offset is None else b.let_vec(f"{tag}_dO{axis}", add(dp, scale(offset, dn))))
    return RayDiff(tuple(origins), tuple(directions))  # type: ignore[arg-type]


def half_widths(b: Builder, tag: str, hit: HitDiff, side: sp.Basic) -> tuple[sp.Basic, sp.Basic]:
    """r_x, r_y of the bounding box of {Q + J·(u, v) : |u|, |v| ≤ side/2}."""
    (dx, dy) = hit.point
    return tuple(b.let(f"{tag}_r{axis}", side / 2 * (sp.Abs(dx[k]) + sp.Abs(dy[k])))  # type: ignore[return-value]
                 for k, axis in enumerate("xy"))


def columns(hit: HitDiff, side: sp.Basic) -> tuple[tuple[sp.Basic, sp.Basic], tuple[sp.Basic, sp.Basic]]:
    """h·J's columns on the floor, ((h·∂Q_x/∂x, h·∂Q_y/∂x), (h·∂Q_x/∂y, h·∂Q_y/∂y)): the parallelogram's sides."""
    (dx, dy) = hit.point
    return (side * dx[0], side * dx[1]), (side * dy[0], side * dy[1])
