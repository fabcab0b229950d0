"""The box filter's closed form (docs/scene.md §13), derived here with SymPy, not typed in.

The checker is separable: sign(sin πx·sin πy) = sign(sin πx)·sign(sin πy), so its mean over an
axis-aligned rectangle is S_x·S_y with S the mean of the square wave sign(sin πu) over an interval,
(T(b) − T(a))/(b − a) for T an antiderivative.  `antiderivative()` finds T on one period [0, 2] —
the sine's zeros there by `solveset`, the wave's sign between them, `integrate` — and periodicity
extends it (the wave's integral over a period is 0, so T(u + 2) = T(u)).  `slope()` is T' on
[n, n + 1] from the same T.  `box_mean` builds the kernel's S from them, split into docs/scene.md
§13's three cases, which keep narrow intervals (a pixel far from the origin) free of cancellation.

A reflected hit's footprint is a parallelogram, not a rectangle (§13, revision 2): there the mean is
∬ sq(x)·sq(y) dA / area = ∮ T(x)·sq(y) dy / area (Green's theorem, T' = sq), taken exactly where the
cut axis's extent holds at most one integer — each edge in at most two pieces of constant sq(y), each
piece needing the mean of T over an interval, from U = ∫T (`second_antiderivative()`, derived the
same way) — and by the bounding box's S_x·S_y beyond.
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


@functools.cache
def second_antiderivative() -> tuple[sp.Symbol, sp.Basic, sp.Basic]:
    """(u, U(u), U(2)) for u in [0, 2]: ∫₀ᵘ T, and its growth over one period (U(u + 2) = U(u) + U(2))."""
    var, t = antiderivative()
    s = sp.Symbol("s_", real=True)
    u_of = sp.piecewise_fold(sp.integrate(t.subs(var, s), (s, 0, var)))
    return var, u_of, sp.nsimplify(u_of.subs(var, PERIOD))


def ramp(u: sp.Basic, b: Builder, name: str) -> sp.Basic:
    """U at any real u: ⌊u/2⌋·U(2) + the period's U at u mod 2."""
    var, u_of, growth = second_antiderivative()
    m = b.let(name, period_part(u))
    return (u - m) / PERIOD * growth + u_of.subs(var, m)


def _corner_value(n: sp.Basic) -> sp.Basic:
    """T at an integer n: the period's T at n mod 2."""
    return triangle(n)


def triangle_mean(b: Builder, tag: str, x0: sp.Basic, x1: sp.Basic) -> sp.Basic:
    """The mean of T over [x0, x1] (either order; T(x0) if x0 = x1), in §13's three cases.

    No integer inside: T is linear there, its mean is T at the midpoint.  One integer n inside:
    T(x) = T(n) + σ(n)·|x − n| there, so the mean is T(n) + σ(n)·((hi − n)² + (n − lo)²)/(2(hi − lo)).
    More: (U(hi) − U(lo))/(hi − lo).
    """
    lo = b.let(f"{tag}_lo", sp.Min(x0, x1))
    hi = b.let(f"{tag}_hi", sp.Max(x0, x1))
    n = b.let(f"{tag}_n", sp.floor(lo) + 1)
    none_inside = b.let_bool(f"{tag}_in0", hi <= n)
    one_inside = b.let_bool(f"{tag}_in1", hi <= n + 1)
    width = hi - lo
    return b.let(f"{tag}_M", sp.Piecewise(
        (triangle((lo + hi) / 2, b, f"{tag}_mmid"), none_inside),
        (_corner_value(n) + slope(n) * ((hi - n) ** 2 + (n - lo) ** 2) / (2 * width), one_inside),
        ((ramp(hi, b, f"{tag}_Uhi") - ramp(lo, b, f"{tag}_Ulo")) / width, True)))


