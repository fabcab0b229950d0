"""Scene: docs/scene.md §2 defaults, §11 presets, every rule enforced by name, JSON I/O."""

from __future__ import annotations

import json
import math
import os
from fractions import Fraction

import numpy as np
import pytest

from symcompile.scene import Scene, SceneError


def test_defaults_are_the_chapters_sc4():
    s = Scene()
    assert (s.R, s.e, s.Cb, s.R2) == (1.0, 4.0, (0.5, 0.5, 1.3), 0.32)
    assert s.lights == (((5.0, 5.0, 10.0), (1.0, 1.0, 1.0)), ((-6.0, 2.0, 8.0), (0.9, 0.65, 0.25)))
    assert (s.model, s.selftest, s.depth, s.magnify, s.center) == ("blinn", "strict", 1, 1.0, (0.0, 0.0))
    assert Scene.preset("chapter4") == s


def test_presets():
    m = Scene.preset("mirror")
    assert (m.Cb, m.R2, m.magnify) == ((1.7, 0.0, 0.8), 0.5, 2.0)
    mo = Scene.preset("moire")
    assert (mo.krA, mo.krf, mo.alpha, mo.magnify, mo.center) == (0.9, 0.9, 0.45, 0.2, (0.0, -1.0))
    assert mo.replace(krA=0.15, krf=0.55, alpha=0.25, magnify=1.0, center=(0.0, 0.0)) == Scene()
    with pytest.raises(SceneError, match="preset"):
        Scene.preset("nope")


def test_scene_is_immutable_and_normalised():
    s = Scene(Cb=[1, 1, 2], lights=[[[5, 5, 10], [1, 1, 1]], [[-6, 2, 8], [1, 1, 1]]])
    assert s.Cb == (1.0, 1.0, 2.0) and isinstance(s.lights[0][0], tuple)
    with pytest.raises(AttributeError):
        s.R = 2.0  # type: ignore[misc]
    assert hash(s) == hash(Scene(**{f: getattr(s, f) for f in s.__dataclass_fields__}))


BAD = [
    ("R", dict(R=0.0)), ("R", dict(R=-1.0)), ("R2", dict(R2=0.0)), ("R2", dict(R2=-0.2)),
    ("e", dict(e=0.5)),  # eye inside A
    ("Cb", dict(Cb=(0.0, 0.0, 3.9), R2=0.5)),  # eye inside B
    ("Cb", dict(Cb=(0.5, 0.5, 0.5))),  # A and B overlap
    ("Cb", dict(Cb=(2.0, 0.0, 0.1))),  # B below the floor
    ("lights[0]", dict(lights=(((0.0, 0.0, 0.5), (1, 1, 1)), ((-6, 2, 8), (1, 1, 1))))),  # inside A
    ("lights[1]", dict(lights=(((5, 5, 10), (1, 1, 1)), ((0.5, 0.5, 1.3), (1, 1, 1))))),  # inside B
    ("lights[0]", dict(lights=(((5, 5, -1.0), (1, 1, 1)), ((-6, 2, 8), (1, 1, 1))))),  # below floor
    ("lights[0]", dict(lights=(((5, 5, 10), (-1, 1, 1)), ((-6, 2, 8), (1, 1, 1))))),  # negative colour
    ("lights", dict(lights=(((5, 5, 10), (1, 1, 1)),))),
    ("krf", dict(krf=1.5)), ("krA", dict(krA=-0.1)), ("krB", dict(krB=2.0)),
    ("alpha", dict(alpha=-0.01)), ("alpha", dict(alpha=1.01)),
    ("R", dict(R=math.nan)), ("e", dict(e=math.inf)), ("Cb[2]", dict(Cb=(0.5, 0.5, math.nan))),
    ("shin", dict(shin=0.0)), ("eps", dict(eps=0.0)), ("magnify", dict(magnify=0.0)),
    ("magnify", dict(magnify=-2.0)), ("center[1]", dict(center=(0.0, math.inf))),
    ("model", dict(model="lambert")), ("selftest", dict(selftest="loose")),
    ("depth", dict(depth=3)), ("depth", dict(depth=1.0)), ("b_on", dict(b_on=1)),
    ("lights_on", dict(lights_on=(True,))), ("R", dict(R="1.0")),
]


@pytest.mark.parametrize(("parameter", "fields"), BAD, ids=[f"{p}:{sorted(f)[0]}" for p, f in BAD])
def test_every_rule_is_enforced_by_name(parameter, fields):
    with pytest.raises(SceneError) as err:
        Scene(**fields)
    assert err.value.parameter == parameter
    assert str(err.value).startswith(f"{parameter}: ")


def test_rules_about_b_apply_only_when_b_exists():
    Scene(b_on=False, Cb=(0.5, 0.5, 0.5))  # B overlapping A is irrelevant without B
    with pytest.raises(SceneError, match="Cb"):
        Scene(b_on=True, Cb=(0.5, 0.5, 0.5))


def test_replace_validates_and_rejects_unknown_names():
    with pytest.raises(SceneError, match="R2"):
        Scene().replace(R2=-1.0)
    with pytest.raises(SceneError, match="radius"):
        Scene().replace(radius=2.0)


