"""The boundary term of an antialiased pixel's derivative, by edge sampling on the k×k stratified grid.

A pixel of an spp = k² render is the mean of its k×k strata, the midpoint
rule for (1/A)∫ f over the pixel.  Where a chamber boundary crosses the pixel
f jumps, and moving the boundary changes the integral at the rate (Reynolds)

    d/dθ ∫ f  =  ∫ ∂f/∂θ  +  ∮ (f₊ − f₋) · (∂g/∂θ) / |∇g| ds,

where g is the expression whose sign selects the chamber (g > 0 on the f₊
side), so that ∂g/∂θ / |∇g| is the speed at which the g > 0 side advances
along the normal — SPEC's v_n = −(∂g/∂θ)/|∇ₓg| with the normal pointing from
f₊ to f₋.  The interior part is the mean of the strata's tangents (`render.py`);
this module adds the line integral.  Coordinates are the fine grid's (u, v):
column and row indices made continuous, one unit per stratum, so that a
boundary's motion in the image includes the motion of the view itself (e,
R, magnify, cx, cy move every sample).

Design.
1. *Candidates.*  Adjacent strata (horizontal and vertical neighbours on the
   fine grid, plus each border stratum and the image edge half a stratum
   beyond it) whose chamber codes (pcode, rcode and the second bounce's
   r2code) differ bracket at least one boundary crossing of the segment
   between them.
2. *Atoms.*  The probe kernel evaluates, at both ends, every comparison the
   chamber selection is made of (its value g: a discriminant, t_A − t_B,
   1 − t_A against the floor, a shadow feeler's b₂² − a₂c₂, the checker's sine
   product, …, for every level).  Each atom whose truth differs between the
   ends has a zero or a jump on the segment.
3. *Crossing.*  A bracketing root finder (Illinois regula falsi with
   bisection steps) shrinks the bracket on that atom's g to 1e-13 of the
   segment.  It is a boundary of g only if g is small at *both* ends of the
   final bracket and its derivatives (step 5) are the same, finite and not
   zero in (u, v) at both: a value that merely jumps where another chamber
   boundary is (reflected-ray quantities at a primary silhouette, a checker
   value or a highlight's N·h that is 0 off its chamber) is refused there, so
   no boundary is counted twice.
4. *Jump.*  The probe kernel at ±1e-8 strata either side gives f₊ and f₋ and
   the codes; a crossing whose codes do not differ there moves no
   discontinuity of f (a highlight's cut-off, an unselected sphere) and adds
   nothing.
5. *Velocity.*  The velocity kernel gives ∂g/∂u, ∂g/∂v and ∂g/∂θ at the
   crossing, all from the same derivation as g (forward mode, compiled).
6. *Weight.*  Each scan line (a row of strata, or a column) stands for a
   strip one stratum wide.  A crossing of a row at angle contributes
   Δf·(∂g/∂θ)/|∂g/∂u|·1 to the strip's integral; a column's, with ∂g/∂v.
   Using both families and weighting each crossing by |n_u|/(|n_u| + |n_v|)
   (rows) or |n_v|/(|n_u| + |n_v|) (columns) keeps the estimate of ∮ unbiased
   and bounded for every direction of the boundary, and both weighted terms
   reduce to one formula:  Δf · (∂g/∂θ) / (|∂g/∂u| + |∂g/∂v|).  It goes to
   the pixel containing the crossing, divided by the pixel's area k².

What this does not see: a boundary that crosses a segment twice (a feature
thinner than a stratum, or a boundary that re-enters between two strata)
leaves equal codes at both ends and is missed; two atoms jumping together at
a point (a jump of less than 1e-8 of their scale) could be counted twice.
Both shrink as k grows.  At k = 1 there are no strata to bracket with: the
term is for spp > 1 only.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from symcompile.gradients.kernel import compiled
from symcompile.runtime.loop import Call
from symcompile.variant import Variant

SIDE_STEP = 1e-8  # strata either side of a crossing at which f₊ and f₋ are evaluated
BRACKET_TOLERANCE = 1e-13  # final bracket width, in units of the segment
CONTINUITY = 1e-8  # |g| at both bracket ends must be below this times max(|g(0)|, |g(1)|)
GRADIENT_CONTINUITY = 1e-6  # relative difference of dg/d(u, v, θ) across the final bracket
MAX_ITERATIONS = 100


@dataclasses.dataclass
class Boundary:
    """The boundary term (H, W, 3, k) and what it took to find it."""

    jacobian: np.ndarray
    candidates: int = 0  # segments whose end codes differ
    atoms_tried: int = 0  # (segment, atom) pairs root-found
    crossings: int = 0  # continuous zeros where f jumps: the ones that count
    jumps_refused: int = 0  # atoms whose sign change is a jump at another boundary
    unchanged: int = 0  # zeros where the codes do not change (no discontinuity of f)


class _Probe:
    """The probe kernels of one variant and parameter set, on one scene."""

    def __init__(self, variant: Variant, names: tuple[str, ...], values: dict[str, float], fine: tuple[int, int]):
        self.probe = compiled("probe", variant)
        self.velocity = compiled("velocity", variant, names)
        values = {**values, "fine_W": float(fine[0]), "fine_H": float(fine[1])}
        self.scalars = np.array([values[n] for n in self.probe.params])
        self.vscalars = np.array([values[n] for n in self.velocity.params])
        self.strict = np.array([s for _, s in self.probe.atoms], dtype=bool)
        self.k = len(names)

    def values(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Radiance (n, 3), codes (n, 3) and atoms' g (n, n_atoms) at the points."""
        n = len(u)
        u, v = np.ascontiguousarray(u, dtype=np.float64), np.ascontiguousarray(v, dtype=np.float64)
        rad, codes = np.empty((n, 3)), np.empty((n, 3), dtype=np.uint8)
        atoms = np.empty((n, len(self.strict)))
        if n:
            Call(self.probe.library, self.scalars, (u, v), (n, n), (rad, codes, atoms)).run(1, n, (0, 1, 0, n))
        return rad, codes, atoms

    def truth(self, g: np.ndarray, atom: np.ndarray | slice = slice(None)) -> np.ndarray:
        strict = self.strict[atom]
        return np.where(strict, g > 0, g >= 0)

    def gradient(self, u: np.ndarray, v: np.ndarray, atom: np.ndarray) -> np.ndarray:
        """dg/d(u, v, θ₁ … θ_k) of the given atom at each point: (n, 2 + k)."""
        n = len(u)
        out_g, out = np.empty(n), np.empty((n, 2 + self.k))
        arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in (u, v, atom)]
        if n:
            Call(self.velocity.library, self.vscalars, arrays, (n, n, n), (out_g, out)).run(1, n, (0, 1, 0, n))
        return out


