"""Cell 7b, Moiré: magnified windows, point-sampled vs stratified spp.

Two windows: SPEC's `moire` preset (the chapter's window), and a window on
sphere A's lower rim, where the floor's reflection is compressed into many
checker periods per pixel.  Both are measured; neither is assumed to alias.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from symcompile import Scene, render
from symcompile.images import save_png, side_by_side
from symcompile.lab.common import Result

DEFAULT_SIZE = 128
REFERENCE_SPP = 32 * 32
SPPS = (1, 4, 16, 64)
WINDOWS = {
    "moire preset": Scene.preset("moire"),
    "rim of A (magnify 0.2, centre (0, -1))": Scene.preset("moire").replace(magnify=0.2, center=(0.0, -1.0)),
}


def parity_edges(code: np.ndarray) -> int:
    """How often the reflected checker parity (rcode bit 4) changes between neighbours."""
    par = ((code >> 4) & 1).astype(int)
    return int(np.abs(np.diff(par, axis=0)).sum() + np.abs(np.diff(par, axis=1)).sum())


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    rows, numbers, figures = [], {"reference_spp": REFERENCE_SPP}, []
    for k, (label, scene) in enumerate(WINDOWS.items()):
        reference = render(scene, size, size, spp=REFERENCE_SPP)
        entry = {"reflected_floor_pixels": int(((reference.rcode & 3) == 3).sum()),
                 "parity_edges": parity_edges(reference.rcode)}
        panels = []
        for spp in SPPS:
            r = render(scene, size, size, spp=spp)
            err = r.radiance - reference.radiance
            rms, worst = float(np.sqrt(np.mean(err**2))), float(np.abs(err).max())
            entry[f"spp{spp}"] = {"rms": rms, "max": worst, "seconds": r.seconds}
            rows.append([label, spp, rms, worst, r.seconds])
            panels.append(r.image)
        numbers[label] = entry
        name = f"moire_{k}.png"
        save_png(out / name, side_by_side(*panels, reference.image))
        figures.append(name)
    findings = []
    for label, entry in numbers.items():
        if label == "reference_spp":
            continue
        e1, e16 = entry["spp1"]["rms"], entry["spp16"]["rms"]
        findings.append(f"{label}: {entry['reflected_floor_pixels']} pixels see the floor's reflection "
                        f"({entry['parity_edges']} checker edges between neighbours); RMS error vs the "
                        f"{REFERENCE_SPP}-sample reference {e1:.3g} at spp 1, {e16:.3g} at spp 16 "
                        f"({e1 / e16:.1f}x lower).")
    headers = ["window", "spp", "RMS error", "max error", "render s"]
    return Result("moire", f"Cell 7b — Moiré ({size}², reference spp {REFERENCE_SPP})", headers, rows,
                  numbers, figures, findings)
