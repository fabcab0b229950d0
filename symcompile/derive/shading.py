"""Blinn/Phong, the Shadow Lemma and the checker (docs/scene.md §4, §5) — sympy only."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import sympy as sp
from sympy.logic.boolalg import Boolean

from symcompile.derive.geometry import Vec, add, dot, scale, sub
from symcompile.ir import Builder
from symcompile.sinsign import SinSign

# select([(cond, value), ...]) -> value of the (single) true condition, else 0
Select = Callable[[Sequence[tuple[Boolean, sp.Basic]]], sp.Basic]


@dataclasses.dataclass(frozen=True)
class LightSymbols:
    position: Vec
    colour: Vec
    on: sp.Symbol


@dataclasses.dataclass(frozen=True)
class Material:
    ka: sp.Basic
    kd: sp.Basic
    ks: sp.Basic
    shin: sp.Basic
    ambient: Vec


def shadow_blocked(b: Builder, tag: str, point: Vec, to_light: Vec, a2: sp.Basic,
                   centre: Vec, radius: sp.Basic) -> Boolean:
    """The Shadow Lemma: the segment P→L meets the sphere iff three signs say so.

    With w = L − P, a₂ = w·w, b₂ = (P−C)·w, c₂ = |P−C|² − r²: blocked iff
    b₂² − a₂c₂ ≥ 0 and b₂ < 0 and a₂ + b₂ > 0 (no root is ever taken).
    """
    q = b.let_vec(f"{tag}_q", sub(point, centre))
    b2 = b.let(f"{tag}_b2", dot(q, to_light))
    c2 = b.let(f"{tag}_c2", dot(q, q) - radius**2)
    disc = b.let(f"{tag}_disc", b2**2 - a2 * c2)
    return b.let_bool(f"{tag}_blocked", sp.And(disc >= 0, b2 < 0, a2 + b2 > 0))


def checker_positive(b: Builder, tag: str, point: Vec, on_floor: Boolean, select: Select,
                     exact_sign: bool = True) -> Boolean:
    """pos = not (sin(πx)·sin(πy) < 0): zero counts as positive (docs/scene.md §4).

    Only the product's sign matters, and it is the product of the sines' signs
    (neither sine underflows: a double is never within 1e-19 of a multiple of
    π here), so with `exact_sign` each sine is replaced by its exact sign
    (`SinSign`, no sine evaluated).  Only a floor hit needs it: selected by
    `on_floor`, nothing is evaluated elsewhere.
    """
    sine = SinSign if exact_sign else sp.sin
    v = b.let(f"{tag}_chk", select([(on_floor, sine(sp.pi * point[0]) * sine(sp.pi * point[1]))]))
    return b.let_bool(f"{tag}_pos", sp.Not(v < 0))


def checker_base(positive: Boolean, select: Select) -> sp.Basic:
    """base: 0.85 on positive squares, else 0.15."""
    return select([(positive, sp.Rational(85, 100)), (sp.Not(positive), sp.Rational(15, 100))])


def tinted(alpha: sp.Basic, base: sp.Basic) -> Vec:
    """The floor's albedo (base(1−α), base(1−α), base)."""
    return (base * (1 - alpha), base * (1 - alpha), base)


def checker_albedo(alpha: sp.Basic, positive: Boolean, select: Select) -> Vec:
    """(base(1−α), base(1−α), base) with base 0.85 on positive squares, else 0.15."""
    return tinted(alpha, checker_base(positive, select))


def shade(b: Builder, tag: str, point: Vec, normal: Vec, view: Vec, albedo: Vec,
          lights: Sequence[LightSymbols], lit: Sequence[Boolean], to_light: Sequence[Vec],
          mat: Material, model: str, select: Select) -> Vec:
    """ka·ambient + Σ lit · colour ⊙ (kd·ρ·max(0, N·ŵ) + ks·spec), docs/scene.md §4."""
    colour: list[sp.Basic] = [mat.ka * c for c in mat.ambient]
    for k, (light, is_lit, w) in enumerate(zip(lights, lit, to_light)):
        lt = f"{tag}_L{k}"
        inv_wn = b.let(f"{lt}_inv_wn", 1 / sp.sqrt(dot(w, w)))  # one division, three multiplies
        w_hat = b.let_vec(f"{lt}_what", scale(inv_wn, w))
        mu = b.let(f"{lt}_mu", dot(normal, w_hat))
        if model == "blinn":
            # with h = ŵ + v̂ unnormalised, max(0, N·ĥ)^shin = ((N·h)²/(h·h))^(shin/2) where N·h > 0:
            # no square root, and an even shininess (the default 32) is an integer power
            h = b.let_vec(f"{lt}_h", add(w_hat, view))
            cspec = b.let(f"{lt}_hN", dot(normal, h))
            cos2 = b.let(f"{lt}_cos2", cspec**2 / dot(h, h))
            highlight = cos2 ** (mat.shin / 2)
        elif model == "phong":
            r = b.let_vec(f"{lt}_r", sub(scale(2 * mu, normal), w_hat))
            cspec = b.let(f"{lt}_cspec", dot(r, view))
            highlight = sp.Max(0, cspec) ** mat.shin
        else:
            raise ValueError(f"model: must be 'blinn' or 'phong', got {model!r}")
        # selected, so that a shadowed or back-facing highlight costs no pow()
        spec = b.let(f"{lt}_spec", select([(sp.And(is_lit, cspec > 0), highlight)]))
        diffuse = b.let(f"{lt}_diff", sp.Max(0, mu))
        for c in range(3):
            term = light.colour[c] * (mat.kd * albedo[c] * diffuse + mat.ks * spec)
            colour[c] = colour[c] + select([(is_lit, term)])
    return tuple(b.let(f"{tag}_rgb_{ch}", col) for ch, col in zip("rgb", colour))  # type: ignore[return-value]
