"""Gradients of the image: the interior term against the oracle, the boundary term against FD, the cost.

Not a Cell of the chapter (so not part of `lab all`, and a minute or two on a busy machine): the
chapter claims that the composed expression "can be differentiated"; this measures it.

- Interior term (spp 1): every parameter's d radiance/dθ against the four-point central FD of the numpy
  oracle on the pixels whose chambers — every level's, by the oracle — stay the same at every stencil
  point, each pixel against the closer of two steps (h = 3e-6 and 1e-6 · max(1, |θ|): one step cannot
  serve both the pixels where truncation shows, near grazing reflections, and those where the oracle's
  rounding does); relative error against max(|FD|, 1 % of the image's largest |FD|, 1e-3).
- Boundary term (spp = k²): relative L1 error, over the pixels a boundary crosses, against the four-point
  FD of the spp image with steps that move the boundaries across many strata, at k = 8; and the same
  without the boundary term (what automatic differentiation of the samples gives).  The reference is
  itself noisy (the spp image is a staircase in θ, and the checker lines, parallel to the grid, flip
  whole columns of strata at once): its L1 distance to the same FD with half the step is reported.
- Convergence in k: on a disc (sphere A alone, flat shading) where the exact answer is an integral
  over the silhouette's arc, and on the default scene against FD of the 32² = 1024-sample image.
- Cost: the gradient render of k parameters over the plain render (2 threads, medians, interleaved).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from symcompile import Scene, render, render_numeric
from symcompile.gradients.render import gradient_parts
from symcompile.lab import figures
from symcompile.lab.common import PageContext, Result, format_table, load_at_start
from symcompile.oracle import numeric as oracle

DEFAULT_SIZE = 64
# relative FD steps of the interior check: near a grazing reflection the truncation error of 3e-6 shows
# (1e-2 relative at one pixel of 64²), elsewhere the oracle's rounding at 1e-6 (≈1e-14 / h): each pixel is
# compared with the closer of the two
FD_STEPS = (3e-6, 1e-6)
# boundary comparisons: parameter, FD step of the spp image (moves the boundaries several strata)
# (not e: it moves B's silhouette about a hundred times faster than the checker lines, and no one step
# is both large enough for the slow boundaries and small enough for the fast ones)
BOUNDARY_STEPS = {"Cb_x": 0.02, "Cb_z": 0.02, "R2": 0.01, "L0_x": 0.2, "L1_y": 0.2, "magnify": 0.01, "cy": 0.02}
IMAGE_PARAMETERS = ("Cb_x", "R2", "L0_x", "magnify", "matA_r", "shin")
COST_PARAMETERS = (1, 3, 9, 39)


def oracle_chambers(scene: Scene, width: int, height: int) -> np.ndarray:
    """(H, W, depth + 1) codes of every level, by the oracle's own levels (its second bounce included)."""
    g = oracle.geometry_of(scene)
    x, y = oracle._samples(scene, width, height, 1, 0, width * height)
    levels = [oracle._primary(g, x, y)]
    for _ in range(scene.depth):
        levels.append(oracle._bounce(g, levels[-1]))
    codes = np.zeros((width * height, len(levels)), dtype=np.uint8)
    where = np.arange(width * height)
    for n, level in enumerate(levels):
        where = where[level.alive]
        codes[where, n] = level.code
    return codes.reshape(height, width, len(levels))


def oracle_derivative(scene: Scene, name: str, width: int, height: int, spp: int = 1,
                      steps: tuple[float, ...] = FD_STEPS) -> tuple[list[np.ndarray], np.ndarray]:
    """The oracle's four-point FD of the image at each step, and the pixels whose chambers stay.

    A pixel stays when every level's chamber, of every stratum (spp = k²), is the same at all the
    stencil points of all the steps as at θ.  Steps are relative: h = step · max(1, |θ|).
    """
    value = scene.kernel_values()[name]
    k = int(round(spp ** 0.5))
    base = oracle_chambers(scene, width * k, height * k)
    same = np.ones(base.shape[:2], dtype=bool)
    fds = []
    for step in steps:
        h = step * max(1.0, abs(value))
        r = {}
        for m in (-2, -1, 1, 2):
            moved = scene.with_parameters({name: value + m * h})
            r[m] = render_numeric(moved, width, height, spp=spp).radiance
            same &= (oracle_chambers(moved, width * k, height * k) == base).all(-1)
        fds.append((-r[2] + 8 * r[1] - 8 * r[-1] + r[-2]) / (12 * h))
    return fds, same.reshape(height, k, width, k).all(axis=(1, 3))


