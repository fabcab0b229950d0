"""Which scene numbers a gradient is taken with respect to: names, vector names, refusals.

A name is a scalar of `Scene.parameter_names()` (R, Cb_x, L0_r, cx, …) or a
vector field that stands for its components (`PARAMETER_VECTORS`: Cb, matA,
center → cx, cy, L0_pos, L1_rgb, …).  Switches (b_on, …) and the discrete
choices (model, selftest, depth) have no derivative: asking for one is a
ValueError that names it, as is any unknown name.  No sympy here: the names
are checked before anything is compiled.
"""

from __future__ import annotations

from collections.abc import Iterable

from symcompile.scene import FLAG_NAMES, PARAMETER_VECTORS, Scene

SWITCHES = (*FLAG_NAMES, "lights_on")
DISCRETE = ("model", "selftest", "depth", "assembly")


def expand(names: str | Iterable[str], option: str = "grad") -> tuple[str, ...]:
    """The scalar parameter names that `names` stand for, in order, each once.

    `option` names the argument in error messages (`grad`, `free`).
    """
    if isinstance(names, str):
        names = (names,)
    if isinstance(names, dict):  # its values would be ignored
        raise ValueError(f"{option}: must be a parameter name or a sequence of them, got a dict")
    try:
        items = list(names)
    except TypeError:
        raise ValueError(f"{option}: must be a parameter name or a sequence of them, got {names!r}") from None
    if not items:
        raise ValueError(f"{option}: needs at least one parameter name (see Scene.parameter_names())")
    scalars = Scene.parameter_names()
    out: list[str] = []
    for name in items:
        if not isinstance(name, str):
            raise ValueError(f"{option}: parameter names are strings, got {name!r}")
        if name in PARAMETER_VECTORS:
            parts = PARAMETER_VECTORS[name]
        elif name in scalars:
            parts = (name,)
        elif name in SWITCHES:
            raise ValueError(f"{option}: {name!r} is a switch (true/false), it has no derivative")
        elif name in DISCRETE:
            raise ValueError(f"{option}: {name!r} is a discrete choice, it has no derivative")
        elif name == "lights":
            raise ValueError(f"{option}: 'lights' is not one vector: name L0_pos, L0_rgb, L1_pos, L1_rgb "
                             "or their components (L0_x, …, L1_b)")
        else:
            raise ValueError(f"{option}: {name!r} is not a scene parameter; differentiable names are "
                             f"{', '.join(scalars)} and the vectors {', '.join(PARAMETER_VECTORS)}")
        out += [p for p in parts if p not in out]  # a set of names: a vector and its component, once
    return tuple(out)


def values_of(scene: Scene, names: Iterable[str]) -> list[float]:
    """The scene's current value of each scalar parameter."""
    values = scene.kernel_values()
    return [values[n] for n in names]
