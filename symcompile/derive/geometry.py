"""Rays, sphere and plane roots, reflection (docs/scene.md §3, §6) — sympy only.

Vectors are plain 3-tuples of sympy expressions.  The functions take the
`Builder` so that every root and discriminant becomes a named intermediate.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Callable

import sympy as sp

from symcompile.ir import Builder

Vec = tuple[sp.Basic, sp.Basic, sp.Basic]
SqrtRule = Callable[[sp.Basic], sp.Basic]


def dot(u: Vec, v: Vec) -> sp.Basic:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def sub(u: Vec, v: Vec) -> Vec:
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


def add(u: Vec, v: Vec) -> Vec:
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


def scale(k: sp.Basic, v: Vec) -> Vec:
    return (k * v[0], k * v[1], k * v[2])


def regularized_sqrt(x: sp.Basic) -> sp.Basic:
    """√max(·, 0): the regularised assembly of docs/scene.md §8."""
    return sp.sqrt(sp.Max(x, 0))


def raw_sqrt(x: sp.Basic) -> sp.Basic:
    """Plain √: NaN for a negative argument, kept for docs/scene.md §8's raw assembly."""
    return sp.sqrt(x)


@dataclasses.dataclass(frozen=True)
class SphereRoots:
    """`a t² + 2 b t + c = 0` of a ray against a sphere, with both roots."""

    meets: sp.Basic  # disc ≥ 0: the ray's line meets the sphere
    near: sp.Basic
    far: sp.Basic


def sphere_roots(b: Builder, tag: str, origin: Vec, direction: Vec, centre: Vec,
                 radius: sp.Basic, sqrt: SqrtRule,
                 guard: Callable[[sp.Basic], contextlib.AbstractContextManager[None]] | None = None,
                 needed: tuple[sp.Basic, ...] = ()) -> SphereRoots:
    """docs/scene.md §3: a = V·V, b = (O−C)·V, c = |O−C|² − r², disc = b² − a c.

    Every use of a root is selected by `disc ≥ 0` (a miss has none) and by
    the caller's `needed` conditions (the ray exists; in strict mode, this is
    not the sphere it leaves): `guard`, when given, marks the roots as needed
    only where all of them hold.
    """
    oc = b.let_vec(f"{tag}_oc", sub(origin, centre))
    qa = b.let(f"{tag}_a", dot(direction, direction))
    qb = b.let(f"{tag}_b", dot(oc, direction))
    qc = b.let(f"{tag}_c", dot(oc, oc) - radius**2)
    disc = b.let(f"{tag}_disc", qb**2 - qa * qc)
    meets = b.let_bool(f"{tag}_meets", disc >= 0)
    live = b.let_bool(f"{tag}_live", sp.And(meets, *needed)) if needed else meets
    with guard(live) if guard else contextlib.nullcontext():
        root = b.let(f"{tag}_sqrt", sqrt(disc))
        near = b.let(f"{tag}_near", (-qb - root) / qa)
        far = b.let(f"{tag}_far", (-qb + root) / qa)
    return SphereRoots(meets, near, far)


def reflect(direction: Vec, normal: Vec) -> Vec:
    """V' = V − 2 (V·N) N (docs/scene.md §6)."""
    vn = dot(direction, normal)
    return sub(direction, scale(2 * vn, normal))
