"""Cell 7b, Moiré: docs/scene.md §11's `moire` window, point-sampled vs stratified spp.

The preset looks at sphere A's rim, where A mirrors the floor at grazing angles and the reflected
checker compresses into many periods per pixel: one sample per pixel aliases.  The error of each spp
is measured against a 32×32-sample reference.  The window the preset used before (magnify 0.04,
krA 0.15, below A's centre) is measured beside it as the control: no reflected checker, nothing to
alias.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from symcompile import Scene, render
from symcompile.lab import figures
from symcompile.lab.common import Result
from symcompile.scene import unmagnified_half

DEFAULT_SIZE = 256  # docs/scene.md §11 states its measurement at 256²
REFERENCE_SPP = 32 * 32
SPPS = (1, 4, 16, 64, 256)
PRESET = "moire preset"
CONTROL = "control: earlier window (magnify 0.04, krA 0.15)"
WINDOWS = {
    PRESET: Scene.preset("moire"),
    CONTROL: Scene(krf=0.9, magnify=0.04, center=(0.0, -0.55 * unmagnified_half(1.0, 4.0))),
}


def parity_edges(code: np.ndarray) -> int:
    """How often the reflected checker parity (rcode bit 4) changes between neighbours."""
    par = ((code >> 4) & 1).astype(int)
    return int(np.abs(np.diff(par, axis=0)).sum() + np.abs(np.diff(par, axis=1)).sum())


def rms(a: np.ndarray, b: np.ndarray) -> float:
    """Root mean square of the radiance difference over every pixel and channel."""
    return float(np.sqrt(np.mean((a - b) ** 2)))


def measure(scene: Scene, size: int, spps: tuple[int, ...] = SPPS, reference_spp: int = REFERENCE_SPP) -> dict:
    """RMS and max error of each spp against the reference, and the renders (for the figure)."""
    reference = render(scene, size, size, spp=reference_spp)
    entry = {"reflected_floor_pixels": int(((reference.rcode & 3) == 3).sum()),
             "parity_edges": parity_edges(reference.rcode), "renders": {}, "reference": reference}
    for spp in spps:
        r = render(scene, size, size, spp=spp)
        err = r.radiance - reference.radiance
        entry[f"spp{spp}"] = {"rms": rms(r.radiance, reference.radiance), "max": float(np.abs(err).max()),
                              "seconds": r.seconds}
        entry["renders"][spp] = r
    if 1 in spps and 64 in spps:  # docs/scene.md §11's own measure: spp 1 against spp 64
        entry["rms_spp1_vs_spp64"] = rms(entry["renders"][1].radiance, entry["renders"][64].radiance)
    return entry


def _figure(out: Path, size: int, measured: dict[str, dict]) -> str:
    scene, m = WINDOWS[PRESET], measured[PRESET]
    ref = m["reference"]
    fig, axes = figures.figure(
        f"Cell 7b — Moiré on the `moire` preset ({size}²)",
        f"Top: the preset's window on sphere A's rim at 1 and 16 stratified samples per pixel, and the "
        f"{REFERENCE_SPP}-sample reference. Bottom: per-pixel max over RGB of |render − reference|, and "
        f"the RMS error against spp for the preset and for the control window (the preset's earlier "
        f"window, which sees no reflected checker).", 2, 3)
    for ax, spp in zip(axes[0], (1, 16)):
        figures.show_image(ax, m["renders"][spp].image, scene, f"spp {spp}")
    figures.show_image(axes[0, 2], ref.image, scene, f"reference, spp {REFERENCE_SPP}")
    for ax, spp in zip(axes[1], (1, 16)):
        err = np.abs(m["renders"][spp].radiance - ref.radiance).max(-1)
        figures.show_map(fig, ax, err, scene, f"|spp {spp} − reference|", "max |ΔI| over RGB",
                         log=True, vmin=1e-4, vmax=1.0)  # one scale for both maps
    ax = axes[1, 2]
    figures.log_axes(ax, "RMS error vs spp", "spp (stratified k×k)", "RMS |ΔI| vs reference")
    for (label, entry), marker in zip(measured.items(), ("o-", "s--")):
        spps = [s for s in SPPS if f"spp{s}" in entry]
        ax.plot(spps, [entry[f"spp{s}"]["rms"] for s in spps], marker, label=label.split(":")[0])
    ax.legend(fontsize=7)
    return figures.save(fig, out / "moire.png")


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    figures.require()
    rows, numbers = [], {"reference_spp": REFERENCE_SPP, "size": size}
    measured = {label: measure(scene, size) for label, scene in WINDOWS.items()}
    for label, entry in measured.items():
        numbers[label] = {k: v for k, v in entry.items() if k not in ("renders", "reference")}
        for spp in SPPS:
            e = entry[f"spp{spp}"]
            rows.append([label, spp, e["rms"], e["max"], e["seconds"]])
    figure = _figure(out, size, measured)
    findings = []
    for label, entry in numbers.items():
        if not isinstance(entry, dict):
            continue
        e1, e16 = entry["spp1"]["rms"], entry["spp16"]["rms"]
        findings.append(f"{label}: {entry['reflected_floor_pixels']} pixels see the floor's reflection "
                        f"({entry['parity_edges']} checker edges between neighbours); RMS error vs the "
                        f"{REFERENCE_SPP}-sample reference {e1:.3g} at spp 1, {e16:.3g} at spp 16 "
                        f"({e1 / e16:.1f}x lower); RMS |spp 1 − spp 64| = {entry['rms_spp1_vs_spp64']:.3g}.")
    headers = ["window", "spp", "RMS error", "max error", "render s"]
    return Result("moire", f"Cell 7b — Moiré ({size}², reference spp {REFERENCE_SPP})", headers, rows,
                  numbers, [figure], findings)
