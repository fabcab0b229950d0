"""The boundary term of antialiased pixels: exact on a disc, converging to FD of spp images elsewhere.

Reference 1 (exact): sphere A alone over the void with flat shading (ka·ambient): a pixel is that
colour times the fraction of it the silhouette disc covers, so d pixel/dθ = colour · ∮ v_n ds over the
arc inside the pixel, integrated here on two million points of the circle.
Reference 2 (measured): the four-point central FD of the spp = 16² image, with steps that move the
boundaries across many strata (the spp image is piecewise constant in θ: a small step sees its jumps).
The numbers compared are the relative L1 error over the pixels a boundary crosses.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from symcompile import Scene, render
from symcompile.gradients.render import gradient_parts


def relative_l1(estimate: np.ndarray, reference: np.ndarray, mask: np.ndarray) -> float:
    return float(np.abs(estimate - reference)[mask].sum() / np.abs(reference[mask]).sum())


def disc_derivative(scene: Scene, size: int) -> np.ndarray:
    """d(covered fraction)/d magnify of every pixel, for A's silhouette disc over the void (pixel units)."""
    half = 1.25 * scene.e * scene.R / math.sqrt(scene.e**2 - scene.R**2) * scene.magnify
    s = 2 * half / size
    radius = scene.e * scene.R / math.sqrt(scene.e**2 - scene.R**2) / s
    centre = np.array([-scene.center[0] / s + size / 2, scene.center[1] / s + size / 2])
    phi = (np.arange(2_000_000) + 0.5) / 2_000_000 * 2 * np.pi
    normal = np.stack([np.cos(phi), np.sin(phi)], -1)
    points = centre + radius * normal
    speed = (normal * -(points - size / 2) / scene.magnify).sum(-1)  # the view scales about the image centre
    exact = np.zeros((size, size))
    cols, rows = np.floor(points[:, 0]).astype(int), np.floor(points[:, 1]).astype(int)
    inside = (cols >= 0) & (cols < size) & (rows >= 0) & (rows < size)
    np.add.at(exact, (rows[inside], cols[inside]), (speed * radius * 2 * np.pi / len(phi))[inside])
    return exact


def test_silhouette_term_is_exact_on_a_disc_and_converges_as_k_grows():
    scene = Scene(floor_on=False, b_on=False, depth=0, kd=0.0, ks=0.0, center=(0.1, 0.05), magnify=1.1)
    size = 16
    exact = disc_derivative(scene, size)
    colour = scene.ka * scene.ambient[2]
    crossed = np.abs(exact) > 1e-3
    errors = {}
    for k in (2, 4, 8, 16):
        out, edges = gradient_parts(scene, size, size, ("magnify",), spp=k * k)
        ours = out.grad["magnify"][..., 2] / colour
        errors[k] = relative_l1(ours, exact, crossed)
        assert abs(ours.sum() / exact.sum() - 1) < (2e-2 if k == 2 else 5e-3), k  # the whole silhouette
        assert set(edges.by_atom) == {"p_A_disc"}  # only the silhouette's discriminant
    assert errors[16] < 0.03 and errors[8] < 0.06, errors
    assert errors[2] > errors[4] > errors[8] > errors[16], errors  # about 1/k: pixel corners


def fd_of_spp_image(scene: Scene, name: str, step: float, size: int, k: int) -> np.ndarray:
    value = scene.kernel_values()[name]
    r = {m: render(scene.with_parameters({name: value + m * step}), size, size, spp=k * k).radiance
         for m in (-2, -1, 1, 2)}
    return (-r[2] + 8 * r[1] - 8 * r[-1] + r[-2]) / (12 * step)


# (scene, parameter, FD step, atoms that must carry crossings): B's silhouette in front of A and the
# floor, shadow edges on the floor and on A, and boundaries seen in reflections (depth 1 and 2)
CASES = {
    "B moves: silhouette, occlusion of A, its shadows": (
        Scene(), "Cb_x", 0.02, {"p_B_disc", "p_L0_B_disc", "r1_B_disc"}),
    "light moves: shadow edges, direct and reflected": (
        Scene(), "L0_x", 0.2, {"p_L0_A_disc", "p_L0_B_disc", "r1_L0_A_disc"}),
    "B in the floor's mirror, two bounces": (
        Scene.preset("mirror").replace(depth=2), "Cb_z", 0.02, {"p_B_disc", "r1_B_disc", "r2_B_disc"}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_boundary_term_converges_to_finite_differences_of_the_spp_image(case):
    scene, name, step, kinds = CASES[case]
    size = 24
    reference = fd_of_spp_image(scene, name, step, size, 16)
    errors, interior_errors = {}, {}
    names = ("Cb_x", "Cb_y", "Cb_z") if name.startswith("Cb") else (name,)  # the kernels test_fit.py uses
    for k in (2, 8):
        full, edges = gradient_parts(scene, size, size, names, spp=k * k)
        interior, _ = gradient_parts(scene, size, size, names, spp=k * k, boundary_term=False)
        crossed = (np.abs(full.grad[name] - interior.grad[name]).max(-1) > 0) | \
                  (np.abs(reference - interior.grad[name]).max(-1) > 1e-2 * np.abs(reference).max())
        errors[k] = relative_l1(full.grad[name], reference, crossed)
        interior_errors[k] = relative_l1(interior.grad[name], reference, crossed)
        moved = {a for a, (n, total) in edges.by_atom.items() if n and np.abs(total[:, names.index(name)]).max() > 0}
        assert kinds <= moved, sorted(moved)
    assert errors[8] < 0.25 and errors[8] < errors[2], errors
    assert min(interior_errors.values()) > 0.7, interior_errors  # without the term: not the derivative


def test_occlusion_boundary_between_the_spheres_is_counted():
    scene = Scene()  # B stands in front of A's disc on the image
    out, edges = gradient_parts(scene, 24, 24, ("R2",), spp=16)
    interior, _ = gradient_parts(scene, 24, 24, ("R2",), spp=16, boundary_term=False)
    fine = render(scene, 96, 96).pcode.reshape(24, 4, 24, 4) & 3
    both = ((fine == 1).any(axis=(1, 3)) & (fine == 2).any(axis=(1, 3)))
    assert both.sum() >= 3
    term = np.abs(out.grad["R2"] - interior.grad["R2"]).max(-1)
    assert (term[both] > 0).all()
