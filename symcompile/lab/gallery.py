"""The gallery of docs/lab.md: the presets, the bounce depths, the self-tests and the raw assembly, as run.

Not a Cell of the chapter (so not part of `lab all`): it writes one labelled grid figure into
`docs/gallery/` and, with `--page docs/lab.md`, the page's section that shows it, with every panel's
numbers (NaN pixels, self-hits, its ledger against the oracle) measured in the same run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from symcompile import Scene, ledger, render, render_numeric
from symcompile.lab import figures
from symcompile.lab.acne import acne_mask
from symcompile.lab.common import PageContext, Result, format_table

DEFAULT_SIZE = 128
DEFAULT_OUT = "docs/gallery"
FIGURE = "gallery.png"


PRESETS = ("chapter4", "mirror", "moire")


def panels() -> list[tuple[str, str, Scene, str]]:
    """(row, panel title, scene, assembly), row by row."""
    rows = [("preset", f"preset {p}", Scene.preset(p), "regularized") for p in PRESETS]
    rows += [("depth", f"depth {d}", Scene(depth=d), "regularized") for d in (0, 1, 2)]
    rows += [("self-test", f"selftest {s}", Scene(selftest=s), "regularized") for s in ("strict", "hack", "none")]
    rows += [("raw assembly", f"raw, depth {d} (NaN = magenta)", Scene(depth=d), "raw") for d in (0, 1, 2)]
    return rows


def _changes(scene: Scene) -> str:
    """The scene's differences from the defaults, e.g. `krf=0.9, magnify=0.2`."""
    default = Scene()
    changed = [f"{name}={getattr(scene, name)}" for name in scene.__dataclass_fields__
               if getattr(scene, name) != getattr(default, name)]
    return ", ".join(changed) or "defaults"


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    figures.require()
    layout = panels()
    fig, axes = figures.figure(
        f"Gallery — compiled kernel, {size}² per panel",
        "Row 1: the docs/scene.md §11 presets. Row 2: the default scene at bounce depth 0, 1, 2. Row 3: the three "
        "self-tests (none shows acne: reflected rays that re-hit their own sphere). Row 4: row 2 in the raw "
        "assembly (plain sqrt, chambers × indicators), NaN pixels painted magenta.",
        4, 3, panel=(2.6, 2.6))
    rows, numbers = [], {}
    for ax, (row, title, scene, assembly) in zip(axes.flat, layout):
        r = render(scene, size, size, assembly=assembly)
        nan = int(np.isnan(r.radiance).any(axis=-1).sum())
        entry = {"row": row, "scene": _changes(scene), "assembly": assembly, "nan_pixels": nan,
                 "self_hit_pixels": int(acne_mask(r).sum())}
        if assembly == "regularized":  # the raw assembly's NaNs would make the ledger NaN by design
            led = ledger(r, render_numeric(scene, size, size))
            entry |= {"interior_max": led.interior_max, "flips": led.flips}
        numbers[title] = entry
        rows.append([row, title, entry["scene"], nan, entry["self_hit_pixels"],
                     entry.get("interior_max", "—"), entry.get("flips", "—")])
        figures.show_image(ax, r.image, scene, title)
    figure = figures.save(fig, out / FIGURE)
    checked = {t: e for t, e in numbers.items() if "interior_max" in e}
    worst = max(e["interior_max"] for e in checked.values())
    flipped = [f"{t} ({e['flips']})" for t, e in checked.items() if e["flips"]]
    findings = [
        f"Regularized panels against the oracle at {size}²: worst interior max |ΔI| {worst:.2e}; branch flips "
        + (f"only in {', '.join(flipped)}." if flipped else "none."),
        "The raw assembly leaves " + ", ".join(f"{e['nan_pixels']} of {size * size} pixels NaN at "
                                               + t.removeprefix("raw, ").split(" (")[0]
                                               for t, e in numbers.items() if e["assembly"] == "raw") + ".",
        "selftest none: {} pixels re-hit their own sphere (strict {}, hack {}).".format(
            *(numbers[f"selftest {s}"]["self_hit_pixels"] for s in ("none", "strict", "hack"))),
    ]
    headers = ["row", "panel", "scene (changes from the defaults)", "NaN px", "self-hit px", "interior max ΔI",
               "flips"]
    result = Result("gallery", f"Gallery ({size}² per panel)", headers, rows, numbers, [figure], findings)

    def page_block(context: PageContext) -> str:
        lines = [f"![gallery: presets, depths, self-tests, raw assembly]({context.figures}/{figure})", "",
                 f"Rendered by the compiled kernel ({context.machine}); each regularized panel is checked "
                 "against the oracle in the same run.", "", format_table(headers, rows), ""]
        return "\n".join(lines + [f"- {f}" for f in findings])

    result.blocks["gallery"] = page_block
    return result
