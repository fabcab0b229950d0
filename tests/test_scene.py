"""Scene: SPEC §2 defaults, §11 presets, every rule enforced by name, JSON I/O."""

from __future__ import annotations

import json
import math
import os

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