def parallelogram_mean(b: Builder, tag: str, centre: tuple[sp.Basic, sp.Basic],
                       columns: tuple[tuple[sp.Basic, sp.Basic], tuple[sp.Basic, sp.Basic]],
                       top: sp.Basic, straight: Boolean) -> sp.Basic:
    """∮ (T(u) − T(c_u))·sq(v) dv / area over {c + a·s + b·t : |s|, |t| ≤ 1/2}, a, b = `columns` in (u, v).

    Valid where [c_v − r_v, c_v + r_v] holds at most one integer m (docs/scene.md §13): sq(v) is
    σ(m) above m and −σ(m) below, so each edge is two pieces, cut where it crosses v = m.  `straight`:
    the u-extent holds no integer, so T(u) − T(c_u) = σ(⌊c_u⌋)·(u − c_u) exactly, in the corners' own
    offsets (no cancellation against c_u).
    """
    (au, av), (bu, bv) = columns
    cu, cv = centre  # `top`: c_v + r_v, the v-extent's upper end
    half = sp.Rational(1, 2)
    corners = [(-half * (au + bu), -half * (av + bv)), (half * (au - bu), half * (av - bv)),
               (half * (au + bu), half * (av + bv)), (half * (bu - au), half * (bv - av))]
    m = b.let(f"{tag}_m", sp.floor(top))  # the extent's integer, or one below the extent if it has none
    mu = b.let(f"{tag}_mu", m - cv)  # v = m in the corners' offsets
    above = slope(m)
    tc = triangle(cu, b, f"{tag}_mc")
    lean = slope(sp.floor(cu))

    def d_mean(k: str, s0: sp.Basic, s1: sp.Basic) -> sp.Basic:
        curved = triangle_mean(b, f"{tag}_{k}", cu + s0, cu + s1) - tc
        return sp.Piecewise((lean * (s0 + s1) / 2, straight), (curved, True))

    total = sp.S.Zero
    for e in range(4):
        (u0, v0), (u1, v1) = corners[e], corners[(e + 1) % 4]
        crosses = b.let_bool(f"{tag}_e{e}x", (v0 - mu) * (v1 - mu) < 0)
        frac = b.let(f"{tag}_e{e}f", sp.Piecewise(((mu - v0) / (v1 - v0), crosses), (1, True)))
        um = b.let(f"{tag}_e{e}u", u0 + frac * (u1 - u0))
        vm = b.let(f"{tag}_e{e}v", sp.Piecewise((mu, crosses), (v1, True)))
        for k, (sa, ta, sb, tb) in enumerate(((u0, v0, um, vm), (um, vm, u1, v1))):
            side = sp.Piecewise((above, (ta + tb) / 2 >= mu), (-above, True))
            total += (tb - ta) * side * b.let(f"{tag}_e{e}p{k}", d_mean(f"e{e}p{k}", sa, sb))
    area = b.let(f"{tag}_area", au * bv - av * bu)
    return b.let(f"{tag}_mean", total / area)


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
                  radius: tuple[sp.Basic, sp.Basic], point_base: sp.Basic, on_floor: Boolean,
                  columns: tuple[tuple[sp.Basic, sp.Basic], tuple[sp.Basic, sp.Basic]] | None = None) -> sp.Basic:
    """base̅ = 0.15 + 0.7·(1 + mean)/2 (the point `base` if the box centre ± radius has no area).

    mean = S_x·S_y over the box; with `columns` (a reflected hit's parallelogram, h·J's columns as
    (x, y) pairs) the parallelogram's exact mean where docs/scene.md §13 allows it, S_x·S_y beyond.
    """
    with b.guard(on_floor) if isinstance(on_floor, sp.Symbol) else contextlib.nullcontext():
        means = []
        for axis, c, r in zip("xy", centre, radius):
            s = box_mean(b, f"{tag}_{axis}", c, r)
            means.append(b.let(f"{tag}_S{axis}", sp.Piecewise((s, r < WIDE), (0, True))))
        flat = b.let_bool(f"{tag}_flat", sp.Or(sp.Eq(radius[0], 0), sp.Eq(radius[1], 0)))
        mean = means[0] * means[1]
        if columns is not None:
            mean = b.let(f"{tag}_pmean", _exact_or_box(b, f"{tag}_p", centre, radius, columns, mean))
        low, high = sp.Rational(15, 100), sp.Rational(85, 100)
        return b.let(f"{tag}_base", sp.Piecewise((point_base, flat), (low + (high - low) * (1 + mean) / 2, True)))


def _exact_or_box(b: Builder, tag: str, centre: tuple[sp.Basic, sp.Basic], radius: tuple[sp.Basic, sp.Basic],
                  columns: tuple[tuple[sp.Basic, sp.Basic], tuple[sp.Basic, sp.Basic]],
                  box: sp.Basic) -> sp.Basic:
    """The cut axis v is the one whose extent holds fewer integers (y on a tie; the checker is symmetric
    in x and y, so swapping them changes nothing but the roles); exact if that count is ≤ 1."""
    counts = [b.let(f"{tag}_cnt{axis}", sp.floor(c + r) - sp.floor(c - r))
              for axis, c, r in zip("xy", centre, radius)]
    swap = b.let_bool(f"{tag}_swap", counts[1] > counts[0])

    def pick(name: str, if_swapped: sp.Basic, if_not: sp.Basic) -> sp.Basic:
        return b.let(f"{tag}_{name}", sp.Piecewise((if_swapped, swap), (if_not, True)))

    (ax, ay), (bx, by) = columns
    cu, cv = pick("cu", centre[1], centre[0]), pick("cv", centre[0], centre[1])
    au, av = pick("au", ay, ax), pick("av", ax, ay)
    bu, bv = pick("bu", by, bx), pick("bv", bx, by)
    top = pick("top", centre[0] + radius[0], centre[1] + radius[1])
    straight = b.let_bool(f"{tag}_straight", sp.Eq(pick("cntu", counts[1], counts[0]), 0))
    exact = b.let_bool(f"{tag}_exact", sp.And(radius[0] < WIDE, radius[1] < WIDE,
                                               pick("cntv", counts[0], counts[1]) <= 1,
                                               sp.Ne(au * bv - av * bu, 0)))
    with b.guard(exact):
        inside = parallelogram_mean(b, tag, (cu, cv), ((au, av), (bu, bv)), top, straight)
    return sp.Piecewise((inside, exact), (box, True))

