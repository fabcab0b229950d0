"""The frozen, validated scene of docs/scene.md §2, its presets (§11) and JSON I/O.

Every rule of docs/scene.md §2 is checked when a `Scene` is made, so that neither
pipeline ever sees a scene it would render into NaNs or nonsense.  This module
imports nothing of the package: both pipelines (and the CLI) build on it.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import numbers
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

Vec3 = tuple[float, float, float]
Light = tuple[Vec3, Vec3]

MODELS = ("blinn", "phong")
SELFTESTS = ("strict", "hack", "none")
DEPTHS = (0, 1, 2)
PRESETS = ("chapter4", "mirror", "moire")


# docs/scene.md §2's working range: (low, high, low end open) of each scalar; colours and positions below
SCALAR_RANGE: dict[str, tuple[float, float, bool]] = {
    "R": (1e-3, 1e3, False), "R2": (1e-3, 1e3, False), "e": (1e-3, 1e3, False),
    "magnify": (1e-4, 1e4, False), "ka": (0.0, 1e3, False), "kd": (0.0, 1e3, False), "ks": (0.0, 1e3, False),
    "shin": (0.0, 1e4, True), "eps": (0.0, 0.1, True),
}
MAX_COLOUR = 1e3  # light colours, ambient and albedos lie in [0, MAX_COLOUR]
MAX_COORDINATE = 1e4  # |component| of Cb, light positions and center
MAX_SCENE_FILE_BYTES = 1 << 20  # a scene file is a few hundred bytes of JSON

# The kernel's switches (not differentiable) and the names that stand for several scalars (`parameter_names`)
FLAG_NAMES = ("b_on", "floor_on", "L0_on", "L1_on")
PARAMETER_VECTORS: dict[str, tuple[str, ...]] = {
    "Cb": ("Cb_x", "Cb_y", "Cb_z"), "center": ("cx", "cy"),
    **{name: tuple(f"{name}_{c}" for c in "rgb") for name in ("ambient", "matA", "matB")},
    **{f"L{k}_pos": tuple(f"L{k}_{a}" for a in "xyz") for k in range(2)},
    **{f"L{k}_rgb": tuple(f"L{k}_{c}" for c in "rgb") for k in range(2)},
}


def _interval(low: float, high: float, low_open: bool) -> str:
    return f"{'(' if low_open else '['}{low:g}, {high:g}]"


def _fmt(v: tuple[float, ...]) -> str:
    return "(" + ", ".join(repr(c) for c in v) + ")"


class SceneError(ValueError):
    """A scene parameter breaks a rule of docs/scene.md §2; the message names both."""

    def __init__(self, parameter: str, rule: str):
        super().__init__(f"{parameter}: {rule}")
        self.parameter = parameter
        self.rule = rule

    def __reduce__(self) -> tuple:
        return SceneError, (self.parameter, self.rule)  # survives pickling (a Dask worker's error)


def _number(name: str, value: Any) -> float:
    """Any real number type (Python or numpy scalar), bools and complex refused; finite."""
    rule = "must be a finite real number"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise SceneError(name, f"{rule}, got {value!r}")
    try:
        number = float(value)
    except OverflowError:  # an int too large for a float
        raise SceneError(name, f"{rule}, got an integer of {len(str(abs(int(value))))} digits") from None
    if not math.isfinite(number):
        raise SceneError(name, f"{rule}, got {number!r}")
    return number


def _integer(value: Any) -> int | None:
    """An integral number (Python or numpy) as an int, or None if it is not one."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        return None
    return int(value)


def _items(name: str, value: Any, what: str) -> tuple[Any, ...]:
    """The components of an ordered sequence; a string, set or mapping is not one."""
    if isinstance(value, np.ndarray) and value.ndim >= 1:
        return tuple(value)  # along the first axis: numpy scalars, or rows of a (2, 2, 3) lights array
    if isinstance(value, (str, bytes, bytearray)) or not isinstance(value, Sequence):
        raise SceneError(name, f"must be {what}, got {value!r}")
    return tuple(value)