def relative_error(grad: np.ndarray, fds: list[np.ndarray], mask: np.ndarray) -> tuple[float, float]:
    """(largest relative, largest absolute) error on `mask`, each value against the closer FD step.

    Relative to max(|FD|, 1 % of the largest |FD| over the image, 1e-3): a derivative that is (nearly)
    zero can be matched only absolutely.
    """
    scale = float(max(np.abs(fd[mask]).max() for fd in fds)) if mask.any() else 0.0
    floor = max(1e-2 * scale, 1e-3)
    rel = np.min([np.abs(grad - fd) / np.maximum(np.abs(fd), floor) for fd in fds], axis=0)
    absolute = np.min([np.abs(grad - fd) for fd in fds], axis=0)
    return float(rel[mask].max()), float(absolute[mask].max())


def interior_agreement(scene: Scene, size: int) -> list[dict]:
    out = render(scene, size, size, grad=Scene.parameter_names())
    rows = []
    for name in Scene.parameter_names():
        fds, same = oracle_derivative(scene, name, size, size)
        rel, absolute = relative_error(out.grad[name], fds, same)
        rows.append({"parameter": name, "largest |FD|": float(np.abs(fds[0][same]).max()), "pixels": int(same.sum()),
                     "max |grad - FD|": absolute, "max relative": rel})
    return rows


def fd_of_spp_image(scene: Scene, name: str, step: float, size: int, k: int) -> np.ndarray:
    value = scene.kernel_values()[name]
    r = {m: render(scene.with_parameters({name: value + m * step}), size, size, spp=k * k).radiance
         for m in (-2, -1, 1, 2)}
    return (-r[2] + 8 * r[1] - 8 * r[-1] + r[-2]) / (12 * step)


def _l1(estimate: np.ndarray, reference: np.ndarray, mask: np.ndarray) -> float:
    return float(np.abs(estimate - reference)[mask].sum() / np.abs(reference[mask]).sum())


def boundary_convergence(scene: Scene, size: int, ks: tuple[int, ...], reference_k: int) -> list[dict]:
    """Per parameter and k: relative L1 of the full and the interior-only gradient against FD of spp images."""
    rows = []
    for name, step in BOUNDARY_STEPS.items():
        reference = fd_of_spp_image(scene, name, step, size, reference_k)
        # the reference's own noise: the same FD with half the step (the spp image is a staircase in θ)
        other = fd_of_spp_image(scene, name, step / 2, size, reference_k)
        for k in ks:
            full, edges = gradient_parts(scene, size, size, (name,), spp=k * k)
            interior, _ = gradient_parts(scene, size, size, (name,), spp=k * k, boundary_term=False)
            g, gi = full.grad[name], interior.grad[name]
            crossed = (np.abs(g - gi).max(-1) > 0) | (np.abs(reference - gi).max(-1) > 1e-2 * np.abs(reference).max())
            fd_k = fd_of_spp_image(scene, name, step, size, k)
            rows.append({"parameter": name, "k": k, "pixels crossed": int(crossed.sum()),
                         "with boundary term": _l1(g, reference, crossed),
                         "interior only": _l1(gi, reference, crossed), "FD at this k": _l1(fd_k, reference, crossed),
                         "reference, half step": _l1(other, reference, crossed),
                         "sum reference": float(reference.sum()), "sum ours": float(g.sum()),
                         "crossings": edges.crossings if edges else 0})
    return rows


def disc_convergence(size: int, ks: tuple[int, ...]) -> list[dict]:
    """Sphere A alone, flat shading: d pixel/d magnify is exactly colour · ∮ v_n ds over the arc in the pixel."""
    scene = Scene(floor_on=False, b_on=False, depth=0, kd=0.0, ks=0.0, center=(0.1, 0.05), magnify=1.1)
    half = 1.25 * scene.e * scene.R / np.sqrt(scene.e**2 - scene.R**2) * scene.magnify
    s = 2 * half / size
    radius = scene.e * scene.R / np.sqrt(scene.e**2 - scene.R**2) / s
    centre = np.array([-scene.center[0] / s + size / 2, scene.center[1] / s + size / 2])
    phi = (np.arange(4_000_000) + 0.5) / 4_000_000 * 2 * np.pi
    normal = np.stack([np.cos(phi), np.sin(phi)], -1)
    points = centre + radius * normal
    speed = (normal * -(points - size / 2) / scene.magnify).sum(-1)
    exact = np.zeros((size, size))
    cols, rows_ = np.floor(points[:, 0]).astype(int), np.floor(points[:, 1]).astype(int)
    inside = (cols >= 0) & (cols < size) & (rows_ >= 0) & (rows_ < size)
    np.add.at(exact, (rows_[inside], cols[inside]), (speed * radius * 2 * np.pi / len(phi))[inside])
    colour = scene.ka * scene.ambient[2]
    crossed = np.abs(exact) > 1e-3
    rows = []
    for k in ks:
        out, _ = gradient_parts(scene, size, size, ("magnify",), spp=k * k)
        ours = out.grad["magnify"][..., 2] / colour
        rows.append({"k": k, "relative L1": _l1(ours, exact, crossed),
                     "sum error": float(ours.sum() / exact.sum() - 1)})
    return rows


