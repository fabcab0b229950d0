"""Cell 5, the mirror flip (docs/scene.md §10): the floor's reflection is the mirrored scene.

The mirrored scene (centres and lights z → −z, no floor) breaks docs/scene.md §2 on
purpose, so it is rendered through the internal paths: raw kernel parameters
for the compiled pipeline, a raw `Geometry` for the oracle.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from symcompile import Scene, render, render_numeric
from symcompile.lab import figures
from symcompile.lab.common import Result
from symcompile.oracle.numeric import geometry_of, render_geometry
from symcompile.runtime import render_values, variant_of

DEFAULT_SIZE = 256
FLOOR, SPHERES = 3, (1, 2)


def mirrored_values(scene: Scene) -> dict[str, float]:
    values = scene.kernel_values()
    for name in ("Cb_z", "L0_z", "L1_z"):
        values[name] = -values[name]
    values["floor_on"] = 0.0
    return values


def mirrored_oracle(scene: Scene, n: int):
    g = geometry_of(scene.replace(depth=0))
    m = np.diag([1.0, 1.0, -1.0])
    g = dataclasses.replace(g, centres=g.centres @ m, light_pos=g.light_pos @ m,
                            present=(g.present[0], False))
    return render_geometry(g, n, n)


def measure(scene: Scene, n: int, pipeline: str) -> dict:
    if pipeline == "symbolic":
        d1, d0 = render(scene, n, n, with_t=True), render(scene.replace(depth=0), n, n)
        mir = render_values(variant_of(scene.replace(depth=0)), mirrored_values(scene), n, n, with_t=True)
    else:
        d1, d0 = render_numeric(scene, n, n), render_numeric(scene.replace(depth=0), n, n)
        mir = mirrored_oracle(scene, n)
    mask = ((d1.pcode & 3) == FLOOR) & np.isin(d1.rcode & 3, SPHERES)
    result = {"pixels": int(mask.sum()), "mask": mask, "image": d1.image,
              "reflected_surface": np.where(mask, d1.rcode & 3, 0)}
    if mask.any():
        # the reflected shading I(Q) = (I(P) − shade(P)) / krf, against the mirrored primary
        reflected = (d1.radiance - d0.radiance) / scene.krf
        dt = np.abs(mir.t[..., 0] - (1.0 + d1.t[..., 1]))
        dcolour = np.abs(reflected - mir.radiance).max(-1)
        result["max_dt"] = float(dt[mask].max())
        result["max_dcolour"] = float(dcolour[mask].max())
        result["same_surface"] = bool(np.array_equal(mir.pcode[mask] & 3, d1.rcode[mask] & 3))
        result["dt_map"], result["dcolour_map"] = dt, dcolour
    return result


MAPS = ("mask", "image", "reflected_surface", "dt_map", "dcolour_map")


def _figure(out: Path, scene: Scene, size: int, m: dict) -> str:
    fig, axes = figures.figure(
        f"Cell 5 — the mirror flip on the `mirror` preset ({size}², compiled kernel)",
        "docs/scene.md §10: where the floor reflects a sphere, the reflected ray is the primary ray of the scene "
        "mirrored in z = 0. Left: the render and the floor pixels that reflect a sphere. Right: on those "
        "pixels, |t_mirrored − (1 + t')| and the reflected shading (I(depth 1) − I(depth 0)) / k_rf "
        "against the mirrored scene's shading.", 1, 4, keys=3)
    figures.show_image(axes[0, 0], m["image"], scene, "render (depth 1)")
    figures.show_categories(axes[0, 1], m["reflected_surface"],
                            {1: ("floor reflects A", figures.SURFACE_COLOURS["A"]),
                             2: ("floor reflects B", figures.SURFACE_COLOURS["B"]),
                             0: ("other pixels (dimmed)", None)},
                            scene, "floor pixels that reflect a sphere", under=m["image"])
    box = figures.bounding_box(m["mask"])
    figures.show_map(fig, axes[0, 2], m["dt_map"], scene, "|t_m − (1 + t')| (zoomed)", "|Δt|", log=True,
                     mask=m["mask"], box=box)
    figures.show_map(fig, axes[0, 3], m["dcolour_map"], scene, "|reflected − mirrored| (zoomed)",
                     "max |ΔI| over RGB", log=True, mask=m["mask"], box=box)
    return figures.save(fig, out / "mirror.png")


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    figures.require()
    rows, numbers, drawn = [], {}, []
    for preset in ("mirror", "chapter4"):
        scene = Scene.preset(preset)
        for pipeline in ("symbolic", "numeric"):
            m = measure(scene, size, pipeline)
            numbers[f"{preset}/{pipeline}"] = {k: v for k, v in m.items() if k not in MAPS}
            if m["pixels"]:
                rows.append([preset, pipeline, m["pixels"], m["max_dt"], m["max_dcolour"],
                             m["same_surface"]])
            else:
                rows.append([preset, pipeline, 0, "vacuous", "vacuous", "—"])
            if preset == "mirror" and pipeline == "symbolic" and m["pixels"]:
                drawn.append(_figure(out, scene, size, m))
    sym = numbers["mirror/symbolic"]
    findings = [f"On `mirror` at {size}², {sym['pixels']} floor pixels reflect a sphere; the mirrored scene's "
                f"primary t equals 1 + t' to {sym['max_dt']:.1e} and its shading matches the reflected "
                f"shading to {sym['max_dcolour']:.1e}.",
                f"On `chapter4`, {numbers['chapter4/symbolic']['pixels']} floor pixels reflect a sphere"
                + (": the check is vacuous there (docs/scene.md §12.4)." if not numbers['chapter4/symbolic']['pixels']
                   else ".")]
    headers = ["scene", "pipeline", "floor→sphere px", "max Δt (t_m vs 1+t')", "max Δcolour", "same surface"]
    return Result("mirror", "Cell 5 — the mirror flip", headers, rows, numbers, drawn, findings)
