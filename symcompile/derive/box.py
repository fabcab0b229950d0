"""The box filter's closed form (docs/scene.md §13), derived here with SymPy, not typed in.

The checker is separable: sign(sin πx·sin πy) = sign(sin πx)·sign(sin πy), so its mean over an
axis-aligned rectangle is S_x·S_y with S the mean of the square wave sign(sin πu) over an interval,
(T(b) − T(a))/(b − a) for T an antiderivative.  `antiderivative()` finds T on one period [0, 2] —
the sine's zeros there by `solveset`, the wave's sign between them, `integrate` — and periodicity
extends it (the wave's integral over a period is 0, so T(u + 2) = T(u)).  `slope()` is T' on
[n, n + 1] from the same T.  `box_mean` builds the kernel's S from them, split into docs/scene.md
§13's three cases, which keep narrow intervals (a pixel far from the origin) free of cancellation.
"""

from __future__ import annotations

import contextlib
import functools

import sympy as sp
from sympy.logic.boolalg import Boolean

from symcompile.ir import Builder

PERIOD = 2
# |S| ≤ 1/(b − a): beyond this half-width S is taken as 0 (an error below 1e-15); a NaN half-width (a ray
# tangent to a sphere, whose footprint is unbounded) falls here too, as every comparison with NaN is false
WIDE = sp.Float(1e15)

_s = sp.Symbol("s", real=True)
_u = sp.Symbol("u", nonnegative=True)


def square_wave() -> sp.Basic:
    """sign(sin πs) on one period [0, 2): its sign between the sine's zeros there, as a Piecewise."""
    wave = sp.sign(sp.sin(sp.pi * _s))
    zeros = sorted(sp.solveset(sp.sin(sp.pi * _s), _s, sp.Interval(0, PERIOD)))
    pieces = [(wave.subs(_s, (lo + hi) / 2), _s < hi) for lo, hi in zip(zeros, zeros[1:])]
    return sp.Piecewise(*pieces[:-1], (pieces[-1][0], True))


@functools.cache
def antiderivative() -> tuple[sp.Symbol, sp.Basic]:
    """(u, T(u)) for u in [0, 2]: ∫₀ᵘ sign(sin πs) ds, with T(2) = T(0) checked (periodicity)."""
    period_integral = sp.integrate(square_wave(), (_s, 0, PERIOD))
    if period_integral != 0:
        raise AssertionError(f"the square wave's integral over a period is {period_integral}, not 0")
    return _u, sp.piecewise_fold(sp.integrate(square_wave(), (_s, 0, _u)))


def period_part(u: sp.Basic) -> sp.Basic:
    """u mod 2 = u − 2⌊u/2⌋, in [0, 2]."""
    return u - PERIOD * sp.floor(u / PERIOD)


def triangle(u: sp.Basic, b: Builder | None = None, name: str = "") -> sp.Basic:
    """T at any real u: the period's T at u mod 2 (periodicity); u mod 2 named when `b` is given."""
    var, t = antiderivative()
    m = period_part(u)
    return t.subs(var, b.let(name, m) if b is not None else m)


@functools.cache
def _slopes() -> tuple[sp.Basic, sp.Basic]:
    var, t = antiderivative()
    d = sp.diff(t, var)
    return d.subs(var, sp.Rational(1, 2)), d.subs(var, sp.Rational(3, 2))


def slope(n: sp.Basic) -> sp.Basic:
    """T' on [n, n + 1] for an integer n: σ₀ for even n, σ₁ for odd, as σ₀ + (σ₁ − σ₀)·(n mod 2)."""
    even, odd = _slopes()
    parity = n - PERIOD * sp.floor(n / PERIOD)
    return even + (odd - even) * parity


def box_mean(b: Builder, tag: str, centre: sp.Basic, radius: sp.Basic) -> sp.Basic:
    """S over [c − r, c + r] (r ≥ 0): docs/scene.md §13's three cases, each (T(c + r) − T(c − r))/(2r).

    No integer inside: T is linear there, S is its slope.  One integer n inside: T(c + r) − T(c − r)
    = σ(n)·((c + r − n) − (n − c + r)) = 2σ(n)·(c − n), as T' changes sign at n, so S = σ(n)·(c − n)/r
    without the cancellation of T's two values.  More: the difference of T itself.
    """
    lo = b.let(f"{tag}_lo", centre - radius)
    hi = b.let(f"{tag}_hi", centre + radius)
    first = b.let(f"{tag}_fl", sp.floor(lo))
    n = b.let(f"{tag}_n", first + 1)  # the first integer above lo
    none_inside = b.let_bool(f"{tag}_in0", hi <= n)
    one_inside = b.let_bool(f"{tag}_in1", hi <= n + 1)
    rise = triangle(hi, b, f"{tag}_mhi") - triangle(lo, b, f"{tag}_mlo")
    return b.let(f"{tag}_S", sp.Piecewise(
        (slope(first), none_inside),
        (slope(n) * (centre - n) / radius, one_inside),
        (rise / (2 * radius), True)))


def filtered_base(b: Builder, tag: str, centre: tuple[sp.Basic, sp.Basic],
                  radius: tuple[sp.Basic, sp.Basic], point_base: sp.Basic, on_floor: Boolean) -> sp.Basic:
    """base̅ = 0.15 + 0.7·(1 + S_x·S_y)/2 over the box centre ± radius (the point `base` if it has no area)."""
    with b.guard(on_floor) if isinstance(on_floor, sp.Symbol) else contextlib.nullcontext():
        means = []
        for axis, c, r in zip("xy", centre, radius):
            s = box_mean(b, f"{tag}_{axis}", c, r)
            means.append(b.let(f"{tag}_S{axis}", sp.Piecewise((s, r < WIDE), (0, True))))
        flat = b.let_bool(f"{tag}_flat", sp.Or(sp.Eq(radius[0], 0), sp.Eq(radius[1], 0)))
        low, high = sp.Rational(15, 100), sp.Rational(85, 100)
        mean = low + (high - low) * (1 + means[0] * means[1]) / 2
        return b.let(f"{tag}_base", sp.Piecewise((point_base, flat), (mean, True)))

