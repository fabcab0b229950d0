"""When helper threads join a call: runtime/sharing.py fed made-up and real clocks."""

from __future__ import annotations

import numpy as np
import pytest

from symcompile import Scene, render
from symcompile.runtime import pool, sharing
from symcompile.runtime.frame import scene_library, variant_of

US = 1000  # ns


@pytest.fixture
def clean():
    sharing.forget()
    yield
    sharing.forget()


def _teach(kernel: str, cost_ns: float, arrival_us: float, hand_off_us: float = 5, wait_us: float = 2) -> None:
    """Measurements as the loop reports them: one-thread calls, then shared calls of 10⁵ elements."""
    for _ in range(sharing.KEPT):
        sharing.learn_alone(kernel, 10_000, 10_000 * cost_ns * 1e-9)
        caller = 50_000 * cost_ns  # the caller did half of 10⁵ elements, the helper the other half
        sharing.learn_shared(kernel, 100_000, 1, (hand_off_us * US, caller, arrival_us * US, caller, wait_us * US))


def _hand_off(hand_off: float, arrival: float, wait: float = 0.0) -> sharing.HandOff:
    h = sharing.HandOff()
    h.add(hand_off, arrival, wait)
    return h


def test_the_model_halves_long_work_and_never_pays_for_a_helper_that_arrives_too_late():
    alone, shared = sharing.predicted(1000, 1e-6, 1e-6, 1, _hand_off(0.0, 0.0))
    assert alone == pytest.approx(1e-3) and shared == pytest.approx(0.5e-3)
    assert sharing.predicted(1000, 1e-6, 1e-6, 3, _hand_off(0.0, 0.0))[1] == pytest.approx(0.25e-3)
    # a helper arriving after a second: the caller is long done, the helper withdrawn
    alone, shared = sharing.predicted(1000, 1e-6, 1e-6, 1, _hand_off(5e-6, 1.0))
    assert shared == pytest.approx(alone + 5e-6)  # the hand-off's cost, no gain
    # helpers on cold caches: shared elements cost 1.5x
    assert sharing.predicted(1000, 1e-6, 1.5e-6, 1, _hand_off(0.0, 0.0))[1] == pytest.approx(0.75e-3)


def test_one_slow_hand_off_does_not_keep_later_calls_off_the_helpers(clean):
    _teach("k", cost_ns=10, arrival_us=10)
    sharing.learn_shared("k", 100_000, 1, (50_000 * US, 500 * US, 20 * US, 500 * US, 2 * US))  # 50 ms once
    assert sharing.share_out("k", 10_000, 1, 10**9)


def test_until_both_costs_are_known_the_fixed_threshold_decides(clean):
    assert not sharing.share_out("k", 999, 1, 1000) and sharing.share_out("k", 1000, 1, 1000)
    sharing.learn_alone("k", 1000, 1e-3)  # the kernel's cost, but no hand-off measured yet
    assert not sharing.share_out("k", 999, 1, 1000) and sharing.share_out("k", 1000, 1, 1000)


def test_with_learning_off_the_fixed_threshold_decides_whatever_was_measured(clean, monkeypatch):
    _teach("k", cost_ns=10, arrival_us=10)
    assert sharing.share_out("k", 10_000, 1, 10**9)
    monkeypatch.setattr(sharing, "LEARN", False)  # SYMCOMPILE_LEARN_THREADS=0
    assert not sharing.share_out("k", 10_000, 1, 10**9) and sharing.share_out("k", 10_000, 1, 10_000)


def test_a_100_us_call_is_shared_where_helpers_wake_fast_and_a_10_ms_one_always(clean):
    _teach("k", cost_ns=10, arrival_us=10)  # 10 ns an element: 10⁴ elements are 100 µs
    assert sharing.share_out("k", 10_000, 1, 10**9)
    assert sharing.share_out("k", 10**6, 1, 10**9)
    assert not sharing.share_out("k", 100, 1, 0)  # 1 µs: never, whatever the fixed threshold says


def test_a_long_call_is_shared_even_where_shared_calls_looked_dearer(clean):
    """Costs per element mix calls into reused outputs with calls faulting fresh outputs in."""
    _teach("k", cost_ns=10, arrival_us=300)
    for _ in range(sharing.SEEN):  # shared calls of 10⁶ elements seen at 3x the cost (fresh outputs)
        sharing.learn_shared("k", 10**6, 1, (5 * US, 15_000 * US, 300 * US, 15_000 * US, 0))
    assert sharing.share_out("k", 10**6, 1, 10**9)  # 10 ms alone against ~0.3 ms of hand-off
    assert not sharing.share_out("k", 2_000, 1, 0)  # 20 µs alone: helpers arriving after 300 µs never pay


@pytest.mark.parametrize(("shared_us", "shares"), [(70, True), (140, False)])
def test_where_the_model_calls_it_close_both_choices_are_timed_and_the_faster_taken(clean, shared_us, shares):
    _teach("k", cost_ns=10, arrival_us=300)  # helpers arrive after 300 µs: a 100 µs call is close
    for _ in range(sharing.SEEN_ENOUGH):
        assert sharing.share_out("k", 10_000, 1, 10**9)  # one thread was seen 9 times, shared never
        sharing.learn_shared("k", 10_000, 1, (5 * US, (shared_us - 5) * US, 20 * US, 40 * US, 0))
    assert [sharing.share_out("k", 10_000, 1, 10**9) for _ in range(10)] == [shares] * 10


