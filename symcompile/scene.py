"""The frozen, validated scene of SPEC §2, its presets (§11) and JSON I/O.

Every rule of SPEC §2 is checked when a `Scene` is made, so that neither
pipeline ever sees a scene it would render into NaNs or nonsense.  This module
imports nothing of the package: both pipelines (and the CLI) build on it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

Vec3 = tuple[float, float, float]
Light = tuple[Vec3, Vec3]

MODELS = ("blinn", "phong")
SELFTESTS = ("strict", "hack", "none")
DEPTHS = (0, 1, 2)
PRESETS = ("chapter4", "mirror", "moire")


class SceneError(ValueError):
    """A scene parameter breaks a rule of SPEC §2; the message names both."""

    def __init__(self, parameter: str, rule: str):
        super().__init__(f"{parameter}: {rule}")
        self.parameter = parameter
        self.rule = rule


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SceneError(name, f"must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise SceneError(name, f"must be finite, got {value!r}")
    return value


def _vector(name: str, value: Any, size: int) -> tuple[float, ...]:
    try:
        items = tuple(value)
    except TypeError:
        raise SceneError(name, f"must be a sequence of {size} numbers, got {value!r}") from None
    if len(items) != size:
        raise SceneError(name, f"must have {size} components, got {len(items)}")
    return tuple(_number(f"{name}[{k}]", v) for k, v in enumerate(items))


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise SceneError(name, f"must be true or false, got {value!r}")
    return value


def _norm(v: tuple[float, ...]) -> float:
    return math.sqrt(sum(c * c for c in v))


def _sub(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, ...]:
    return tuple(p - q for p, q in zip(a, b))


def unmagnified_half(R: float, e: float) -> float:
    """Half-width of the default view window, SPEC §1 with magnify = 1."""
    return 1.25 * e * R / math.sqrt(e * e - R * R)


@dataclasses.dataclass(frozen=True)
class Scene:
    """The chapter-4 scene; field names and defaults are SPEC §2's."""

    R: float = 1.0
    e: float = 4.0
    Cb: Vec3 = (0.5, 0.5, 1.3)
    R2: float = 0.32
    b_on: bool = True
    floor_on: bool = True
    lights: tuple[Light, Light] = (
        ((5.0, 5.0, 10.0), (1.0, 1.0, 1.0)),
        ((-6.0, 2.0, 8.0), (0.9, 0.65, 0.25)),
    )
    lights_on: tuple[bool, bool] = (True, True)
    ambient: Vec3 = (0.15, 0.15, 0.16)
    matA: Vec3 = (0.63, 0.19, 0.16)
    matB: Vec3 = (0.33, 0.44, 0.62)
    ka: float = 0.1
    kd: float = 0.7
    ks: float = 0.5
    shin: float = 32.0
    model: str = "blinn"
    krA: float = 0.15
    krB: float = 0.15
    krf: float = 0.55
    alpha: float = 0.25
    selftest: str = "strict"
    eps: float = 1e-4
    depth: int = 1
    magnify: float = 1.0
    center: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        fix = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        for name in ("R", "e", "R2", "ka", "kd", "ks", "shin", "krA", "krB", "krf",
                     "alpha", "eps", "magnify"):
            fix(name, _number(name, getattr(self, name)))
        for name in ("Cb", "ambient", "matA", "matB"):
            fix(name, _vector(name, getattr(self, name), 3))
        fix("center", _vector("center", self.center, 2))
        fix("b_on", _flag("b_on", self.b_on))
        fix("floor_on", _flag("floor_on", self.floor_on))
        fix("lights", self._checked_lights())
        on = _vector_of_flags("lights_on", self.lights_on)
        fix("lights_on", on)
        self._check_rules()

    def _checked_lights(self) -> tuple[Light, Light]:
        try:
            lights = tuple(self.lights)
        except TypeError:
            raise SceneError("lights", "must be two (position, colour) pairs") from None
        if len(lights) != 2:
            raise SceneError("lights", f"must hold exactly two lights, got {len(lights)}")
        checked = []
        for k, light in enumerate(lights):
            try:
                pos, col = light
            except (TypeError, ValueError):
                raise SceneError(f"lights[{k}]", "must be a (position, colour) pair") from None
            checked.append((_vector(f"lights[{k}].position", pos, 3),
                            _vector(f"lights[{k}].colour", col, 3)))
        return tuple(checked)  # type: ignore[return-value]

    def _check_rules(self) -> None:
        def need(ok: bool, name: str, rule: str) -> None:
            if not ok:
                raise SceneError(name, rule)

        need(self.R > 0, "R", f"sphere A radius must be > 0, got {self.R}")
        need(self.e > self.R, "e", f"eye height must exceed R = {self.R} (eye outside A), got {self.e}")
        need(self.R2 > 0, "R2", f"sphere B radius must be > 0, got {self.R2}")
        eye = (0.0, 0.0, self.e)
        if self.b_on:
            need(_norm(self.Cb) > self.R + self.R2, "Cb",
                 f"spheres A and B must be disjoint: |Cb| = {_norm(self.Cb):.6g} must exceed "
                 f"R + R2 = {self.R + self.R2:.6g}")
            need(_norm(_sub(eye, self.Cb)) > self.R2, "Cb",
                 "the eye (0, 0, e) must lie outside sphere B")
            if self.floor_on:
                need(self.Cb[2] >= self.R2, "Cb",
                     f"sphere B must lie above the floor: Cb.z = {self.Cb[2]} must be >= R2 = {self.R2}")
        for k, (pos, col) in enumerate(self.lights):
            name = f"lights[{k}]"
            need(pos[2] > 0, name, f"light must lie above the floor (z > 0), got z = {pos[2]}")
            need(_norm(pos) > self.R, name, "light must lie outside sphere A")
            if self.b_on:
                need(_norm(_sub(pos, self.Cb)) > self.R2, name, "light must lie outside sphere B")
            need(min(col) >= 0, name, f"light colour must be >= 0, got {col}")
        for name in ("ambient", "matA", "matB"):
            need(min(getattr(self, name)) >= 0, name, "colour components must be >= 0")
        for name in ("ka", "kd", "ks"):
            need(getattr(self, name) >= 0, name, f"must be >= 0, got {getattr(self, name)}")
        need(self.shin > 0, "shin", f"shininess must be > 0, got {self.shin}")
        for name in ("krA", "krB", "krf", "alpha"):
            v = getattr(self, name)
            need(0.0 <= v <= 1.0, name, f"must lie in [0, 1], got {v}")
        need(self.eps > 0, "eps", f"the ε-hack offset must be > 0, got {self.eps}")
        need(self.magnify > 0, "magnify", f"must be > 0, got {self.magnify}")
        need(self.model in MODELS, "model", f"must be one of {MODELS}, got {self.model!r}")
        need(self.selftest in SELFTESTS, "selftest",
             f"must be one of {SELFTESTS}, got {self.selftest!r}")
        need(not isinstance(self.depth, bool) and self.depth in DEPTHS and isinstance(self.depth, int),
             "depth", f"must be one of {DEPTHS}, got {self.depth!r}")

    # --- construction -----------------------------------------------------
    @classmethod
    def preset(cls, name: str) -> Scene:
        """The scenes of SPEC §11."""
        base = cls()
        if name == "chapter4":
            return base
        if name == "mirror":
            return base.replace(Cb=(1.7, 0.0, 0.8), R2=0.5, magnify=2.0)
        if name == "moire":  # a window on A's rim, where A mirrors the floor's checker at grazing angles
            return base.replace(krA=0.9, krf=0.9, alpha=0.45, magnify=0.2, center=(0.0, -1.0))
        raise SceneError("preset", f"must be one of {PRESETS}, got {name!r}")

    def replace(self, **changes: Any) -> Scene:
        """A validated copy with some fields changed."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise SceneError(sorted(unknown)[0], "is not a scene parameter")
        return dataclasses.replace(self, **changes)

    # --- the flat parameter vector the compiled kernel reads ----------------
    def kernel_values(self) -> dict[str, float]:
        """Every number of the scene under the symbol name the front end uses."""
        v: dict[str, float] = {"R": self.R, "e": self.e, "R2": self.R2}
        for axis, c in zip("xyz", self.Cb):
            v[f"Cb_{axis}"] = c
        v["b_on"] = float(self.b_on)
        v["floor_on"] = float(self.floor_on)
        for k, ((pos, col), on) in enumerate(zip(self.lights, self.lights_on)):
            for axis, c in zip("xyz", pos):
                v[f"L{k}_{axis}"] = c
            for chan, c in zip("rgb", col):
                v[f"L{k}_{chan}"] = c
            v[f"L{k}_on"] = float(on)
        for name in ("ambient", "matA", "matB"):
            for chan, c in zip("rgb", getattr(self, name)):
                v[f"{name}_{chan}"] = c
        for name in ("ka", "kd", "ks", "shin", "krA", "krB", "krf", "alpha", "eps", "magnify"):
            v[name] = getattr(self, name)
        v["cx"], v["cy"] = self.center
        return v

    # --- JSON I/O -----------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        return json.loads(json.dumps(d))  # tuples -> lists, a plain JSON tree

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scene:
        if not isinstance(data, dict):
            raise SceneError("scene", "a scene file must hold a JSON object")
        fields = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - fields)
        if unknown:
            raise SceneError(unknown[0], "is not a scene parameter")
        return cls(**data)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the scene as JSON, atomically (a reader never sees half a file)."""
        write_atomic(path, (json.dumps(self.to_dict(), indent=2) + "\n").encode())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Scene:
        try:
            data = json.loads(Path(path).read_text())
        except json.JSONDecodeError as err:
            raise SceneError("scene", f"{path} is not valid JSON: {err}") from None
        return cls.from_dict(data)


def _vector_of_flags(name: str, value: Any) -> tuple[bool, bool]:
    try:
        items = tuple(value)
    except TypeError:
        raise SceneError(name, "must be two booleans") from None
    if len(items) != 2:
        raise SceneError(name, f"must hold two booleans, got {len(items)}")
    return tuple(_flag(f"{name}[{k}]", v) for k, v in enumerate(items))  # type: ignore[return-value]


def _new_file_mode() -> int:
    """0o666 less the process umask, as open() would create a file (mkstemp's is 0o600)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return 0o666 & ~int(line.split()[1], 8)
    except OSError:  # pragma: no cover - not Linux
        pass
    return 0o644


def write_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write bytes to `path` through a temporary file and an atomic rename.

    The file gets the mode it had, or a new file's usual mode: not mkstemp's 0o600.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = path.stat().st_mode & 0o7777 if path.exists() else _new_file_mode()
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
