"""Shared fixtures: scene generators for property tests."""

from __future__ import annotations

import pytest
from hypothesis import strategies as st

from symcompile.runtime import sharing
from symcompile.scene import Scene, SceneError


@pytest.fixture
def helpers_join():
    """Helper threads join every call the test makes with threads > 1, whatever the schedule learnt.

    Whether they would otherwise depends on the machine and on the tests run before
    (runtime/sharing.py learns from every call): a test of what shared calls do must
    not leave that to chance.
    """
    with sharing.forced(True):
        yield


def _unit() -> st.SearchStrategy[float]:
    return st.floats(0.0, 1.0)


@st.composite
def valid_scenes(draw: st.DrawFn, selftests: tuple[str, ...] = ("strict", "hack")) -> Scene:
    """Random scenes that satisfy docs/scene.md §2: radii, eye, positions, lights, weights, shininess."""
    R = draw(st.floats(0.3, 2.0))
    e = R * draw(st.floats(1.3, 6.0))
    R2 = draw(st.floats(0.1, 1.0))
    Cb = (draw(st.floats(-3, 3)), draw(st.floats(-3, 3)), draw(st.floats(R2, 3.0)))
    lights = tuple(((draw(st.floats(-10, 10)), draw(st.floats(-10, 10)), draw(st.floats(0.5, 12))),
                    (draw(st.floats(0, 1.2)), draw(st.floats(0, 1.2)), draw(st.floats(0, 1.2))))
                   for _ in range(2))
    fields = dict(
        R=R, e=e, R2=R2, Cb=Cb, lights=lights,
        matA=(draw(_unit()), draw(_unit()), draw(_unit())),
        matB=(draw(_unit()), draw(_unit()), draw(_unit())),
        ka=draw(st.floats(0, 0.3)), kd=draw(_unit()), ks=draw(_unit()),
        shin=draw(st.sampled_from([1.0, 4.5, 16.0, 32.0, 100.0, 250.0])),
        model=draw(st.sampled_from(["blinn", "phong"])),
        selftest=draw(st.sampled_from(selftests)),
        krA=draw(_unit()), krB=draw(_unit()), krf=draw(_unit()), alpha=draw(_unit()),
        depth=draw(st.sampled_from([0, 1, 2])),
        magnify=draw(st.floats(0.5, 2.0)),
        center=(draw(st.floats(-0.5, 0.5)), draw(st.floats(-0.5, 0.5))),
        b_on=draw(st.booleans()), floor_on=draw(st.booleans()),
        lights_on=(draw(st.booleans()), draw(st.booleans())),
    )
    try:
        return Scene(**fields)
    except SceneError:
        from hypothesis import assume

        assume(False)
        raise  # unreachable


@pytest.fixture(scope="session")
def chapter4() -> Scene:
    return Scene()
