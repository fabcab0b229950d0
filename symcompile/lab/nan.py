"""Cell 7a, the NaN pitfall: raw (Heaviside-multiplied) vs regularized assembly."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from symcompile import Scene, render
from symcompile.lab import figures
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
    out["image"], out["raw_image"], out["chamber"] = regular.image, raw.image, chamber
    return out


MAPS = ("mask", "image", "raw_image", "chamber")


def _figure(out: Path, size: int, c: dict, numbers: dict) -> str:
    scene = Scene()
    fig, axes = figures.figure(
        f"Cell 7a — the NaN pitfall ({size}², default scene)",
        "The regularized assembly, the raw one (plain sqrt, chambers multiplied by indicators; NaN pixels "
        "painted magenta), the raw NaNs keyed by the primary chamber they fall in, and the share of each "
        "chamber's pixels that raw assembly leaves NaN, per depth and model.", 1, 4, keys=5)
    figures.show_image(axes[0, 0], c["image"], scene, "regularized assembly")
    figures.show_image(axes[0, 1], c["raw_image"], scene, "raw assembly (NaN = magenta)")
    key = {k + 1: (f"NaN in {name}", figures.SURFACE_COLOURS[name]) for k, name in CHAMBERS.items()}
    figures.show_categories(axes[0, 2], np.where(c["raw"]["mask"], c["chamber"] + 1, 0),
                            {**key, 0: ("finite (dimmed render)", None)}, scene, "raw NaNs by primary chamber",
                            under=c["image"])
    ax = axes[0, 3]
    names, width = [n for n in CHAMBERS.values() if numbers["blinn/d1"]["pixels_per_chamber"][n]], 0.2
    for k, key_name in enumerate(numbers):
        per = numbers[key_name]
        share = [100 * per["raw"][n] / per["pixels_per_chamber"][n] for n in names]
        ax.bar(np.arange(len(names)) + (k - 1.5) * width, share, width, label=key_name)
    ax.set_xticks(np.arange(len(names)), [f"primary {n}" for n in names], fontsize=7)
    ax.set_ylabel("raw NaN pixels (% of the chamber)", fontsize=8)
    ax.set_title("raw NaN share per chamber", fontsize=9)
    # the bars reach 100 %: the legend sits in a band above them, where no bar can be
    ax.set_ylim(0, 145)
    ax.set_yticks(range(0, 101, 20))
    ax.legend(fontsize=7, title="model/depth", title_fontsize=7, loc="upper center", ncols=2)
    ax.tick_params(labelsize=7)
    return figures.save(fig, out / "nan.png")


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    figures.require()
    rows, numbers, default = [], {}, None
    for model, depth in (("blinn", 1), ("blinn", 0), ("blinn", 2), ("phong", 1)):
        c = census(Scene(model=model, depth=depth), size)
        key = f"{model}/d{depth}"
        numbers[key] = {k: {kk: vv for kk, vv in v.items() if kk != "mask"} if isinstance(v, dict) else None
                        for k, v in c.items() if k not in MAPS}
        for assembly in ("raw", "regularized"):
            a = c[assembly]
            rows.append([key, assembly, a["total"], *(a[CHAMBERS[k]] for k in CHAMBERS)])
        if key == "blinn/d1":
            default = c
    figure = _figure(out, size, default, numbers)
    d1 = numbers["blinn/d1"]
    findings = [f"raw assembly, default scene at {size}²: {d1['raw']['total']} of {size * size} pixels are NaN "
                f"(per primary chamber: " + ", ".join(f"{k} {d1['raw'][k]} of {d1['pixels_per_chamber'][k]}"
                                                    for k in CHAMBERS.values()) + f"); regularized: "
                f"{d1['regularized']['total']}."]
    headers = ["scene", "assembly", "NaN px", *(f"in {v}" for v in CHAMBERS.values())]
    return Result("nan", "Cell 7a — the NaN pitfall", headers, rows, numbers, [figure], findings)