def test_the_choice_not_taken_is_tried_again_every_so_often(clean):
    _teach("k", cost_ns=10, arrival_us=300)
    for _ in range(sharing.SEEN_ENOUGH):  # shared measured slower than one thread (140 against 100 µs)
        sharing.learn_shared("k", 10_000, 1, (5 * US, 135 * US, 20 * US, 40 * US, 0))
    decisions = [sharing.share_out("k", 10_000, 1, 10**9) for _ in range(2 * sharing.PROBE_EVERY)]
    assert decisions.count(True) == 2 and decisions[sharing.PROBE_EVERY - 1]
    # where helpers could not pay even arriving at once, no probe is made
    assert not any(sharing.share_out("k", 500, 1, 0) for _ in range(2 * sharing.PROBE_EVERY))


def test_the_native_hand_off_reports_its_clocks_and_render_learns_from_them(clean, monkeypatch):
    if not pool.available():
        pytest.skip("native hand-offs are Linux only")
    scene = Scene()
    one = render(scene, 256, 256, threads=1)
    kernel = scene_library(variant_of(scene)).path
    assert sharing._cost[kernel] > 0 and not sharing._hand_off.known()
    reported = []
    learn = sharing.learn_shared
    monkeypatch.setattr(sharing, "learn_shared", lambda *a: (reported.append(a), learn(*a)))
    two = render(scene, 256, 256, threads=2)  # 65536 pixels: shared by the fixed threshold
    assert np.array_equal(one.radiance, two.radiance) and np.array_equal(one.rcode, two.rcode)
    [(_, elements, helpers, (hand_off, caller, arrival, in_helpers, wait))] = reported
    assert elements == 65536 and helpers == 1 and hand_off > 0 and caller > 0 and wait >= 0
    h = sharing._hand_off
    assert h.hand_off > 0 and h.wait >= 0 and len(h.arrivals) == 1 and h.arrival > 0
    # the kernel's cost per element when shared: the caller's and the helpers' time in it, together
    # (not a ratio to the one-thread cost: on a loaded machine either call may be slowed at random)
    assert sharing._cost_shared[kernel] == pytest.approx((caller + in_helpers) * 1e-9 / elements)
    assert (in_helpers > 0) == (arrival >= 0)  # a helper that joined spent time in the kernel


def _learn_in_child() -> bool:
    sharing.learn_shared("k", 1000, 1, (1 * US, 10 * US, 5 * US, 10 * US, 0))
    return sharing._hand_off.known()


def test_a_forked_child_does_not_inherit_a_held_schedule_lock(clean):
    """Another thread inside learn_shared at the fork held the lock: the child's first shared call hung."""
    import multiprocessing

    with sharing._lock:  # as that thread would, at the moment of the fork
        with multiprocessing.get_context("fork").Pool(1) as workers:
            assert workers.apply_async(_learn_in_child).get(timeout=60)


def test_a_rendered_scene_pickles_without_its_kernel_caches(clean):
    import pickle

    scene = Scene.preset("mirror")
    first = render(scene, 48, 32, threads=1)
    assert "_kernel_scalars" in scene.__dict__  # the parameter vector is cached on the scene …
    again = pickle.loads(pickle.dumps(scene))
    assert again == scene and not any(k.startswith("_kernel_") for k in again.__dict__)  # … but not pickled
    assert np.array_equal(render(again, 48, 32, threads=1).radiance, first.radiance)
    assert not again.__dict__["_kernel_scalars"][scene_library(variant_of(again)).path].flags.writeable


def test_a_forced_choice_decides_whatever_was_learnt_and_is_restored(clean):
    """Tests that need a shared call force it: what the schedule learnt on this machine must not decide."""
    _teach("k", cost_ns=1, arrival_us=10_000)  # helpers arrive after 10 ms: they never pay for 10⁴ elements
    assert not any(sharing.share_out("k", 10_000, 1, 0) for _ in range(3 * sharing.PROBE_EVERY))
    with sharing.forced(True):
        assert all(sharing.share_out("k", 10_000, 1, 10**9) for _ in range(3 * sharing.PROBE_EVERY))
        with sharing.forced(False):
            assert not sharing.share_out("k", 10**9, 1, 0)
    assert not sharing.share_out("k", 10_000, 1, 0)
    with pytest.raises(TypeError, match="^share: must be True or False"):
        with sharing.forced(1):
            pass


def test_a_forced_shared_render_is_shared_after_the_schedule_learnt_it_would_not_pay(clean, monkeypatch):
    """The full suite failed on one machine: earlier tests had taught the schedule that a 200×150 frame
    stays on one thread, and a test that needed helper threads got none."""
    if not pool.available():
        pytest.skip("native hand-offs are Linux only")
    scene = Scene()
    one = render(scene, 200, 150, threads=1)
    kernel = scene_library(variant_of(scene)).path
    for _ in range(sharing.KEPT):  # a hand-off that costs a second: helpers never pay for a small frame
        sharing.learn_shared(kernel, 30_000, 1, (10**9, 10 * US, 10**9, 10 * US, 0))
    shared_calls = []
    learn = sharing.learn_shared
    monkeypatch.setattr(sharing, "learn_shared", lambda *a: (shared_calls.append(a[1]), learn(*a)))
    render(scene, 200, 150, threads=2)
    assert shared_calls == [] and not sharing.share_out(kernel, 30_000, 1, 0)
    with sharing.forced(True):
        two = render(scene, 200, 150, threads=2)
    assert shared_calls == [30_000]  # the hand-off reported its clocks: helpers ran
    assert np.array_equal(one.radiance, two.radiance)
