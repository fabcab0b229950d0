"""A scene flattened to plain float arrays, the form numba and Dr.Jit ports take."""

from __future__ import annotations

import numpy as np

from symcompile.scene import Scene


def flatten(scene: Scene) -> dict[str, np.ndarray | float | int]:
    return {
        "e": scene.e,
        "centres": np.array([[0.0, 0.0, 0.0], scene.Cb]),
        "radii": np.array([scene.R, scene.R2]),
        "b_on": int(scene.b_on), "floor_on": int(scene.floor_on),
        "lpos": np.array([p for p, _ in scene.lights]),
        "lcol": np.array([c for _, c in scene.lights]),
        "lon": np.array([int(v) for v in scene.lights_on]),
        "ambient": np.array(scene.ambient) * scene.ka,
        "albedo": np.array([scene.matA, scene.matB]),
        "kr": np.array([scene.krA, scene.krB, scene.krf]),
        "kd": scene.kd, "ks": scene.ks, "shin": scene.shin, "alpha": scene.alpha,
        "phong": int(scene.model == "phong"),
        "selftest": {"strict": 0, "hack": 1, "none": 2}[scene.selftest],
        "eps": scene.eps, "depth": scene.depth,
        "half": 1.25 * scene.e * scene.R / np.sqrt(scene.e**2 - scene.R**2) * scene.magnify,
        "cx": scene.center[0], "cy": scene.center[1],
    }
