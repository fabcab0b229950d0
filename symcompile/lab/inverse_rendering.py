"""Inverse rendering: fits of scene parameters to a target, measured — and the same fits without the boundary term.

Not a Cell of the chapter (not part of `lab all`: about a minute on a busy machine).

1. Colours: from the chapter's defaults, the albedos of A and B, both light colours and the mirror
   weights of A and B, from a point-sampled 128² render of a scene where they differ.  (The floor's
   mirror weight krf is not among them: in the chapter's scene no floor pixel reflects anything at
   depth 1 (docs/scene.md §12.4), its derivative is 0 at every pixel, and `fit` refuses it.  The mirror preset,
   where the floor reflects B, recovers it with the rest.)
2. B's centre: moved 0.05 from the defaults, from an antialiased (spp 16) 128² target, with the
   boundary term in the Jacobian and without it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from symcompile import Scene, render
from symcompile.gradients.fit import FitResult, fit
from symcompile.lab import figures
from symcompile.lab.common import PageContext, Result, format_table, load_at_start

DEFAULT_SIZE = 128
COLOURS = ("matA", "matB", "L0_rgb", "L1_rgb", "krA", "krB")
B_SHIFT = 0.05
B_DIRECTION = (0.03, -0.03, 0.02)


def colour_truth(start: Scene) -> Scene:
    return start.replace(matA=(0.5, 0.3, 0.2), matB=(0.2, 0.5, 0.7), krA=0.3, krB=0.1, krf=0.4,
                         lights=((start.lights[0][0], (0.9, 1.0, 0.8)), (start.lights[1][0], (0.8, 0.7, 0.3))))


def b_truth(start: Scene) -> Scene:
    d = np.array(B_DIRECTION)
    return start.replace(Cb=tuple(np.array(start.Cb) + B_SHIFT * d / np.linalg.norm(d)))


def error(result: FitResult, truth: Scene) -> float:
    values = truth.kernel_values()
    return max(abs(result.values[n] - values[n]) for n in result.free)


def fit_figure(path: Path, target: np.ndarray, start: Scene, result: FitResult, spp: int = 1,
               clip: bool = False) -> str:
    """target / start / fitted / |fitted − target| and the loss curve, one row."""
    height, width = target.shape[:2]
    shown = (lambda r: np.clip(r, 0.0, 1.0)) if clip else (lambda r: r)  # noqa: E731
    first = shown(render(start, width, height, spp=spp).radiance)
    last = shown(render(result.scene, width, height, spp=spp).radiance)
    fig, axes = figures.figure(
        f"fit of {', '.join(result.free)} ({width}x{height}, spp {spp})",
        f"Target, the start scene, the fitted scene, |fitted − target| (largest over R, G, B; log scale) and the "
        f"mean squared radiance residual per iteration: {result.iterations} iterations, {result.seconds:.1f} s, "
        f"loss {result.loss[0]:.3g} → {result.loss[-1]:.3g} ({result.message}).", 1, 5, panel=(2.8, 2.8))
    for ax, image, title in zip(axes[0], (target, first, last), ("target", "start", "fitted")):
        figures.show_image(ax, np.clip(image, 0.0, 1.0), None, title)
    diff = np.abs(last - target).max(-1)
    figures.show_map(fig, axes[0, 3], diff, None, "|fitted − target|", "max |ΔI| over RGB", log=True, vmin=1e-16,
                     vmax=1.0)
    ax = axes[0, 4]
    figures.log_axes(ax, "loss", "iteration", "mean squared residual", x=False)
    loss = np.maximum(np.array(result.loss), 1e-300)
    ax.plot(np.arange(len(loss)), loss, "o-")
    return figures.save(fig, Path(path))


def _row(label: str, result: FitResult, truth: Scene, spp: int, boundary: bool) -> list:
    return [label, ", ".join(result.free), spp, "yes" if boundary else "no", result.iterations, result.evaluations,
            result.seconds, error(result, truth), result.loss[-1]]


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    load = load_at_start()
    figures.require()
    start = Scene()
    rows, numbers, figs = [], {}, []
    truth = colour_truth(start)
    target = render(truth, size, size)
    colours = fit(target, start, COLOURS)
    rows.append(_row("colours (chapter4)", colours, truth, 1, True))
    figs.append(fit_figure(out / "fit_colours.png", target.radiance, start, colours))
    try:
        fit(target, start, ("krf",), max_iterations=1)
        refused = "krf was accepted"
    except ValueError as err:
        refused = str(err)
    mirror = Scene.preset("mirror")
    mirror_truth = colour_truth(mirror)
    mirror_fit = fit(render(mirror_truth, size, size), mirror, (*COLOURS, "krf"))
    rows.append(_row("colours + krf (mirror preset)", mirror_fit, mirror_truth, 1, True))
    truth_b = b_truth(start)
    target_b = render(truth_b, size, size, spp=16)
    b_fits = {}
    for boundary in (True, False):
        b_fits[boundary] = fit(target_b, start, ("Cb",), spp=16, boundary=boundary, max_iterations=25)
        label = "B's centre, " + ("with" if boundary else "without") + " the boundary term"
        rows.append(_row(label, b_fits[boundary], truth_b, 16, boundary))
        figs.append(fit_figure(out / f"fit_b_{'boundary' if boundary else 'interior'}.png", target_b.radiance,
                               start, b_fits[boundary], 16))
    fig, axes = figures.figure(
        f"B's centre from an spp-16 {size}² target: loss per iteration",
        "Mean squared radiance residual of the Gauss–Newton (trf) fit of Cb, 0.05 away at the start, with the "
        "boundary term in the Jacobian and without it (the interior average of the strata, what AD of the "
        "samples gives).", 1, 1, panel=(6.0, 3.4))
    ax = axes[0, 0]
    figures.log_axes(ax, "loss", "iteration", "mean squared residual", x=False)
    for boundary, result in b_fits.items():
        ax.plot(result.loss, "o-", label="with boundary term" if boundary else "interior only")
    ax.legend(fontsize=7)
    figs.append(figures.save(fig, out / "fit_losses.png"))
    headers = ["fit", "free", "spp", "boundary term", "iterations", "renders", "seconds", "max |error|",
               "final loss"]
    for row in rows:
        numbers[row[0]] = dict(zip(headers, row))
    numbers["krf refused"] = refused
    e_with, e_without = error(b_fits[True], truth_b), error(b_fits[False], truth_b)
    findings = [
        f"Colours from the defaults: largest error {error(colours, truth):.2g} after {colours.iterations} "
        f"iterations ({colours.seconds:.1f} s); with krf on the mirror preset {error(mirror_fit, mirror_truth):.2g}.",
        f"krf on chapter4: {refused}.",
        f"B's centre at spp 16: with the boundary term {e_with:.2g} after {b_fits[True].iterations} iterations; "
        f"without it {e_without:.2g} (loss {b_fits[False].loss[-1]:.3g}, stalled: the interior average does not "
        "see the silhouette move).",
    ]
    result = Result("fit", f"Inverse rendering ({size}²)", headers, rows, numbers, figs, findings)

    def page_block(context: PageContext) -> str:
        return "\n".join([f"Measured by `symcompile lab fit` ({context.machine}; {load}).", "",
                          format_table(headers, rows), "", *(f"- {f}" for f in findings), "",
                          f"![fit of B's centre]({context.figures}/{figs[1]})", "",
                          f"![loss curves]({context.figures}/fit_losses.png)"])

    result.blocks["fit"] = page_block
    return result
