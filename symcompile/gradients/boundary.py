"""The boundary term of an antialiased pixel's derivative, by edge sampling on the k×k stratified grid.

A pixel of an spp = k² render is the mean of its k×k strata, the midpoint
rule for (1/A)∫ f over the pixel.  Where a chamber boundary crosses the pixel
f jumps, and moving the boundary changes the integral at the rate (Reynolds)

    d/dθ ∫ f  =  ∫ ∂f/∂θ  +  ∮ (f₊ − f₋) · (∂g/∂θ) / |∇g| ds,

where g is the expression whose sign selects the chamber (g > 0 on the f₊
side), so that ∂g/∂θ / |∇g| is the speed at which the g > 0 side advances
along the normal — the scene specification's v_n = −(∂g/∂θ)/|∇ₓg| with the normal pointing from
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
   bisection steps) locates a zero of that atom's g on the segment, to
   |g| ≤ 1e-12 of its size at the ends.  The point counts as a boundary of g
   only if, 1e-9 strata either side of it, the atom's truth differs, g stays
   small (≤ 1e-6 of its size) and its derivatives (step 5) are the same,
   finite and not zero in (u, v): a value that merely jumps where another
   chamber boundary is (reflected-ray quantities at a primary silhouette, a
   checker value or a highlight's N·h that is 0 off its chamber) is refused
   there — a jump is never located, or not continuous — so that no boundary
   is counted twice.
4. *Jump.*  The probe kernel at the same two points gives f₊ and f₋ and
   the codes; a crossing whose codes do not differ there moves no
   discontinuity of f (a highlight's cut-off, an unselected sphere) and adds
   nothing.  Nor does one whose atom does not decide the code bits that
   change first (`cause`): the first level whose code differs, and there its
   surface selection, else the lit or checker bits that differ.  Every
   atom knows the bits it decides from the derivation's names (`p_L0_…`:
   the primary level's light-0 bit).  So a reflected ray's shadow feeler,
   which starts at the primary point when the reflected ray hits nothing and
   then crosses zero exactly at the primary shadow edge, is not counted a
   second time there.  (The same rule, applied to the codes at the
   segment's ends, picks the atoms worth a root search at all.)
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

An atom that depends on none of the chosen parameters (known from the
derivation) moves no boundary and is not searched; for albedos, colours, ka,
kd, ks and the shininess no boundary moves at all, and the term costs nothing.

What this does not see: a boundary that crosses a segment twice (a feature
thinner than a stratum, or a boundary that re-enters between two strata)
leaves equal codes at both ends and is missed; where one comparison has many
zeros in a segment (the checker compressed in a grazing reflection at A's
rim) the root finder may locate none within its iterations; two atoms
jumping together at a point (a jump of less than 1e-6 of their scale) could
be counted twice.  All of these shrink as k grows.  The per-pixel error falls
about as 1/k (a scan line's integral ends abruptly at the pixel's edges).  At
k = 1 there are no strata to bracket with: the term is for spp > 1 only.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from symcompile.gradients.kernels import compiled
from symcompile.runtime.calls import Call
from symcompile.variant import Variant

ZERO = 1e-12  # a zero is located when |g| <= ZERO · max(|g(0)|, |g(1)|)
SIDE_STEP = 1e-9  # strata either side of a located zero at which both sides are evaluated
CONTINUITY = 1e-6  # |g| on both sides must stay below this times max(|g(0)|, |g(1)|)
GRADIENT_CONTINUITY = 1e-6  # relative difference of dg/d(u, v, θ) between the two sides
MAX_ITERATIONS = 60  # of the root finder; a jump (no zero) is given up after them
BRACKET = 1e-12  # a bracket this narrow (in segments) is as far as the root finder goes
LEVELS = ("p", "r1", "r2")  # the derivation's tags, in the order of the codes (pcode, rcode, r2code)
FIELDS = ("surface", "lit0", "lit1", "checker")  # docs/scene.md §7's code bits 0-1, 2, 3, 4


@dataclasses.dataclass
class Boundary:
    """The boundary term (H, W, 3, k) and what it took to find it."""

    jacobian: np.ndarray
    candidates: int = 0  # segments whose end codes differ
    atoms_tried: int = 0  # (segment, atom) pairs root-found
    crossings: int = 0  # continuous zeros where f jumps: the ones that count
    jumps_refused: int = 0  # atoms whose sign change is a jump at another boundary
    unchanged: int = 0  # zeros where the codes do not change (no discontinuity of f)
    # per atom (its g as text): crossings counted, and the sum of their contributions over the image
    by_atom: dict[str, tuple[int, np.ndarray]] = dataclasses.field(default_factory=dict)


class _Probe:
    """The probe kernels of one variant and parameter set, on one scene."""

    def __init__(self, variant: Variant, names: tuple[str, ...], values: dict[str, float], fine: tuple[int, int]):
        self.probe = compiled("probe", variant)
        self.velocity = compiled("velocity", variant, names)
        values = {**values, "fine_W": float(fine[0]), "fine_H": float(fine[1])}
        self.scalars = np.array([values[n] for n in self.probe.params])
        self.vscalars = np.array([values[n] for n in self.velocity.params])
        self.strict = np.array([s for _, s, _, _ in self.probe.atoms], dtype=bool)
        # an atom that depends on none of the parameters moves no boundary: no root is sought for it
        self.moves = np.array([bool(deps & set(names)) for *_, deps in self.probe.atoms], dtype=bool)
        # origin[atom, level, field]: the code bits an atom's comparison decides (see `cause`)
        self.origin = np.zeros((len(self.strict), len(LEVELS), len(FIELDS)), dtype=bool)
        for a, (_, _, origins, _) in enumerate(self.probe.atoms):
            for item in origins:
                level, field = item.split(":")
                if field in FIELDS:
                    self.origin[a, LEVELS.index(level), FIELDS.index(field)] = True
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


def cause(c_lo: np.ndarray, c_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The level and code fields that a discontinuity between two points changes first.

    A change at a level changes every level after it (the reflected ray starts
    elsewhere), and a change of surface changes that level's lit and checker
    bits: the cause is the first level whose code differs, and there its
    surface if that differs, else the lit and checker bits that do.
    """
    differs = c_lo != c_hi
    level = np.argmax(differs, axis=-1)
    bits = np.bitwise_xor(c_lo, c_hi)[np.arange(len(level)), level]
    surface = (bits & 3) != 0
    fields = np.stack([surface, ~surface & ((bits & 4) != 0), ~surface & ((bits & 8) != 0),
                       ~surface & ((bits & 16) != 0)], axis=-1)
    return level, fields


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