def _median_seconds(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
        time.sleep(0.02)
    return float(np.median(times))


def cost(scene: Scene, size: int, repeats: int = 5) -> list[dict]:
    """Gradient render of k parameters over the plain render (both warm, interleaved, 2 threads)."""
    names = Scene.parameter_names()
    sets = {k: names[:k] if k < len(names) else names for k in COST_PARAMETERS}
    for chosen in sets.values():  # warm: compiled and loaded
        render(scene, size, size, grad=chosen)
    render(scene, size, size)
    plain, grads = [], {k: [] for k in sets}
    for _ in range(repeats):
        plain.append(_median_seconds(lambda: render(scene, size, size, threads=2), 1))
        for k, chosen in sets.items():
            grads[k].append(_median_seconds(lambda c=chosen: render(scene, size, size, grad=c, threads=2), 1))
    base = float(np.median(plain))
    return [{"parameters": k, "plain ms": base * 1e3, "gradient ms": float(np.median(t)) * 1e3,
             "ratio": float(np.median(t)) / base, "bound 1 + k": 1 + k} for k, t in grads.items()]


def _gradient_figure(out: Path, scene: Scene, size: int) -> str:
    fig, axes = figures.figure(
        f"d radiance / d parameter, default scene, {size}², spp 16 (interior + boundary term)",
        "Each panel: the derivative of the pixel's radiance summed over R, G, B with respect to one scene "
        "parameter, on a diverging scale symmetric about 0 (red: the pixel brightens as the parameter grows). "
        "The boundary term puts the silhouettes, shadow edges and the checker lines that move with a "
        "parameter into the antialiased pixel's derivative.", 2, 3)
    r = render(scene, size, size, spp=16, grad=IMAGE_PARAMETERS)
    for ax, name in zip(axes.flat, IMAGE_PARAMETERS):
        g = r.grad[name].sum(-1)
        m = float(np.percentile(np.abs(g), 99.5)) or 1.0
        figures.show_map(fig, ax, g, scene, f"d I / d {name}", "d(R+G+B)/dθ (99.5 % of |·| in range)",
                         vmin=-m, vmax=m, cmap="RdBu_r")
    return figures.save(fig, out / "gradients.png")


def _convergence_figure(out: Path, disc: list[dict], scene_rows: list[dict]) -> str:
    fig, axes = figures.figure(
        "Boundary term: convergence as the strata grow (k×k per pixel)",
        "Left: sphere A alone with flat shading, against the exact arc integral (relative L1 over the pixels "
        "the silhouette crosses). Right: the default scene, against the four-point FD of the 1024-sample "
        "image, with the boundary term (solid), without it (dashed: the interior average alone, what AD of "
        "the samples gives), and the FD of the k² image itself (dotted).", 1, 2, panel=(4.0, 3.2), legend_rows=2)
    ax = axes[0, 0]
    figures.log_axes(ax, "disc: exact reference", "k (strata per side)", "relative L1 error")
    ax.plot([r["k"] for r in disc], [r["relative L1"] for r in disc], "o-", label="with boundary term")
    ks = np.array([r["k"] for r in disc], dtype=float)
    ax.plot(ks, disc[0]["relative L1"] * ks[0] / ks, "k:", label="1/k")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    figures.log_axes(ax, "default scene: FD reference", "k (strata per side)", "relative L1 error")
    for n, name in enumerate(BOUNDARY_STEPS):
        mine = [r for r in scene_rows if r["parameter"] == name]
        colour = f"C{n}"
        ax.plot([r["k"] for r in mine], [r["with boundary term"] for r in mine], "o-", color=colour, label=name)
        ax.plot([r["k"] for r in mine], [r["interior only"] for r in mine], "--", color=colour)
        ax.plot([r["k"] for r in mine], [r["FD at this k"] for r in mine], ":", color=colour)
    # the k of the runs as plain numbers on both panels, after log_axes (setting the log scale resets ticks)
    for a, values in ((axes[0, 0], ks), (axes[0, 1], sorted({r["k"] for r in scene_rows}))):
        a.set_xticks(values, [str(int(v)) for v in values])
        a.minorticks_off()
    figures.figure_legend(fig, ax, ncols=6)
    return figures.save(fig, out / "gradients_convergence.png")


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    load = load_at_start()
    figures.require()
    scene = Scene()
    interior = interior_agreement(scene, size)
    hack = interior_agreement(Scene.preset("mirror").replace(model="phong", selftest="hack", depth=2), size // 2)
    ks = (2, 4, 8, 16)
    boundary = boundary_convergence(scene, 32, ks, 32)
    disc = disc_convergence(16, (2, 4, 8, 16, 32))
    costs = cost(scene, 256)
    figs = [_gradient_figure(out, scene, 128), _convergence_figure(out, disc, boundary)]
    worst = max(interior, key=lambda r: r["max relative"])
    worst_hack = max(hack, key=lambda r: r["max relative"])
    at8 = [r for r in boundary if r["k"] == 8]
    headers = ["parameter", "pixels", "largest |FD|", "max |grad - FD|", "max relative"]
    rows = [[r[h] for h in headers] for r in interior]
    findings = [
        f"Interior term, default scene at {size}²: every one of the {len(interior)} parameters agrees with the "
        f"oracle's FD to {worst['max relative']:.2g} relative at worst ({worst['parameter']}); on the mirror "
        f"preset with phong/hack/depth 2 at {size // 2}²: {worst_hack['max relative']:.2g} "
        f"({worst_hack['parameter']}).",
        "Boundary term at k = 8 (spp 64), default scene at 32², relative L1 over the crossed pixels against FD of "
        "the 1024-sample image: " + ", ".join(f"{r['parameter']} {r['with boundary term']:.3f} (interior only "
                                              f"{r['interior only']:.3f}, reference noise "
                                              f"{r['reference, half step']:.3f})" for r in at8) + ".",
        "Disc with an exact reference: relative L1 " + ", ".join(f"{r['relative L1']:.3f} at k={r['k']}"
                                                                  for r in disc)
        + " — about 1/k (the scan lines end at pixel edges); the silhouette's total to "
        + f"{max(abs(r['sum error']) for r in disc[1:]):.1g} for k ≥ 4.",
        "Cost at 256², 2 threads, the first k of `Scene.parameter_names()`: "
        + ", ".join(f"k = {r['parameters']} {r['ratio']:.2f}x a plain render (bound {r['bound 1 + k']})" for r in costs)
        + " (the load average it started at is stated above; `benchmarks/gradient_cost.py` measures chosen sets "
        "at three sizes on 1 and 2 threads).",
    ]
    numbers = {"interior": interior, "interior_mirror_phong_hack_d2": hack, "boundary": boundary, "disc": disc,
               "cost": costs}
    result = Result("gradients", f"Gradients: interior vs FD of the oracle ({size}²), boundary term, cost",
                    headers, rows, numbers, figs, findings)

    def page_block(context: PageContext) -> str:
        b_headers = ["parameter", "k", "pixels crossed", "with boundary term", "interior only", "FD at this k",
                     "reference, half step"]
        c_headers = ["parameters", "plain ms", "gradient ms", "ratio", "bound 1 + k"]
        d_headers = ["k", "relative L1", "sum error"]
        return "\n".join([
            f"Measured by `symcompile lab gradients` ({context.machine}; {load}).", "",
            f"Interior term against the oracle's FD, worst over every parameter: "
            f"{worst['max relative']:.2g} relative ({worst['parameter']}, default scene, {size}²); "
            f"{worst_hack['max relative']:.2g} (mirror preset, phong/hack/depth 2).", "",
            "Boundary term, default scene at 32², relative L1 error over the pixels a boundary crosses, against "
            "the four-point FD of the 1024-sample image (steps in `BOUNDARY_STEPS`; the last column is that "
            "reference against itself with half the step: the floor of the comparison):", "",
            format_table(b_headers, [[r[h] for h in b_headers] for r in at8]), "",
            "Convergence in k on a disc with an exact reference:", "",
            format_table(d_headers, [[r[h] for h in d_headers] for r in disc]), "",
            "Cost of a gradient render (256², spp 1, 2 threads, medians of 5, interleaved):", "",
            format_table(c_headers, [[r[h] for h in c_headers] for r in costs]), "",
            f"![gradient images]({context.figures}/{figs[0]})", "",
            f"![convergence in k]({context.figures}/{figs[1]})",
        ])

    result.blocks["gradients"] = page_block
    return result