def _candidates(codes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Segments (u0, v0) → (u1, v1) between strata of different codes, and from the border strata to the edge."""
    hf, wf = codes.shape[:2]
    starts, ends = [], []
    rows, cols = np.nonzero((codes[:, :-1] != codes[:, 1:]).any(-1))
    starts.append(np.stack([cols, rows], -1))
    ends.append(np.stack([cols + 1, rows], -1))
    rows, cols = np.nonzero((codes[:-1] != codes[1:]).any(-1))
    starts.append(np.stack([cols, rows], -1))
    ends.append(np.stack([cols, rows + 1], -1))
    start, end = (np.concatenate(x).astype(np.float64) for x in (starts, ends))
    # the half strata between the outermost samples and the image's edge
    j, i = np.arange(hf, dtype=np.float64), np.arange(wf, dtype=np.float64)
    edge_start = np.concatenate([np.stack([np.zeros(hf), j], -1), np.stack([np.full(hf, wf - 1.0), j], -1),
                                 np.stack([i, np.zeros(wf)], -1), np.stack([i, np.full(wf, hf - 1.0)], -1)])
    edge_end = np.concatenate([np.stack([np.full(hf, -0.5), j], -1), np.stack([np.full(hf, wf - 0.5), j], -1),
                               np.stack([i, np.full(wf, -0.5)], -1), np.stack([i, np.full(wf, hf - 0.5)], -1)])
    return start, end, edge_start, edge_end


def _bracket(probe: _Probe, p0: np.ndarray, d: np.ndarray, atom: np.ndarray, g0: np.ndarray, g1: np.ndarray):
    """Illinois regula falsi on g(p0 + s·d), s in [0, 1]; returns (s_lo, s_hi, g_lo, g_hi), lo at s = 0's truth."""
    lo, hi = np.zeros(len(atom)), np.ones(len(atom))
    g_lo, g_hi = g0.copy(), g1.copy()
    w_lo, w_hi = g0.copy(), g1.copy()  # the weights regula falsi interpolates with (halved when an end is kept)
    t_lo = probe.truth(g0, atom)
    last_side = np.zeros(len(atom), dtype=np.int8)
    active = np.ones(len(atom), dtype=bool)
    width_then = np.ones(len(atom))
    for it in range(MAX_ITERATIONS):
        active &= (hi - lo) > BRACKET_TOLERANCE
        if not active.any():
            break
        idx = np.flatnonzero(active)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = lo[idx] - w_lo[idx] * (hi[idx] - lo[idx]) / (w_hi[idx] - w_lo[idx])
        if it % 4 == 3:  # every fourth step: bisect where the bracket has not halved meanwhile
            slow = (hi[idx] - lo[idx]) > 0.5 * width_then[idx]
            s = np.where(slow, 0.5 * (lo[idx] + hi[idx]), s)
            width_then[idx] = hi[idx] - lo[idx]
        bad = ~np.isfinite(s) | (s <= lo[idx]) | (s >= hi[idx])
        s = np.where(bad, 0.5 * (lo[idx] + hi[idx]), s)
        pts = p0[idx] + s[:, None] * d[idx]
        _, _, atoms = probe.values(pts[:, 0], pts[:, 1])
        g = atoms[np.arange(len(idx)), atom[idx]]
        same_as_lo = probe.truth(g, atom[idx]) == t_lo[idx]
        for side, mask in ((1, same_as_lo), (2, ~same_as_lo)):
            k = idx[mask]
            if side == 1:
                lo[k], g_lo[k], w_lo[k] = s[mask], g[mask], g[mask]
                repeat = last_side[k] == 1
                w_hi[k[repeat]] *= 0.5
            else:
                hi[k], g_hi[k], w_hi[k] = s[mask], g[mask], g[mask]
                repeat = last_side[k] == 2
                w_lo[k[repeat]] *= 0.5
            last_side[k] = side
    return lo, hi, g_lo, g_hi


def term(variant: Variant, names: tuple[str, ...], values: dict[str, float], codes: np.ndarray,
         k: int) -> Boundary:
    """The boundary term of every pixel, from the fine grid's codes (Hf, Wf, 3) of a k×k supersampled render."""
    hf, wf = codes.shape[:2]
    height, width = hf // k, wf // k
    out = Boundary(np.zeros((height, width, 3, len(names))))
    probe = _Probe(variant, names, values, (wf, hf))
    start, end, edge_start, edge_end = _candidates(codes)
    _, edge_codes, _ = probe.values(edge_end[:, 0], edge_end[:, 1])
    si, sj = edge_start[:, 0].astype(np.intp), edge_start[:, 1].astype(np.intp)
    differ = (edge_codes != codes[sj, si]).any(-1)
    start, end = np.concatenate([start, edge_start[differ]]), np.concatenate([end, edge_end[differ]])
    # both ends through the probe kernel: the atoms (and codes) as it computes them
    _, c0, a0 = probe.values(start[:, 0], start[:, 1])
    _, c1, a1 = probe.values(end[:, 0], end[:, 1])
    keep = (c0 != c1).any(-1)
    out.candidates = int(keep.sum())
    seg, atom = np.nonzero(probe.truth(a0[keep]) != probe.truth(a1[keep]))
    seg = np.flatnonzero(keep)[seg]
    out.atoms_tried = len(seg)
    if not len(seg):
        return out
    p0, d = start[seg], end[seg] - start[seg]
    g0, g1 = a0[seg, atom], a1[seg, atom]
    lo, hi, g_lo, g_hi = _bracket(probe, p0, d, atom, g0, g1)
    # a zero of g, not a jump: g small at both ends of the final bracket, and dg/d(u, v, θ) the same
    # (finite, not zero in (u, v)) at both — a value that is 0 off its chamber, or whose derivative
    # changes there, is moved by another boundary, which is counted through its own atom
    scale = np.maximum(np.abs(g0), np.abs(g1))
    small = np.maximum(np.abs(g_lo), np.abs(g_hi)) <= CONTINUITY * scale
    at_lo, at_hi = p0 + lo[:, None] * d, p0 + hi[:, None] * d
    grad_lo = probe.gradient(at_lo[:, 0], at_lo[:, 1], atom.astype(np.float64))
    grad_hi = probe.gradient(at_hi[:, 0], at_hi[:, 1], atom.astype(np.float64))
    size = np.maximum(np.abs(grad_lo).max(-1), np.abs(grad_hi).max(-1))
    with np.errstate(invalid="ignore"):
        smooth = (np.isfinite(grad_lo).all(-1) & np.isfinite(grad_hi).all(-1)
                  & (np.abs(grad_lo - grad_hi).max(-1) <= GRADIENT_CONTINUITY * size)
                  & (np.abs(grad_lo[:, :2]).sum(-1) > 0))
    zero = small & smooth
    out.jumps_refused = int((~zero).sum())
    p0, d, atom, lo, hi = p0[zero], d[zero], atom[zero], lo[zero], hi[zero]
    grad = 0.5 * (grad_lo[zero] + grad_hi[zero])
    length = np.hypot(d[:, 0], d[:, 1])
    step = SIDE_STEP / length
    below, above = p0 + (lo - step)[:, None] * d, p0 + (hi + step)[:, None] * d
    f_lo, c_lo, a_lo = probe.values(below[:, 0], below[:, 1])
    f_hi, c_hi, a_hi = probe.values(above[:, 0], above[:, 1])
    rows = np.arange(len(atom))
    jump = (c_lo != c_hi).any(-1) & (probe.truth(a_lo[rows, atom], atom) != probe.truth(a_hi[rows, atom], atom))
    out.unchanged = int((~jump).sum())
    rows, atom, grad = rows[jump], atom[jump], grad[jump]
    positive_hi = a_hi[rows, atom] > a_lo[rows, atom]  # the g > 0 side is the high end
    delta_f = np.where(positive_hi[:, None], f_hi[rows] - f_lo[rows], f_lo[rows] - f_hi[rows])
    at = p0[jump] + (0.5 * (lo + hi))[jump][:, None] * d[jump]
    weight = grad[:, 2:] / (np.abs(grad[:, 0]) + np.abs(grad[:, 1]))[:, None]
    contribution = delta_f[:, :, None] * weight[:, None, :] / (k * k)
    pu = np.clip(np.floor((at[:, 0] + 0.5) / k).astype(np.intp), 0, width - 1)
    pv = np.clip(np.floor((at[:, 1] + 0.5) / k).astype(np.intp), 0, height - 1)
    np.add.at(out.jacobian, (pv, pu), contribution)
    out.crossings = len(atom)
    return out
