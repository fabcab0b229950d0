"""Where the box filter's error is (docs/scene.md §13, issue 26's bar): edge pixels, what a pixel sees, footprints.

    python benchmarks/box_breakdown.py [--size 256] [--preset moire] [--sub 16] [--out FILE.md]

1. Every row (point and box, spp 1/4/16/64, compiled kernels) against an unfiltered spp-256 reference:
   the RMS, and its split into pixels next to a chamber edge (`symcompile.lab.box_filter.edge_pixels`)
   and the rest — each part as its share on the whole image's scale (parts add in squares) and as the
   RMS over its own pixels — and the non-edge share split by what the pixel sees (the reference's
   pcode/rcode surfaces).
2. Footprints at spp 1, all in the numpy oracle with lighting at the pixel centre and only the floor's
   `base` changed: the point sample; §13's box (the oracle's own); the box of equal second moments;
   the exact mean over the linearised parallelogram (Green's theorem, closed form per edge piece); and
   the exact pixel preimage, non-linearised: the mean of the point `base` over the pixel's sub×sub
   strata (the reference's grid at sub = 16) whose chain of surfaces is the centre's.
Analysis only: the numbers are this machine's; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path

import numpy as np

import symcompile
from symcompile.lab.box_filter import edge_pixels
from symcompile.oracle import box as obox
from symcompile.oracle import numeric
from symcompile.scene import write_atomic

LOW, HIGH = 0.15, 0.85
SURF = {0: "sky", 1: "A", 2: "B", 3: "floor"}


def classes(pcode: np.ndarray, rcode: np.ndarray) -> np.ndarray:
    """A label per pixel: what the primary ray hits, and what its reflection hits."""
    p, r = pcode & 3, rcode & 3
    out = np.empty(p.shape, dtype=object)
    for pv in range(4):
        for rv in range(4):
            out[(p == pv) & (r == rv)] = SURF[pv] if pv == 0 else f"{SURF[pv]} → {SURF[rv]}"
    return out


def split(image: np.ndarray, ref: np.ndarray, edge: np.ndarray, label: np.ndarray) -> dict:
    sq = ((image - ref) ** 2).mean(axis=-1)
    n = sq.size
    out = {"rms": np.sqrt(sq.mean()), "edge_share": np.sqrt(sq[edge].sum() / n),
           "rest_share": np.sqrt(sq[~edge].sum() / n), "edge_rms": np.sqrt(sq[edge].mean()),
           "rest_rms": np.sqrt(sq[~edge].mean()), "by_class": {}}
    for c in sorted(set(label[~edge].ravel())):
        m = (~edge) & (label == c)
        out["by_class"][c] = (int(m.sum()), np.sqrt(sq[m].sum() / n))
    return out


# --- footprints -------------------------------------------------------------------------------------------


def tri(u):
    return 1.0 - np.abs(np.mod(u, 2.0) - 1.0)


def tri_integral(u):
    """U(u) = ∫₀ᵘ T: 1 per period of 2, and u²/2 or 2m − m²/2 − 1 within it (m = u mod 2)."""
    m = np.mod(u, 2.0)
    return (u - m) / 2.0 + np.where(m <= 1.0, m * m / 2.0, 2.0 * m - m * m / 2.0 - 1.0)


def tri_mean(a, b):
    """Mean of T over [a, b] (either order): T at the midpoint where no integer lies between."""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    with np.errstate(invalid="ignore", divide="ignore"):
        far = (tri_integral(hi) - tri_integral(lo)) / (hi - lo)
    return np.where(np.floor(lo) == np.floor(hi), tri((lo + hi) / 2.0), np.where(hi > lo, far, tri(lo)))


def parallelogram_mean(qx, qy, j, h, max_pieces=400):
    """Exact mean of sq(x)·sq(y) over {Q + J·(u, v) : |u|, |v| ≤ h/2}: ∮ T(x)·sq(y) dy / area.

    `j` is (2, n, 3): j[0] = ∂P/∂x, j[1] = ∂P/∂y.  Each edge is cut where y crosses an integer; on
    each piece sq(y) is constant and ∫ T(x(y)) dy = Δy · (mean of T over the piece's x-range).
    Footprints crossing more than `max_pieces` integers in y along an edge get mean 0 (|mean| ≲ 1/pieces).
    """
    a = np.stack([j[0, :, 0], j[0, :, 1]], axis=1) * h
    b = np.stack([j[1, :, 0], j[1, :, 1]], axis=1) * h
    c = np.stack([qx, qy], axis=1)
    corners = [c - a / 2 - b / 2, c + a / 2 - b / 2, c + a / 2 + b / 2, c - a / 2 + b / 2]
    area = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]  # signed: the corners' order's orientation
    total = np.zeros(len(qx))
    too_big = np.zeros(len(qx), dtype=bool)
    for k in range(4):
        p0, p1 = corners[k], corners[(k + 1) % 4]
        y0, y1 = p0[:, 1], p1[:, 1]
        lo, hi = np.minimum(y0, y1), np.maximum(y0, y1)
        count = np.floor(hi) - np.floor(lo)  # integers crossed
        too_big |= count > max_pieces
        with np.errstate(invalid="ignore", divide="ignore"):
            slope = np.where(hi > lo, (p1[:, 0] - p0[:, 0]) / (y1 - y0), 0.0)
        sign = np.where(y1 >= y0, 1.0, -1.0)
        x_at = lambda y, p0=p0, slope=slope, y0=y0: p0[:, 0] + slope * (y - y0)  # noqa: E731
        kmax = int(min(max_pieces, np.nanmax(np.where(too_big, 0, count)))) if len(qx) else 0
        edges_y = [lo]
        for i in range(1, kmax + 1):
            edges_y.append(np.where(i <= count, np.floor(lo) + i, hi))
        edges_y.append(hi)
        for ya, yb in zip(edges_y, edges_y[1:]):
            dy = yb - ya
            live = dy > 0
            sq_y = np.where(np.mod(np.floor((ya + yb) / 2.0), 2.0) == 0.0, 1.0, -1.0)
            piece = np.where(live, dy * sq_y * tri_mean(x_at(ya), x_at(yb)), 0.0)
            total += sign * piece
    # Green: ∬ sq(x)·sq(y) dA = ∮ T(x)·sq(y) dy as T' = sq; the corners' order and `area` share a sign
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / area
    return np.where(too_big, 0.0, mean), too_big


def second_moment_base(qx, qy, j, h, base):
    r_x = h / 2 * np.hypot(j[0, :, 0], j[1, :, 0])
    r_y = h / 2 * np.hypot(j[0, :, 1], j[1, :, 1])
    mean = LOW + (HIGH - LOW) * (1 + obox._mean_sign(qx, r_x) * obox._mean_sign(qy, r_y)) / 2
    return np.where((r_x == 0) | (r_y == 0), base, mean)


def parallelogram_base(qx, qy, j, h, base, max_pieces=400, fallback=None):
    """Exact over the parallelogram, cut along the axis whose edges cross fewer integers (x, y swap:
    the checker is symmetric); beyond `max_pieces` crossings per edge, `fallback` (or mean 0)."""
    swap = _crossings(qy, j, h, 1) > _crossings(qx, j, h, 0)
    jj = j.copy()
    jj[:, swap, 0], jj[:, swap, 1] = j[:, swap, 1], j[:, swap, 0]
    mean, too_big = parallelogram_mean(np.where(swap, qy, qx), np.where(swap, qx, qy), jj, h, max_pieces)
    out = LOW + (HIGH - LOW) * (1 + mean) / 2
    return out if fallback is None else np.where(too_big, fallback(qx, qy, j, h, base), out)


def _crossings(c, j, h, axis):
    corners = [c + h * (sa * j[0, :, axis] + sb * j[1, :, axis]) / 2
               for sa, sb in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    pairs = [(corners[e], corners[(e + 1) % 4]) for e in range(4)]
    return np.max([np.floor(np.maximum(p, q)) - np.floor(np.minimum(p, q)) for p, q in pairs], axis=0)


class Override:
    """obox.filtered_base replaced, call by call (level 0 then level 1 of the one chunk)."""

    def __init__(self, fn):
        self.fn, self.calls = fn, 0

    def __call__(self, qx, qy, j, h, base, reflected=False):
        level, self.calls = self.calls, self.calls + 1
        return self.fn(level, qx, qy, j, h, base)


def oracle_centres(g, w, h, fn):
    """The oracle at pixel centres, one chunk, with the floor's base from fn(level, qx, qy, J, h, base)."""
    half = 1.25 * g.scene.e * g.scene.R / np.sqrt(g.scene.e ** 2 - g.scene.R ** 2) * g.scene.magnify
    side = 2.0 * half / min(w, h)
    x, y = numeric._samples(g.scene, w, h, 1, 0, w * h)
    original = obox.filtered_base
    obox.filtered_base = Override(fn) if fn is not None else original
    try:
        rad, pc, rc, _ = numeric._render_chunk(g, x, y, side)
    finally:
        obox.filtered_base = original
    return np.clip(rad.reshape(h, w, 3), 0, 1), pc.reshape(h, w), rc.reshape(h, w)


def chains(g, x, y):
    """Per sample: surf at level 0 and 1 (−1: none) and the point base there (NaN off the floor)."""
    n = len(x)
    l0 = numeric._primary(g, x, y)
    l1 = numeric._bounce(g, l0)
    s = np.full((2, n), -1, dtype=np.int8)
    b = np.full((2, n), np.nan)
    s[0, l0.alive] = l0.surf
    i1 = l0.alive[l1.alive]
    s[1, i1] = l1.surf
    for lvl, idx in ((l0, l0.alive), (l1, i1)):
        k = 0 if lvl is l0 else 1
        chk = np.sin(np.pi * lvl.point[:, 0]) * np.sin(np.pi * lvl.point[:, 1])
        b[k, idx] = np.where(lvl.surf == 2, np.where(chk < 0, LOW, HIGH), np.nan)
    return s, b


def preimage_bases(g, w, h, sub):
    """Mean point base over each pixel's sub×sub strata whose surfaces match the centre's, per level."""
    xc, yc = numeric._samples(g.scene, w, h, 1, 0, w * h)
    s_c, _ = chains(g, xc, yc)
    out = np.full((2, w * h), np.nan)
    step = max(1, 1_000_000 // (sub * sub))
    for p0 in range(0, w * h, step):
        p1 = min(p0 + step, w * h)
        x, y = numeric._samples(g.scene, w, h, sub, p0, p1)
        s, b = chains(g, x, y)
        s = s.reshape(2, p1 - p0, sub * sub)
        b = b.reshape(2, p1 - p0, sub * sub)
        same = (s[0] == s_c[0, p0:p1, None]) & (s[1] == s_c[1, p0:p1, None])
        for k in (0, 1):
            ok = same & (s[k] == 2)
            with np.errstate(invalid="ignore"):
                out[k, p0:p1] = np.where(ok, b[k], 0.0).sum(axis=1) / ok.sum(axis=1)
    return s_c, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--preset", default="moire")
    parser.add_argument("--sub", type=int, default=16)
    parser.add_argument("--spps", default="1,4,16,64")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    n = args.size
    scene = symcompile.Scene.preset(args.preset)
    reference = symcompile.render(scene, n, n, spp=256)
    ref = reference.image
    edge = edge_pixels(reference.pcode, reference.rcode)
    label = classes(reference.pcode, reference.rcode)
    lines = [f"# Box filter error breakdown (benchmarks/box_breakdown.py): {args.preset} {n}², reference unfiltered "
             f"spp 256", "", f"{platform.python_version()}, numpy {np.__version__}; {int(edge.sum())} of {n * n} "
             "pixels next to a chamber edge. Shares add in squares to the RMS (each is sqrt(Σ sq over its pixels / "
             "all pixels)); 'RMS over them' is over the part's own pixels.", ""]
    rows = []
    results = {}
    for filt in (None, "box"):
        for spp in (int(s) for s in args.spps.split(",")):
            r = symcompile.render(scene, n, n, spp=spp, filter=filt)
            results[(filt or "point", spp)] = split(r.image, ref, edge, label)
    g = numeric.geometry_of(scene)
    original_box = obox.filtered_base

    def fixed(table):
        return lambda level, qx, qy, j, h, base: np.where(np.isnan(table[level][pix[level]]), base,
                                                          table[level][pix[level]])

    _, pc, rc = oracle_centres(g, n, n, None)
    s_c, pre = preimage_bases(g, n, n, args.sub)
    pix = [np.flatnonzero(s_c[0] == 2), np.flatnonzero((s_c[0] >= 0) & (s_c[1] == 2))]
    variants = {
        "oracle point": lambda level, qx, qy, j, h, base: base,
        "oracle §13 box (revision 1)": lambda level, qx, qy, j, h, base: original_box(qx, qy, j, h, base),
        "oracle §13 revision 2": None,
        "oracle second-moment box": lambda level, qx, qy, j, h, base: second_moment_base(qx, qy, j, h, base),
        "oracle exact parallelogram": lambda level, qx, qy, j, h, base: parallelogram_base(qx, qy, j, h, base),
        **{f"oracle parallelogram, ≤{k} crossings per edge, else {fb}": (
            lambda level, qx, qy, j, h, base, k=k, f=f: parallelogram_base(qx, qy, j, h, base, k, f))
           for k in (0, 1, 2, 4) for fb, f in (("mean 0", None), ("second-moment box", second_moment_base),
                                               ("§13 box", obox.filtered_base))},
        f"oracle exact preimage ({args.sub}×{args.sub})": fixed(pre),
    }
    for name, fn in variants.items():
        img, _, _ = oracle_centres(g, n, n, fn)
        results[(name, 1)] = split(img, ref, edge, label)
    cls = sorted({c for v in results.values() for c in v["by_class"]})
    counts = {c: next(v["by_class"][c][0] for v in results.values() if c in v["by_class"]) for c in cls}
    lines += ["| render | spp | RMS | edge share | rest share | edge RMS over them | rest RMS over them | "
              + " | ".join(f"rest: {c} ({counts[c]} px)" for c in cls) + " |",
              "|---|---|---|---|---|---|---|" + "---|" * len(cls)]
    for (name, spp), v in results.items():
        row = [name, spp, v["rms"], v["edge_share"], v["rest_share"], v["edge_rms"], v["rest_rms"]]
        row += [v["by_class"].get(c, (0, 0.0))[1] for c in cls]
        rows.append(row)
        lines.append("| " + " | ".join(str(x) if not isinstance(x, float) else f"{x:.3g}" for x in row) + " |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        write_atomic(Path(args.out), text.encode())


if __name__ == "__main__":
    main()
