"""The box filter against supersampling (docs/scene.md §13): error against cost, with and without it.

On the `moire` preset (sphere A's rim mirroring the floor at grazing angles) and on the `mirror`
preset (the floor seen directly and in sphere B), each spp of 1, 4, 16 and 64 is rendered point-sampled
and box-filtered, and its RMS error measured against an unfiltered spp-256 reference.  The filter
replaces only the floor's albedo: the error left at chamber edges (silhouettes, shadows, where a
pixel's 3×3 neighbourhood in the reference's codes is not one chamber) is reported apart, since no
albedo filter reaches it; the rest (the shares add in squares to the RMS) is what the filter acts on.
Cost is the median of five one-thread renders' own seconds
(benchmarks/box_filter.py measures it interleaved).
"""

from __future__ import annotations

import statistics
from pathlib import Path

import numpy as np

from symcompile import Scene, render
from symcompile.lab import figures
from symcompile.lab.common import Result

DEFAULT_SIZE = 256
REFERENCE_SPP = 256
SPPS = (1, 4, 16, 64)
VIEWS = {"moire preset": Scene.preset("moire"), "mirror preset": Scene.preset("mirror")}
FILTERS = (None, "box")


def edge_pixels(pcode: np.ndarray, rcode: np.ndarray) -> np.ndarray:
    """Pixels whose 3×3 neighbourhood holds more than one surface or light state, primary or reflected
    (the codes' bits 0–3; bit 4, the checker's parity, is what the filter averages)."""
    code = (pcode & 15).astype(np.int32) * 16 + (rcode & 15)
    padded = np.pad(code, 1, mode="edge")
    h, w = code.shape
    edge = np.zeros(code.shape, dtype=bool)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            edge |= padded[dy:dy + h, dx:dx + w] != code
    return edge


def measure(scene: Scene, size: int, spps: tuple[int, ...] = SPPS, reference_spp: int = REFERENCE_SPP,
            repeats: int = 5) -> dict:
    """RMS error (whole image, and the part on edge pixels) and seconds of each (filter, spp)."""
    reference = render(scene, size, size, spp=reference_spp)
    edge = edge_pixels(reference.pcode, reference.rcode)
    ref = reference.image
    entry: dict = {"edge_pixels": int(edge.sum()), "pixels": size * size, "runs": {}}
    for filt in FILTERS:
        for spp in spps:
            # one thread: the cost of the work, not of how many helpers a busy machine lends
            renders = [render(scene, size, size, spp=spp, filter=filt, threads=1) for _ in range(repeats)]
            sq = ((renders[0].image - ref) ** 2).mean(axis=-1)
            entry["runs"][(filt or "none", spp)] = {
                "rms": float(np.sqrt(sq.mean())),
                "rms_from_edges": float(np.sqrt(sq[edge].sum() / sq.size)),  # the edges' share, same scale
                "rms_from_rest": float(np.sqrt(sq[~edge].sum() / sq.size)),  # the other pixels' share
                "seconds": statistics.median(r.seconds for r in renders),
            }
    return entry


def _figure(out: Path, size: int, measured: dict[str, dict], reference_spp: int) -> str:
    fig, axes = figures.figure(
        f"The box filter against supersampling ({size}²)",
        f"RMS error of the clipped image against an unfiltered spp-{reference_spp} reference, against the "
        f"render's time, for spp 1, 4, 16, 64, point-sampled and with the box filter (docs/scene.md §13). "
        f"Dotted: the part of the error on pixels next to a chamber edge, which no albedo filter reaches.",
        1, len(measured))
    for ax, (label, entry) in zip(axes[0], measured.items()):
        figures.log_axes(ax, label, "render time (s)", f"RMS error vs spp {reference_spp}")
        for filt, marker in (("none", "o-"), ("box", "s-")):
            runs = sorted((spp, r) for (f, spp), r in entry["runs"].items() if f == filt)
            ax.plot([r["seconds"] for _, r in runs], [r["rms"] for _, r in runs], marker,
                    label="point sample" if filt == "none" else "box filter")
            for spp, r in runs:
                ax.annotate(f"spp {spp}", (r["seconds"], r["rms"]), fontsize=6, xytext=(3, 3),
                            textcoords="offset points")
        runs = sorted((spp, r) for (f, spp), r in entry["runs"].items() if f == "box")
        ax.plot([r["seconds"] for _, r in runs], [r["rms_from_edges"] for _, r in runs], "k:",
                label="box filter: edge pixels' part")
        ax.legend(fontsize=7)
    return figures.save(fig, out / "box_filter.png")


def run(out: Path, size: int = DEFAULT_SIZE, spps: tuple[int, ...] = SPPS,
        reference_spp: int = REFERENCE_SPP) -> Result:
    figures.require()
    measured = {label: measure(scene, size, spps, reference_spp) for label, scene in VIEWS.items()}
    rows, numbers = [], {"size": size, "reference_spp": reference_spp}
    findings = []
    for label, entry in measured.items():
        numbers[label] = {"edge_pixels": entry["edge_pixels"],
                          "runs": {f"{f}_spp{spp}": r for (f, spp), r in entry["runs"].items()}}
        for spp in spps:
            point, box = entry["runs"][("none", spp)], entry["runs"][("box", spp)]
            rows.append([label, spp, point["rms"], box["rms"], point["rms_from_edges"], box["rms_from_edges"],
                         point["rms_from_rest"], box["rms_from_rest"], 1e3 * point["seconds"], 1e3 * box["seconds"]])
        runs = entry["runs"]
        box1, point1 = runs[("box", spps[0])], runs[("none", spps[0])]
        sentence = (f"{label}: box spp {spps[0]} RMS {box1['rms']:.3g} against point spp {spps[0]} "
                    f"{point1['rms']:.3g} at {box1['seconds'] / point1['seconds']:.2f}x its time (one thread)")
        for spp in spps[1:]:
            sentence += f"; point spp {spp} {runs[('none', spp)]['rms']:.3g}"
        sentence += (f". {entry['edge_pixels']} of {entry['pixels']} pixels lie next to a chamber edge; they "
                     f"alone make RMS {box1['rms_from_edges']:.3g} of the filtered spp-{spps[0]} error; on the others "
                     f"box spp {spps[0]} leaves {box1['rms_from_rest']:.3g}")
        if len(spps) > 2:
            sentence += f", point spp {spps[2]} {runs[('none', spps[2])]['rms_from_rest']:.3g}."
        findings.append(sentence)
    figure = _figure(out, size, measured, reference_spp)
    headers = ["view", "spp", "RMS point", "RMS box", "edge part, point", "edge part, box", "rest, point",
               "rest, box", "ms point", "ms box"]
    return Result("filter", f"The box filter against supersampling ({size}², reference spp {reference_spp})",
                  headers, rows, numbers, [figure], findings)
