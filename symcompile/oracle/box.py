"""The box filter of docs/scene.md §13 in numpy, written from that page alone (no symbolic code).

A ray's differentials are (2, n, 3) arrays: index 0 for a step dx = 1 of the sample's image-plane x,
index 1 for dy = 1.  `hit_differentials` and `reflect_differentials` follow §13's list, and
`filtered_base` its cases for S, its rules for flat and unbounded footprints, and (reflected hits)
its parallelogram's mean by the eight pieces of §13's revision 2.
"""

from __future__ import annotations

import numpy as np

LOW, HIGH = 0.15, 0.85
WIDE = 1e15  # docs/scene.md §13: a half-width at least this (or NaN) gives S = 0


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...j,...j->...", u, v)


def primary_differentials(n: int) -> tuple[np.ndarray, np.ndarray]:
    """dO = 0 and dV = (dx, dy, 0) for the eye's rays."""
    d_origin = np.zeros((2, n, 3))
    d_direction = np.zeros((2, n, 3))
    d_direction[0, :, 0] = 1.0
    d_direction[1, :, 1] = 1.0
    return d_origin, d_direction


def hit_differentials(d_origin: np.ndarray, d_direction: np.ndarray, direction: np.ndarray,
                      t: np.ndarray, normal: np.ndarray, surf: np.ndarray,
                      radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """dP and dN at P = O + t·V: dt = −N·(dO + t·dV)/(N·V) (sphere; the floor's −(dO_z + t·dV_z)/V_z)."""
    q = d_origin + t[None, :, None] * d_direction
    floor = surf == 2
    dt = np.empty(q.shape[:2])
    with np.errstate(divide="ignore", invalid="ignore"):
        dt[:, ~floor] = -_dot(normal[~floor], q[:, ~floor]) / _dot(normal[~floor], direction[~floor])
        dt[:, floor] = -q[:, floor, 2] / direction[floor, 2]
    d_point = q + dt[:, :, None] * direction[None]
    d_normal = np.zeros_like(d_point)
    for s in (0, 1):
        on = surf == s
        d_normal[:, on] = d_point[:, on] / radii[s]
    return d_point, d_normal


def reflect_differentials(d_point: np.ndarray, d_normal: np.ndarray, d_direction: np.ndarray,
                          direction: np.ndarray, normal: np.ndarray,
                          eps: float | None) -> tuple[np.ndarray, np.ndarray]:
    """dV' = dV − 2((dV·N + V·dN)·N + (V·N)·dN); dO' = dP (+ eps·dN for the hack's offset origin)."""
    vn = _dot(direction, normal)
    dvn = _dot(d_direction, normal[None]) + _dot(direction[None], d_normal)
    new_direction = d_direction - 2.0 * (dvn[:, :, None] * normal[None] + vn[None, :, None] * d_normal)
    new_origin = d_point if eps is None else d_point + eps * d_normal
    return new_origin, new_direction


def _mean_sign(c: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Mean of sign(sin πu) over [c − r, c + r], by docs/scene.md §13's three cases."""
    x0, x1 = c - r, c + r
    with np.errstate(invalid="ignore", divide="ignore"):
        fl = np.floor(x0)
        n = fl + 1.0
        sigma_fl = np.where(np.mod(fl, 2.0) == 0.0, 1.0, -1.0)  # sign on [⌊x₀⌋, ⌊x₀⌋ + 1]
        sigma_n = -sigma_fl  # sign on [n, n + 1]
        tri = lambda u: 1.0 - np.abs(np.mod(u, 2.0) - 1.0)  # noqa: E731  T(u) of §13
        s = np.where(x1 <= n, sigma_fl,
                     np.where(x1 <= n + 1.0, sigma_n * (c - n) / r, (tri(x1) - tri(x0)) / (2.0 * r)))
        return np.where(r < WIDE, s, 0.0)


def _tri(u: np.ndarray) -> np.ndarray:
    return 1.0 - np.abs(np.mod(u, 2.0) - 1.0)


def _tri_integral(u: np.ndarray) -> np.ndarray:
    """U(u) = ⌊u/2⌋ + U₀(u mod 2), U₀(w) = w²/2 (w ≤ 1), 2w − w²/2 − 1 (w > 1)."""
    w = np.mod(u, 2.0)
    return np.floor(u / 2.0) + np.where(w <= 1.0, w * w / 2.0, 2.0 * w - w * w / 2.0 - 1.0)


def _tri_mean(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """M(p, q): the mean of T over [min, max], by §13's three cases."""
    lo, hi = np.minimum(p, q), np.maximum(p, q)
    n = np.floor(lo) + 1.0
    tau = np.where(np.mod(n, 2.0) == 0.0, 1.0, -1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        one = _tri(n) + tau * ((hi - n) ** 2 + (n - lo) ** 2) / (2.0 * (hi - lo))
        more = (_tri_integral(hi) - _tri_integral(lo)) / (hi - lo)
    return np.where(hi <= n, _tri((lo + hi) / 2.0), np.where(hi <= n + 1.0, one, more))


def _parallelogram_mean(c_u, c_v, a_u, a_v, b_u, b_v, v_1, n_u):
    """(1/A)·∮ (T(u) − T(c_u))·sq(v) dv around k₁ … k₄, each edge in two pieces at v = m (§13)."""
    m = np.floor(v_1)
    mu = m - c_v
    sigma = np.where(np.mod(m, 2.0) == 0.0, 1.0, -1.0)
    lam = np.where(np.mod(np.floor(c_u), 2.0) == 0.0, 1.0, -1.0)
    t_c = _tri(c_u)
    corners = [(-(a_u + b_u) / 2, -(a_v + b_v) / 2), ((a_u - b_u) / 2, (a_v - b_v) / 2),
               ((a_u + b_u) / 2, (a_v + b_v) / 2), ((b_u - a_u) / 2, (b_v - a_v) / 2)]

    def piece(s_u, s_v, e_u, e_v):
        side = np.where((s_v + e_v) / 2 >= mu, sigma, -sigma)
        d = np.where(n_u == 0, lam * (s_u + e_u) / 2, _tri_mean(c_u + s_u, c_u + e_u) - t_c)
        return (e_v - s_v) * side * d

    total = np.zeros_like(c_u)
    for k in range(4):
        (p_u, p_v), (q_u, q_v) = corners[k], corners[(k + 1) % 4]
        cut = (p_v - mu) * (q_v - mu) < 0
        with np.errstate(invalid="ignore", divide="ignore"):
            f = np.where(cut, (mu - p_v) / (q_v - p_v), 1.0)
        m_u = p_u + f * (q_u - p_u)
        m_v = np.where(cut, mu, q_v)
        total = total + piece(p_u, p_v, m_u, m_v) + piece(m_u, m_v, q_u, q_v)
    with np.errstate(invalid="ignore", divide="ignore"):
        return total / (a_u * b_v - a_v * b_u)


def filtered_base(q_x: np.ndarray, q_y: np.ndarray, d_point: np.ndarray, h: float,
                  base: np.ndarray, reflected: bool = False) -> np.ndarray:
    """base̅ over the footprint {Q + J·(u, v) : |u|, |v| ≤ h/2}; `base` where it is flat.

    Primary hits (and reflected ones outside revision 2's cases): S_x·S_y over the bounding box.
    """
    r_x = h / 2 * (np.abs(d_point[0, :, 0]) + np.abs(d_point[1, :, 0]))
    r_y = h / 2 * (np.abs(d_point[0, :, 1]) + np.abs(d_point[1, :, 1]))
    mean = _mean_sign(q_x, r_x) * _mean_sign(q_y, r_y)
    if reflected:
        a_x, a_y = h * d_point[0, :, 0], h * d_point[0, :, 1]
        b_x, b_y = h * d_point[1, :, 0], h * d_point[1, :, 1]
        with np.errstate(invalid="ignore"):
            n_x = np.floor(q_x + r_x) - np.floor(q_x - r_x)
            n_y = np.floor(q_y + r_y) - np.floor(q_y - r_y)
            swap = n_y > n_x  # the cut axis v is x
            pick = lambda if_swap, if_not: np.where(swap, if_swap, if_not)  # noqa: E731
            c_u, c_v = pick(q_y, q_x), pick(q_x, q_y)
            a_u, a_v, b_u, b_v = pick(a_y, a_x), pick(a_x, a_y), pick(b_y, b_x), pick(b_x, b_y)
            n_u, n_v = pick(n_y, n_x), pick(n_x, n_y)
            v_1 = pick(q_x + r_x, q_y + r_y)
            exact = (r_x < WIDE) & (r_y < WIDE) & (n_v <= 1) & (a_u * b_v - a_v * b_u != 0)
        if exact.any():
            e = exact
            mean[e] = _parallelogram_mean(c_u[e], c_v[e], a_u[e], a_v[e], b_u[e], b_v[e], v_1[e], n_u[e])
    return np.where((r_x == 0) | (r_y == 0), base, LOW + (HIGH - LOW) * (1.0 + mean) / 2.0)
