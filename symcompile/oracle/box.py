"""The box filter of docs/scene.md §13 in numpy, written from that page alone (no symbolic code).

A ray's differentials are (2, n, 3) arrays: index 0 for a step dx = 1 of the sample's image-plane x,
index 1 for dy = 1.  `hit_differentials` and `reflect_differentials` follow §13's list, and
`filtered_base` its cases for S and its rules for flat and unbounded footprints.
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


def filtered_base(q_x: np.ndarray, q_y: np.ndarray, d_point: np.ndarray, h: float,
                  base: np.ndarray) -> np.ndarray:
    """base̅ over the bounding box of the footprint {Q + J·(u, v) : |u|, |v| ≤ h/2}; `base` where it is flat."""
    r_x = h / 2 * (np.abs(d_point[0, :, 0]) + np.abs(d_point[1, :, 0]))
    r_y = h / 2 * (np.abs(d_point[0, :, 1]) + np.abs(d_point[1, :, 1]))
    mean = LOW + (HIGH - LOW) * (1.0 + _mean_sign(q_x, r_x) * _mean_sign(q_y, r_y)) / 2.0
    return np.where((r_x == 0) | (r_y == 0), base, mean)