def _root(probe: _Probe, p0: np.ndarray, d: np.ndarray, atom: np.ndarray, g0: np.ndarray, g1: np.ndarray):
    """Illinois regula falsi on g(p0 + s·d), s in [0, 1]: (s, located).

    A zero is located where |g(s)| <= ZERO · scale, or where the bracket is
    BRACKET wide with |g| small at both ends.  The bracket keeps the truth of
    the ends; an interpolated point that leaves it, or a bracket that failed
    to halve in three steps, gives way to bisection.  A jump of g (no zero)
    is never located; many zeros in one segment (the checker compressed in
    a grazing reflection) may not be either, within MAX_ITERATIONS.
    """
    n = len(atom)
    lo, hi = np.zeros(n), np.ones(n)
    w_lo, w_hi = g0.copy(), g1.copy()  # what regula falsi interpolates (an end kept twice is halved)
    v_lo, v_hi = np.abs(g0), np.abs(g1)  # |g| at the ends of the bracket
    t_lo = probe.truth(g0, atom)
    scale = np.maximum(v_lo, v_hi)
    best, located = np.full(n, 0.5), np.zeros(n, dtype=bool)
    last = np.zeros(n, dtype=np.int8)
    width_then = np.ones(n)
    active = np.ones(n, dtype=bool)
    for it in range(MAX_ITERATIONS):
        idx = np.flatnonzero(active)
        if not len(idx):
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            s = lo[idx] - w_lo[idx] * (hi[idx] - lo[idx]) / (w_hi[idx] - w_lo[idx])
        if it % 3 == 2:
            slow = (hi[idx] - lo[idx]) > 0.5 * width_then[idx]
            s = np.where(slow, 0.5 * (lo[idx] + hi[idx]), s)
            width_then[idx] = hi[idx] - lo[idx]
        s = np.where(~np.isfinite(s) | (s <= lo[idx]) | (s >= hi[idx]), 0.5 * (lo[idx] + hi[idx]), s)
        pts = p0[idx] + s[:, None] * d[idx]
        g = probe.values(pts[:, 0], pts[:, 1])[2][np.arange(len(idx)), atom[idx]]
        done = np.abs(g) <= ZERO * scale[idx]
        best[idx[done]], located[idx[done]] = s[done], True
        low = probe.truth(g, atom[idx]) == t_lo[idx]
        k = idx[low]
        lo[k], w_lo[k], v_lo[k] = s[low], g[low], np.abs(g[low])
        w_hi[k[last[k] == 1]] *= 0.5
        last[k] = 1
        k = idx[~low]
        hi[k], w_hi[k], v_hi[k] = s[~low], g[~low], np.abs(g[~low])
        w_lo[k[last[k] == 2]] *= 0.5
        last[k] = 2
        active[idx[done]] = False
        # a bracket that is down to rounding: a zero if g is small at both of its ends (a value
        # that cancels, b² − ac, may never get below ZERO · scale), else a jump
        tight = active & ((hi - lo) <= BRACKET)
        small = tight & (np.maximum(v_lo, v_hi) <= CONTINUITY * scale)
        best[small], located[small] = 0.5 * (lo[small] + hi[small]), True
        # a bracket 1e-4 wide across which g still changes by a hundredth of its size is a jump
        # (a smooth g would change by about 1e-4 of it): given up at once
        jump = active & ((hi - lo) <= 1e-4) & (np.maximum(v_lo, v_hi) > 1e-2 * scale)
        active &= ~(tight | jump)
    return best, located


