"""Cell 6, the ε-hack measured: acne without a self-test, and the fudge's footprint."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from symcompile import Scene, render, render_numeric
from symcompile.lab import figures
from symcompile.lab.common import Result
from symcompile.oracle.numeric import geometry_of, pixel_centres, render_geometry

DEFAULT_SIZE = 256


def acne_mask(out) -> np.ndarray:
    """Sphere pixels whose first reflected ray hits the sphere it left."""
    surf = out.pcode & 3
    return np.isin(surf, (1, 2)) & ((out.rcode & 3) == surf)


def incidence_cosine(scene: Scene, out, n: int) -> np.ndarray:
    """|N·D̂| at each primary sphere hit (1 at the centre of a sphere's disc, 0 at its rim)."""
    x, y = pixel_centres(scene, n, n)
    d = np.stack([x, y, np.full_like(x, -scene.e)], axis=-1)
    p = np.array([0, 0, scene.e]) + out.t[..., :1] * d
    surf = out.pcode & 3
    centre = np.where((surf == 2)[..., None], np.array(scene.Cb), 0.0)
    radius = np.where(surf == 2, scene.R2, scene.R)
    normal = (p - centre) / radius[..., None]
    return np.abs((normal * d).sum(-1)) / np.linalg.norm(d, axis=-1)


def acne_categories(out, mask: np.ndarray) -> np.ndarray:
    """0 floor/void, 1 acne on A, 2 acne on B, 3 sphere pixel without acne."""
    surf = out.pcode & 3
    return np.select([mask & (surf == 1), mask & (surf == 2), np.isin(surf, (1, 2))], [1, 2, 3], 0)


def _figure(out: Path, n: int, none, mask: np.ndarray, diff: np.ndarray, diff_ray: np.ndarray) -> str:
    scene = Scene()
    fig, axes = figures.figure(
        f"Cell 6 — acne and the ε-hack ({n}², default scene)",
        "Left: with selftest none, sphere pixels whose first reflected ray hits the sphere it leaves "
        "(acne), over the dimmed render. Middle: max |ΔI| over RGB between selftest strict and the "
        "normal-offset hack (P + ε·N). Right: strict against the Cell-1 offset along the reflected "
        "direction (P + ε·V'), rendered by the oracle.", 1, 3, keys=4)
    figures.show_categories(axes[0, 0], acne_categories(none, mask),
                            {1: ("acne on A", "tab:red"), 2: ("acne on B", "tab:cyan"),
                             3: ("sphere, no acne", "tab:green"), 0: ("floor (dimmed render)", None)},
                            scene, "acne, selftest none (compiled)", under=none.image)
    figures.show_map(fig, axes[0, 1], diff, scene, f"|strict − hack (ε·N)|\nmax {diff.max():.1e}",
                     "max |ΔI| over RGB", log=True, vmax=1.0)
    figures.show_map(fig, axes[0, 2], diff_ray, scene, f"|strict − offset ε·V'|\nmax {diff_ray.max():.1e}",
                     "max |ΔI| over RGB", log=True, vmax=1.0)
    return figures.save(fig, out / "acne.png")


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    figures.require()
    n, rows, numbers = size, [], {}
    none = Scene(selftest="none")
    spheres = None
    for pipeline, fn in (("symbolic", lambda *a: render(*a, with_t=True)), ("numeric", render_numeric)):
        r = fn(none, n, n)
        mask = acne_mask(r)
        spheres = np.isin(r.pcode & 3, (1, 2))
        cos = incidence_cosine(none, r, n)
        numbers[f"none/{pipeline}"] = {
            "acne_pixels": int(mask.sum()), "sphere_pixels": int(spheres.sum()),
            "acne_on_A": int((mask & ((r.pcode & 3) == 1)).sum()),
            "acne_on_B": int((mask & ((r.pcode & 3) == 2)).sum()),
            "median_cos_acne": float(np.median(cos[mask])) if mask.any() else None,
            "median_cos_all_sphere_pixels": float(np.median(cos[spheres])),
            "fraction_acne_with_cos_below_0.3": float((cos[mask] < 0.3).mean()) if mask.any() else None,
            "fraction_sphere_pixels_with_cos_below_0.3": float((cos[spheres] < 0.3).mean()),
        }
        if pipeline == "symbolic":
            none_render, none_mask = r, mask
        rows.append([f"acne, selftest none ({pipeline})", int(mask.sum()), int(spheres.sum()),
                     numbers[f"none/{pipeline}"]["median_cos_acne"], "—"])
    strict = render(Scene(), n, n)
    hack = render(Scene(selftest="hack"), n, n)
    diff = np.abs(strict.radiance - hack.radiance).max(-1)
    numbers["strict_vs_hack"] = {"max_dI": float(diff.max()), "pixels_over_1e-6": int((diff > 1e-6).sum())}
    rows.append(["strict vs hack (normal offset ε·N)", int((diff > 1e-6).sum()), n * n, "—", float(diff.max())])
    g = geometry_of(Scene(selftest="hack"))
    ray_hack = render_geometry(dataclasses.replace(g, hack_offset="ray"), n, n)
    strict_num = render_numeric(Scene(), n, n)
    diff_ray = np.abs(strict_num.radiance - ray_hack.radiance).max(-1)
    numbers["strict_vs_ray_offset"] = {"max_dI": float(diff_ray.max()),
                                       "pixels_over_1e-6": int((diff_ray > 1e-6).sum())}
    rows.append(["strict vs Cell-1 offset along V' (ε·V')", int((diff_ray > 1e-6).sum()), n * n, "—",
                 float(diff_ray.max())])
    figure = _figure(out, n, none_render, none_mask, diff, diff_ray)
    s = numbers["none/symbolic"]
    where = ("concentrated at the rims" if s["median_cos_acne"] is not None
             and s["median_cos_acne"] < 0.5 * s["median_cos_all_sphere_pixels"] else "not concentrated at the rims")
    findings = [
        f"With no self-test, {s['acne_pixels']} of {s['sphere_pixels']} sphere pixels re-hit their own sphere "
        f"({s['acne_on_A']} on A, {s['acne_on_B']} on B); strict gives 0 by construction.",
        f"Acne sites have median |N·D̂| = {s['median_cos_acne']:.3f} against {s['median_cos_all_sphere_pixels']:.3f} "
        f"for all sphere pixels: {where}; {100 * s['fraction_acne_with_cos_below_0.3']:.0f}% of them have "
        f"|N·D̂| < 0.3 (vs {100 * s['fraction_sphere_pixels_with_cos_below_0.3']:.0f}% of sphere pixels)."
        if s["median_cos_acne"] is not None else "No acne sites were found.",
        f"The normal-offset hack moves {numbers['strict_vs_hack']['pixels_over_1e-6']} pixels by more than 1e-6 "
        f"(max {numbers['strict_vs_hack']['max_dI']:.2e}); the offset along V' moves "
        f"{numbers['strict_vs_ray_offset']['pixels_over_1e-6']} (max {numbers['strict_vs_ray_offset']['max_dI']:.2e}):"
        " it only renames t'.",
    ]
    headers = ["measure", "pixels", "of", "median |N·D̂|", "max |ΔI|"]
    headers = [h.replace("|", "") for h in headers]
    return Result("acne", "Cell 6 — acne and the ε-hack", headers, rows, numbers, [figure], findings)