def test_json_round_trip(tmp_path):
    s = Scene.preset("moire").replace(model="phong", lights_on=(True, False))
    path = tmp_path / "scene.json"
    s.save(path)
    assert Scene.load(path) == s
    assert json.loads(path.read_text())["model"] == "phong"
    assert not list(tmp_path.glob(".*tmp"))  # the atomic write left no temporary behind
    # a folder as the path was an OSError from the rename; a missing folder was created silently
    with pytest.raises(ValueError, match="^path: .* is a folder; name the scene file"):
        s.save(tmp_path)
    with pytest.raises(ValueError, match="^path: the folder .*nope does not exist"):
        s.save(tmp_path / "nope" / "s.json")
    assert not (tmp_path / "nope").exists()


def test_atomic_writes_keep_the_usual_file_mode(tmp_path):
    old = os.umask(0o022)
    try:
        fresh = tmp_path / "fresh.json"
        Scene().save(fresh)
        assert fresh.stat().st_mode & 0o777 == 0o644  # as open() would make it, not mkstemp's 0o600
        fresh.chmod(0o640)
        Scene().save(fresh)
        assert fresh.stat().st_mode & 0o777 == 0o640  # an existing file keeps its mode
    finally:
        os.umask(old)


def test_bad_files_are_refused_by_name(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(SceneError, match="scene"):
        Scene.load(bad)
    bad.write_text(json.dumps({"R": 1.0, "colour": 3}))
    with pytest.raises(SceneError, match="colour"):
        Scene.load(bad)
    bad.write_text(json.dumps({"R": -1.0}))
    with pytest.raises(SceneError, match="R"):
        Scene.load(bad)
    bad.write_text('{"krf": 0.2, "R": 1.0, "krf": 0.9}')  # json.loads kept the last silently
    with pytest.raises(SceneError, match="bad.json gives 'krf' more than once"):
        Scene.load(bad)


# --- docs/scene.md §2's working range ------------------------------------------------------------------------
OUT_OF_RANGE = [
    ("R", dict(R=1e-200, e=1e-199)), ("R", dict(R=2e3, e=3e3)), ("R2", dict(R2=5e-4)), ("R2", dict(R2=1e80)),
    ("e", dict(e=1e4)), ("magnify", dict(magnify=1e300)), ("magnify", dict(magnify=5e-5)),
    ("Cb", dict(Cb=(1e200, 0.0, 1.0))), ("Cb", dict(Cb=(0.0, -2e4, 1.3))), ("center", dict(center=(1e200, 0.0))),
    ("center", dict(center=(0.0, -1.5e4))),
    ("lights[1]", dict(lights=(((5, 5, 10), (1, 1, 1)), ((-6, 2, 2e4), (1, 1, 1))))),
    ("lights[0]", dict(lights=(((5, 5, 10), (1, 1, 1e4)), ((-6, 2, 8), (1, 1, 1))))),
    ("ambient", dict(ambient=(1.7e308, 0.1, 0.1))), ("matA", dict(matA=(0.5, 1001.0, 0.5))),
    ("matB", dict(matB=(-0.1, 0.5, 0.5))), ("ka", dict(ka=2e3)), ("kd", dict(kd=-1.0)), ("ks", dict(ks=1e4)),
    ("shin", dict(shin=2e4)), ("shin", dict(shin=-1.0)), ("eps", dict(eps=0.2)), ("eps", dict(eps=-1e-4)),
]


@pytest.mark.parametrize(("parameter", "fields"), OUT_OF_RANGE, ids=[f"{p}:{f}" for p, f in OUT_OF_RANGE])
def test_the_working_range_is_enforced_by_name(parameter, fields):
    with pytest.raises(SceneError) as err:
        Scene(**fields)
    assert err.value.parameter == parameter
    assert "must lie in" in err.value.rule or "at most 10000 in magnitude" in err.value.rule


def test_the_edges_of_the_working_range_are_inside_it():
    Scene(R=1e-3, e=1e3, R2=1e-3, Cb=(1e4, -1e4, 1e4), magnify=1e-4, shin=1e4, eps=0.1,
          ambient=(1e3, 0.0, 1e3), matA=(1e3,) * 3, matB=(0.0,) * 3, ka=1e3, kd=0.0, ks=1e3,
          lights=(((1e4, 1e4, 1e4), (1e3, 1e3, 1e3)), ((-1e4, 0.0, 1e-300), (0.0, 0.0, 0.0))), center=(1e4, -1e4))
    Scene(R=math.nextafter(1e3, 0), e=1e3, b_on=False, magnify=1e4, shin=5e-324, eps=5e-324,
          lights=(((5e3, 5e3, 1e4), (1, 1, 1)), ((-6e3, 2e3, 8e3), (1, 1, 1))))


# --- number types, vectors, names ---------------------------------------------------------------------
def test_any_real_number_type_is_a_number():
    s = Scene(R=np.float32(0.5), e=np.int64(4), R2=np.float16(0.25), shin=np.uint16(16), ka=Fraction(1, 10),
              Cb=np.array([1.0, 1.0, 2.0]), center=[np.float64(0.1), 0], depth=np.int64(2), b_on=np.bool_(True),
              lights=np.array([[[5, 5, 10], [1, 1, 1]], [[-6, 2, 8], [1, 1, 1]]]))
    assert s == Scene(R=0.5, e=4.0, R2=0.25, shin=16.0, ka=0.1, Cb=(1.0, 1.0, 2.0), center=(0.1, 0.0), depth=2,
                      lights=(((5, 5, 10), (1, 1, 1)), ((-6, 2, 8), (1, 1, 1))))
    assert type(s.R) is float and type(s.depth) is int and type(s.b_on) is bool and type(s.Cb[0]) is float
    assert hash(s) == hash(s.replace())


@pytest.mark.parametrize("value", [True, np.bool_(False), 1 + 0j, np.complex128(1.0), "1.0", None, [1.0]])
def test_bools_complex_and_strings_are_not_numbers(value):
    with pytest.raises(SceneError, match=r"^R: must be a finite real number, got "):
        Scene(R=value)


def test_nan_as_text_and_as_a_number_break_the_same_rule():
    messages = []
    for value in ("nan", math.nan, np.float32("nan"), "NaN", math.inf, 10**400):
        with pytest.raises(SceneError) as err:
            Scene(ks=value)
        messages.append(err.value.rule)
    assert all(m.startswith("must be a finite real number, got ") for m in messages), messages


@pytest.mark.parametrize(("fields", "message"), [
    (dict(Cb="abc"), "Cb: must be a sequence of 3 numbers, got 'abc'"),
    (dict(Cb={0.5, 1.5, 2.5}), "Cb: must be a sequence of 3 numbers, got {"),
    (dict(Cb={"x": 1, "y": 2, "z": 3}), "Cb: must be a sequence of 3 numbers, got {'x': 1"),
    (dict(Cb=b"abc"), "Cb: must be a sequence of 3 numbers, got b'abc'"),
    (dict(center=iter([0.0, 0.0])), "center: must be a sequence of 2 numbers, got <"),
    (dict(lights="ab"), "lights: must be a sequence of two (position, colour) pairs, got 'ab'"),
    (dict(lights=("ab", "cd")), "lights[0]: must be a (position, colour) pair, got 'ab'"),
    (dict(lights_on="ab"), "lights_on: must be a sequence of two booleans, got 'ab'"),
    (dict(Cb=(0.5, 0.5)), "Cb: must have 3 components, got 2"),
])
def test_strings_sets_and_mappings_are_not_vectors(fields, message):
    with pytest.raises(SceneError) as err:
        Scene(**fields)
    assert str(err.value).startswith(message)


def test_unknown_and_doubled_parameters_are_scene_errors():
    with pytest.raises(SceneError) as err:
        Scene(foo=1)
    assert err.value.parameter == "foo" and str(err.value).startswith("foo: is not a scene parameter; the parameters "
                                                                      "are R, e, Cb, R2,")
    assert "lights_on" in str(err.value) and "krf" in str(err.value)  # every name: `--set foo=1` listed none
    with pytest.raises(SceneError, match="^R: given both by position and by name"):
        Scene(1.0, R=2.0)
    with pytest.raises(SceneError, match="^Scene: takes at most 25 positional parameters"):
        Scene(*range(26))
    assert Scene(2.0, 6.0, (3.0, 0.0, 1.0)) == Scene(R=2.0, e=6.0, Cb=(3.0, 0.0, 1.0))


def test_summary_names_the_variant_and_what_differs_from_the_defaults():
    assert Scene().summary() == "blinn/strict/depth 1, defaults otherwise"
    text = Scene.preset("mirror").replace(model="phong").summary()
    assert text == "phong/strict/depth 1, Cb=(1.7, 0, 0.8), R2=0.5, magnify=2"
    assert len(Scene(ambient=(0.123456789,) * 3, matA=(0.3,) * 3, matB=(0.2,) * 3, ka=0.2, kd=0.2, ks=0.2,
                     center=(0.1, 0.1), magnify=1.5, krA=0.5, krB=0.5, krf=0.5, alpha=0.5).summary()) <= 160


@pytest.mark.parametrize(("content", "message"), [
    (None, "cannot read {path}: No such file or directory"),
    ("dir", "cannot read {path}: Is a directory"),
    (b"\x89PNG\r\n\x1a\n\xff\xfe", "{path} is not UTF-8 text (a scene file is JSON)"),
    (b"[" * 100_000, "{path} is not valid JSON: maximum recursion depth"),
    (b'{"R": ' + b"1" * 5000 + b"}", "{path} is not valid JSON: Exceeds the limit"),
    (b" " * (2 << 20), "{path} is larger than 1 MiB: not a scene file"),
])
def test_unreadable_scene_files_are_refused_as_scene(tmp_path, content, message):
    path = tmp_path / "s.json"
    if content == "dir":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    with pytest.raises(SceneError) as err:
        Scene.load(path)
    assert err.value.parameter == "scene" and err.value.rule.startswith(message.format(path=path))