def term(variant: Variant, names: tuple[str, ...], values: dict[str, float], codes: np.ndarray,
         k: int) -> Boundary:
    """The boundary term of every pixel, from the fine grid's codes (Hf, Wf, 3) of a k×k supersampled render."""
    hf, wf = codes.shape[:2]
    height, width = hf // k, wf // k
    out = Boundary(np.zeros((height, width, 3, len(names))))
    probe = _Probe(variant, names, values, (wf, hf))
    if not probe.moves.any():  # albedos, colours, ka, kd, ks, shin: no chamber boundary moves
        return out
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
    # only atoms that decide the change the ends show first can be its cause (see `cause`): this drops
    # the many atoms of later levels that jump with a primary boundary before any root is sought
    level, fields = cause(c0[keep], c1[keep])
    decides = (probe.origin[None, :, :, :] & fields[:, None, None, :]).any(-1)  # (segment, atom, level)
    decides = decides[np.arange(len(level)), :, level]
    seg, atom = np.nonzero((probe.truth(a0[keep]) != probe.truth(a1[keep])) & decides & probe.moves)
    seg = np.flatnonzero(keep)[seg]
    out.atoms_tried = len(seg)
    if not len(seg):
        return out
    p0, d = start[seg], end[seg] - start[seg]
    g0, g1 = a0[seg, atom], a1[seg, atom]
    at, located = _root(probe, p0, d, atom, g0, g1)
    scale = np.maximum(np.abs(g0), np.abs(g1))
    p0, d, atom, at, scale = p0[located], d[located], atom[located], at[located], scale[located]
    # both sides of the located zero: the codes, f₊ and f₋, and g's value and derivatives
    side = SIDE_STEP / np.hypot(d[:, 0], d[:, 1])
    below, above = p0 + (at - side)[:, None] * d, p0 + (at + side)[:, None] * d
    f_lo, c_lo, a_lo = probe.values(below[:, 0], below[:, 1])
    f_hi, c_hi, a_hi = probe.values(above[:, 0], above[:, 1])
    grad_lo = probe.gradient(below[:, 0], below[:, 1], atom.astype(np.float64))
    grad_hi = probe.gradient(above[:, 0], above[:, 1], atom.astype(np.float64))
    rows = np.arange(len(atom))
    g_lo, g_hi = a_lo[rows, atom], a_hi[rows, atom]
    # a zero of g, not a jump: g small on both sides and dg/d(u, v, θ) the same (finite, not zero in
    # (u, v)) on both — a value that is 0 off its chamber, or whose derivative changes there, is moved
    # by another boundary, which is counted through its own atom
    size = np.maximum(np.abs(grad_lo).max(-1), np.abs(grad_hi).max(-1))
    with np.errstate(invalid="ignore"):
        zero = ((probe.truth(g_lo, atom) != probe.truth(g_hi, atom))
                & (np.maximum(np.abs(g_lo), np.abs(g_hi)) <= CONTINUITY * scale)
                & np.isfinite(grad_lo).all(-1) & np.isfinite(grad_hi).all(-1)
                & (np.abs(grad_lo - grad_hi).max(-1) <= GRADIENT_CONTINUITY * size)
                & (np.abs(grad_lo[:, :2]).sum(-1) > 0))
    out.jumps_refused = int((~located).sum() + (~zero).sum())
    grad = 0.5 * (grad_lo + grad_hi)
    jump = zero & (c_lo != c_hi).any(-1)
    # the atom must decide what changes first: a reflected ray's shadow feeler that coincides with the
    # primary shadow edge (a ray that hits nothing starts and ends at the primary point) decides nothing
    level, fields = cause(c_lo, c_hi)
    jump &= (probe.origin[atom, level] & fields).any(-1)
    out.unchanged = int((zero & ~jump).sum())
    rows, atom, grad = rows[jump], atom[jump], grad[jump]
    positive_hi = g_hi[rows] > g_lo[rows]  # the g > 0 side is the high end
    delta_f = np.where(positive_hi[:, None], f_hi[rows] - f_lo[rows], f_lo[rows] - f_hi[rows])
    at = p0[jump] + at[jump][:, None] * d[jump]
    weight = grad[:, 2:] / (np.abs(grad[:, 0]) + np.abs(grad[:, 1]))[:, None]
    contribution = delta_f[:, :, None] * weight[:, None, :] / (k * k)
    pu = np.clip(np.floor((at[:, 0] + 0.5) / k).astype(np.intp), 0, width - 1)
    pv = np.clip(np.floor((at[:, 1] + 0.5) / k).astype(np.intp), 0, height - 1)
    np.add.at(out.jacobian, (pv, pu), contribution)
    out.crossings = len(atom)
    for a in np.unique(atom):
        mine = atom == a
        out.by_atom[probe.probe.atoms[a][0]] = (int(mine.sum()), contribution[mine].sum(axis=0))
    return out