def _vector(name: str, value: Any, size: int) -> tuple[float, ...]:
    items = _items(name, value, f"a sequence of {size} numbers")
    if len(items) != size:
        raise SceneError(name, f"must have {size} components, got {len(items)}")
    return tuple(_number(f"{name}[{k}]", v) for k, v in enumerate(items))


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise SceneError(name, f"must be true or false, got {value!r}")
    return bool(value)


def _norm(v: tuple[float, ...]) -> float:
    return math.sqrt(sum(c * c for c in v))


def _sub(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, ...]:
    return tuple(p - q for p, q in zip(a, b))


def unmagnified_half(R: float, e: float) -> float:
    """Half-width of the default view window, docs/scene.md §1 with magnify = 1."""
    return 1.25 * e * R / math.sqrt(e * e - R * R)


@dataclasses.dataclass(frozen=True)
class Scene:
    """The chapter-4 scene; field names and defaults are docs/scene.md §2's."""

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
        lights = _items("lights", self.lights, "a sequence of two (position, colour) pairs")
        if len(lights) != 2:
            raise SceneError("lights", f"must hold exactly two lights, got {len(lights)}")
        checked = []
        for k, light in enumerate(lights):
            pair = _items(f"lights[{k}]", light, "a (position, colour) pair")
            if len(pair) != 2:
                raise SceneError(f"lights[{k}]", f"must be a (position, colour) pair, got {light!r}")
            checked.append((_vector(f"lights[{k}].position", pair[0], 3),
                            _vector(f"lights[{k}].colour", pair[1], 3)))
        return tuple(checked)  # type: ignore[return-value]

    def _check_rules(self) -> None:
        def need(ok: bool, name: str, rule: str) -> None:
            if not ok:
                raise SceneError(name, rule)

        self._check_working_range()
        need(self.e > self.R, "e", f"eye height must exceed R = {self.R} (eye outside A), got {self.e}")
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
        for k, (pos, _) in enumerate(self.lights):
            name = f"lights[{k}]"
            need(pos[2] > 0, name, f"light must lie above the floor (z > 0), got z = {pos[2]}")
            need(_norm(pos) > self.R, name, "light must lie outside sphere A")
            if self.b_on:
                need(_norm(_sub(pos, self.Cb)) > self.R2, name, "light must lie outside sphere B")
        for name in ("krA", "krB", "krf", "alpha"):
            v = getattr(self, name)
            need(0.0 <= v <= 1.0, name, f"must lie in [0, 1], got {v}")
        for name, allowed in (("model", MODELS), ("selftest", SELFTESTS)):
            value = getattr(self, name)
            need(isinstance(value, str) and value in allowed, name, f"must be one of {allowed}, got {value!r}")
            object.__setattr__(self, name, str(value))  # a numpy str_ becomes a str
        depth = _integer(self.depth)
        need(depth in DEPTHS, "depth", f"must be one of {DEPTHS}, got {self.depth!r}")
        object.__setattr__(self, "depth", depth)

    def _check_working_range(self) -> None:
        """docs/scene.md §2's working range, where float64 evaluation of the formulas is well conditioned."""
        for name, (low, high, low_open) in SCALAR_RANGE.items():
            v = getattr(self, name)
            if not ((low < v) if low_open else (low <= v)) or v > high:
                raise SceneError(name, f"must lie in {_interval(low, high, low_open)} "
                                       f"(docs/scene.md §2 working range), got {v!r}")
        colours = [(n, getattr(self, n)) for n in ("ambient", "matA", "matB")]
        colours += [(f"lights[{k}]", col) for k, (_, col) in enumerate(self.lights)]
        for name, col in colours:
            if not all(0.0 <= c <= MAX_COLOUR for c in col):
                raise SceneError(name, f"colour components must lie in {_interval(0.0, MAX_COLOUR, False)} "
                                       f"(docs/scene.md §2 working range), got {_fmt(col)}")
        places = [("Cb", self.Cb), ("center", self.center)]
        places += [(f"lights[{k}]", pos) for k, (pos, _) in enumerate(self.lights)]
        for name, pos in places:
            if not all(abs(c) <= MAX_COORDINATE for c in pos):
                raise SceneError(name, f"position components must be at most {MAX_COORDINATE:g} in magnitude "
                                       f"(docs/scene.md §2 working range), got {_fmt(pos)}")

    # --- construction -----------------------------------------------------
    @classmethod
    def preset(cls, name: str) -> Scene:
        """The scenes of docs/scene.md §11."""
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
            raise SceneError(sorted(unknown)[0], _not_a_parameter())
        return dataclasses.replace(self, **changes)

    def summary(self, limit: int = 160) -> str:
        """One line: the variant, then the fields that differ from docs/scene.md §2's defaults (for reprs)."""
        default = Scene()
        changed = [f"{f.name}={_short(getattr(self, f.name))}" for f in dataclasses.fields(self)
                   if f.name not in ("model", "selftest", "depth")
                   and getattr(self, f.name) != getattr(default, f.name)]
        text = f"{self.model}/{self.selftest}/depth {self.depth}, " + (", ".join(changed) or "defaults otherwise")
        return text if len(text) <= limit else text[: limit - 1] + "…"

    # --- the flat parameter vector the compiled kernel reads ----------------
    def __getstate__(self) -> dict:
        """Pickled (and copied) without the kernel caches: rebuilt where the scene is rendered (a cached
        parameter vector would come back writable, keyed by this machine's kernel file)."""
        return {k: v for k, v in self.__dict__.items() if not k.startswith("_kernel_")}

    def kernel_values(self) -> dict[str, float]:
        """Every number of the scene under the symbol name the front end uses (a copy: the scene is frozen)."""
        cached = self.__dict__.get("_kernel_values")
        if cached is None:
            cached = self._compute_kernel_values()
            object.__setattr__(self, "_kernel_values", cached)  # not a field: equality and repr ignore it
        return dict(cached)

    def _compute_kernel_values(self) -> dict[str, float]:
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

    @classmethod
    def parameter_names(cls) -> tuple[str, ...]:
        """Every differentiable scalar of a scene, named as in `kernel_values` (the switches left out)."""
        return tuple(name for name in cls().kernel_values() if name not in FLAG_NAMES)

    def with_parameters(self, values: dict[str, float]) -> Scene:
        """A validated copy with scalars changed by their `parameter_names` names (Cb_x, L0_r, cx, …)."""
        known = set(self.parameter_names())
        fields: dict[str, Any] = {}
        for name, value in values.items():
            if name not in known:
                raise SceneError(name, "is not a differentiable scene parameter (see Scene.parameter_names())")
            base, _, part = name.rpartition("_")
            if name in ("cx", "cy"):
                centre = list(fields.get("center", self.center))
                centre["xy".index(name[1])] = value
                fields["center"] = tuple(centre)
            elif base in ("Cb", "ambient", "matA", "matB"):
                vec = list(fields.get(base, getattr(self, base)))
                vec[("xyz" if base == "Cb" else "rgb").index(part)] = value
                fields[base] = tuple(vec)
            elif base in ("L0", "L1"):
                lights = [list(map(list, light)) for light in fields.get("lights", self.lights)]
                slot, index = (0, "xyz".index(part)) if part in "xyz" else (1, "rgb".index(part))
                lights[int(base[1])][slot][index] = value
                fields["lights"] = tuple(tuple(tuple(v) for v in light) for light in lights)
            else:
                fields[name] = value
        return self.replace(**fields)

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
            raise SceneError(unknown[0], _not_a_parameter())
        return cls(**data)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the scene as JSON, atomically (a reader never sees half a file), into an existing folder."""
        target = Path(path)
        if target.is_dir():
            raise ValueError(f"path: {os.fspath(path)} is a folder; name the scene file to write")
        if not target.parent.is_dir():
            raise ValueError(f"path: the folder {os.fspath(target.parent)} does not exist")
        write_atomic(target, (json.dumps(self.to_dict(), indent=2) + "\n").encode())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Scene:
        """Read a scene file; every failure (missing, a folder, binary, bad JSON) is a SceneError("scene")."""
        try:
            with open(path, "rb") as fh:
                raw = fh.read(MAX_SCENE_FILE_BYTES + 1)  # a bounded read: /dev/zero is not a scene
        except OSError as err:
            raise SceneError("scene", f"cannot read {os.fspath(path)}: {err.strerror or err}") from None
        if len(raw) > MAX_SCENE_FILE_BYTES:
            raise SceneError("scene", f"{os.fspath(path)} is larger than {MAX_SCENE_FILE_BYTES >> 20} MiB: "
                                      "not a scene file")
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise SceneError("scene", f"{os.fspath(path)} is not UTF-8 text (a scene file is JSON)") from None
        try:
            data = json.loads(text, object_pairs_hook=_pairs_once)
        except _RepeatedKey as err:  # json keeps the last of a repeated key silently
            raise SceneError("scene", f"{os.fspath(path)} gives {err.args[0]!r} more than once") from None
        except (ValueError, RecursionError) as err:  # JSONDecodeError, or a 5000-digit integer, or "[" * 10**5
            raise SceneError("scene", f"{os.fspath(path)} is not valid JSON: {err}") from None
        return cls.from_dict(data)


def _short(value: Any) -> str:
    if isinstance(value, tuple):
        return "(" + ", ".join(_short(v) for v in value) + ")"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _vector_of_flags(name: str, value: Any) -> tuple[bool, bool]:
    items = _items(name, value, "a sequence of two booleans")
    if len(items) != 2:
        raise SceneError(name, f"must hold two booleans, got {len(items)}")
    return tuple(_flag(f"{name}[{k}]", v) for k, v in enumerate(items))  # type: ignore[return-value]


def _refuse_unknown_names(init: Callable[..., None]) -> Callable[..., None]:
    """Wrap the dataclass __init__: a wrong name or count is a SceneError naming it, not a TypeError."""
    names = [f.name for f in dataclasses.fields(Scene)]

    @functools.wraps(init)
    def checked(self: Scene, *args: Any, **kwargs: Any) -> None:
        if len(args) > len(names):
            raise SceneError("Scene", f"takes at most {len(names)} positional parameters, got {len(args)}")
        for name in kwargs:
            if name not in names:
                raise SceneError(name, _not_a_parameter())
            if name in names[: len(args)]:
                raise SceneError(name, "given both by position and by name")
        init(self, *args, **kwargs)

    return checked


Scene.__init__ = _refuse_unknown_names(Scene.__init__)  # type: ignore[method-assign]


def _new_file_mode() -> int:
    """0o666 less the process umask, as open() would create a file (mkstemp's is 0o600)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return 0o666 & ~int(line.split()[1], 8)
    except OSError:  # pragma: no cover - not Linux
        pass
    return 0o644


class _RepeatedKey(Exception):
    pass


def _pairs_once(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _RepeatedKey(key)
        out[key] = value
    return out


def write_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write bytes to `path` through a temporary file and an atomic rename.

    The file gets the mode it had, or a new file's usual mode: not mkstemp's 0o600.
    """
    write_atomic_with(path, lambda fh: fh.write(data))


def write_atomic_with(path: str | os.PathLike[str], write: Callable[[BinaryIO], object]) -> None:
    """`write_atomic` for a writer that streams into the file (np.savez): `write(fh)` fills it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = path.stat().st_mode & 0o7777 if path.exists() else _new_file_mode()
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _not_a_parameter() -> str:
    """The rule for an unknown name, with the names there are (the HTTP API lists them too)."""
    return f"is not a scene parameter; the parameters are {', '.join(f.name for f in dataclasses.fields(Scene))}"
