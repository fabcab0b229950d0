"""Cell 7a, the NaN pitfall: raw (Heaviside-multiplied) vs regularized assembly."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from symcompile import Scene, render
from symcompile.images import save_png, side_by_side
from symcompile.lab.common import Result

DEFAULT_SIZE = 256
CHAMBERS = {0: "void", 1: "A", 2: "B", 3: "floor"}


def census(scene: Scene, n: int) -> dict:
    regular = render(scene, n, n)
    raw = render(scene, n, n, assembly="raw")
    chamber = regular.pcode & 3
    out = {}
    for name, r in (("raw", raw), ("regularized", regular)):
        nan = np.isnan(r.radiance).any(axis=-1)
        out[name] = {"total": int(nan.sum()), "mask": nan,
                     **{CHAMBERS[c]: int((nan & (chamber == c)).sum()) for c in CHAMBERS}}
    out["pixels_per_chamber"] = {CHAMBERS[c]: int((chamber == c).sum()) for c in CHAMBERS}
    out["image"] = regular.image
    return out


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    rows, numbers = [], {}
    for model, depth in (("blinn", 1), ("blinn", 0), ("blinn", 2), ("phong", 1)):
        c = census(Scene(model=model, depth=depth), size)
        key = f"{model}/d{depth}"
        numbers[key] = {k: {kk: vv for kk, vv in v.items() if kk != "mask"} if isinstance(v, dict) else None
                        for k, v in c.items() if k != "image"}
        for assembly in ("raw", "regularized"):
            a = c[assembly]
            rows.append([key, assembly, a["total"], *(a[CHAMBERS[k]] for k in CHAMBERS)])
        if key == "blinn/d1":
            save_png(out / "nan.png", side_by_side(c["image"], c["raw"]["mask"]))
    d1 = numbers["blinn/d1"]
    findings = [f"raw assembly, default scene at {size}²: {d1['raw']['total']} of {size * size} pixels are NaN "
                f"(per primary chamber: " + ", ".join(f"{k} {d1['raw'][k]} of {d1['pixels_per_chamber'][k]}"
                                                    for k in CHAMBERS.values()) + f"); regularized: "
                f"{d1['regularized']['total']}."]
    headers = ["scene", "assembly", "NaN px", *(f"in {v}" for v in CHAMBERS.values())]
    return Result("nan", "Cell 7a — the NaN pitfall", headers, rows, numbers, ["nan.png"], findings)
