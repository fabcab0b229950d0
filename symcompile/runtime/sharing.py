"""When helper threads pay: learnt from the calls themselves, not from a fixed size.

A helper adds a core only after it has woken, and waking an idle vCPU of the
VM this was measured on took ~50 µs at one hour and ~250 µs at another
(`benchmarks/wake.py`); a kernel's cost per element differs by a factor of
hundreds between a one-line expression and the scene.  So a fixed threshold
in elements is wrong for most kernels at most times.  Every call teaches two
numbers instead:

- per kernel, its seconds per element (one-thread calls: their time; shared
  calls: the caller's and the helpers' time in the kernel, from the C
  hand-off's clocks, `runtime/pool.py`);
- per process, what a hand-off costs: placing and waking the helpers, how
  long after the wake-up the first helper starts, and the caller's wait for
  the helpers' last tiles.

With one thread the call takes T1 = elements × cost.  With k helpers arriving
after a it takes about hand_off + a + (T1' − a)/(k + 1) + wait, a capped at
T1 (a helper that never arrives is withdrawn) and T1' the work at the cost
per element measured in shared calls: a helper on cold caches, reading data
the caller's core last touched, is slower than the caller alone, and at small
sizes that decides.  Helpers are woken when that is below `GAIN` × T1.
Until a kernel's cost and a hand-off have been seen once, the caller's fixed
threshold decides (and always where the environment
has SYMCOMPILE_LEARN_THREADS=0, read at import).

Where one thread's work is `CLEAR` times the hand-off's fixed costs, helpers
join without asking (they risk at most a twentieth, and a kernel's measured
costs per element mix calls into reused outputs with calls whose fresh outputs
fault their pages in: a 10⁵-point pendulum call then looked 3x dearer shared).
The model misses what a small call pays after the process slept (the first
work after a 50 ms pause ran on cold caches: a tiny numpy operation took 71
instead of 4 µs, `benchmarks/wake.py`), and such calls are where the choice
is close.  So the model only opens: per kernel and size class (a factor √2 of
elements), the last `SEEN` times of each choice, per element, decide once
both have `SEEN_ENOUGH`; where the model calls it close (within `CLOSE`),
the choice seen less often is tried until then.  The choice not taken is
tried again every `PROBE_EVERY` decisions (where it could pay at all), so an
estimate made while the host woke vCPUs slowly does not keep small frames on
one thread once it wakes them fast, nor the reverse.

The results never depend on this: a kernel's outputs are the same bits on
any number of threads (tests/test_jit.py).
"""

from __future__ import annotations

import contextlib
import os
import statistics
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass, field

from symcompile.locks import ProcessLock

LEARN = os.environ.get("SYMCOMPILE_LEARN_THREADS", "1") != "0"  # "0": the fixed thresholds alone, always
GAIN = 0.95  # helpers must save at least 5 %: near a tie one thread leaves the other cores free
PROBE_EVERY = 64  # decisions for one choice, with the other not measured since, before the other is tried
KEPT = 9  # the median of this many recent shared calls is the estimate (one slow wake-up is noise)
MIN_ELEMENTS = 64  # fewer stay on the caller's thread, unmeasured (a 4×4 frame: helpers never pay)
SEEN, SEEN_ENOUGH = 5, 3  # times kept per kernel, size class and choice; how many decide
CLOSE = 1.5  # the model's two predictions within this factor: measure both choices
CLEAR = 20  # one thread's work this many times a hand-off's fixed costs: shared, whatever was measured
SMOOTHING = 0.25  # weight of a new observation in the running mean of a kernel's cost


def _smoothed(old: float | None, new: float) -> float:
    return new if old is None else old + SMOOTHING * (new - old)


def _recent() -> deque:
    return deque(maxlen=KEPT)


@dataclass
class HandOff:
    """What sharing out costs in this process, in seconds: the medians of recent shared calls
    (kept up to date as calls report, so a decision reads three numbers)."""

    hand_offs: deque = field(default_factory=_recent)
    arrivals: deque = field(default_factory=_recent)
    waits: deque = field(default_factory=_recent)
    hand_off: float = 0.0
    arrival: float = 0.0
    wait: float = 0.0

    def known(self) -> bool:
        return bool(self.arrivals)

    def add(self, hand_off: float, arrival: float, wait: float) -> None:
        self.hand_offs.append(hand_off)
        self.arrivals.append(arrival)
        self.waits.append(wait)
        self.hand_off, self.arrival, self.wait = (statistics.median(d) for d in
                                                  (self.hand_offs, self.arrivals, self.waits))


class Seen:
    """The last `SEEN` seconds per element of one choice at one size class, and their median."""

    __slots__ = ("times", "median")

    def __init__(self) -> None:
        self.times: deque = deque(maxlen=SEEN)
        self.median = 0.0

    def add(self, seconds_per_element: float) -> None:
        self.times.append(seconds_per_element)
        self.median = statistics.median(self.times)


def size_class(elements: int) -> int:
    """Elements in steps of √2 (2 log₂ elements, rounded down)."""
    return (elements * elements).bit_length()


_hand_off = HandOff()
_seen_alone: dict[tuple, Seen] = {}  # (kernel, size class)
_seen_shared: dict[tuple, Seen] = {}  # (kernel, size class, helpers)
_taken = {False: 0, True: 0}  # decisions for one choice since the other was last tried
_cost: dict[object, float] = {}  # seconds per element, per kernel, from one-thread calls
_cost_shared: dict[object, float] = {}  # the same from shared calls (the caller's and helpers' time)
_lock = ProcessLock()  # a forked child gets its own: another thread may hold this one at the fork
_forced: bool | None = None  # set by `forced`: the one choice, whatever was learnt


@contextlib.contextmanager
def forced(share: bool) -> Iterator[None]:
    """Helpers join every call of `MIN_ELEMENTS` or more (True) or none (False) while inside.

    For tests and timings that need one choice: what this process has learnt
    depends on the machine and on what ran before, and must not decide whether a
    test's call is shared.  A child forked inside keeps the choice.
    """
    global _forced
    if not isinstance(share, bool):
        raise TypeError(f"share: must be True or False, got {type(share).__name__}")
    before, _forced = _forced, share
    try:
        yield
    finally:
        _forced = before


def predicted(elements: int, alone_cost: float, shared_cost: float, helpers: int,
              hand_off: HandOff) -> tuple[float, float]:
    """(one thread, shared) seconds for `elements` of a kernel costing `alone_cost` each on one thread
    and `shared_cost` each (the caller's and the helpers' time together) when shared."""
    alone = elements * alone_cost
    arrival = min(hand_off.arrival, alone)
    work = max(elements * shared_cost - arrival, 0.0)
    return alone, hand_off.hand_off + arrival + work / (helpers + 1) + hand_off.wait


def _costs(kernel: object) -> tuple[float, float] | None:
    alone, shared = _cost.get(kernel), _cost_shared.get(kernel)
    if alone is None and shared is None:
        return None
    return alone or shared, shared or alone  # type: ignore[return-value]


def share_out(kernel: object, elements: int, helpers: int, fixed_threshold: int) -> bool:
    """Whether `helpers` (≥ 1) helper threads should join a call of `elements` elements of `kernel`."""
    if _forced is not None:
        return _forced
    costs = _costs(kernel)
    if not LEARN or costs is None or not _hand_off.known():
        return elements >= fixed_threshold
    alone, shared = predicted(elements, *costs, helpers, _hand_off)
    if alone > CLEAR * (_hand_off.hand_off + _hand_off.arrival + _hand_off.wait):
        return True  # sharing risks at most a twentieth; the costs per element mix calls with fresh outputs
    cls = size_class(elements)
    seen_alone, seen_shared = _seen_alone.get((kernel, cls)), _seen_shared.get((kernel, cls, helpers))
    n_alone = len(seen_alone.times) if seen_alone else 0
    n_shared = len(seen_shared.times) if seen_shared else 0
    if n_alone >= SEEN_ENOUGH and n_shared >= SEEN_ENOUGH:
        alone, shared = seen_alone.median * elements, seen_shared.median * elements  # type: ignore[union-attr]
    elif max(alone, shared) < CLOSE * min(alone, shared):
        return n_shared < n_alone  # close by the model: measure the choice seen less
    choice = shared < GAIN * alone
    _taken[choice] += 1
    if _taken[choice] < PROBE_EVERY:
        return choice
    _taken[choice] = 0
    if choice:  # a one-thread probe only where the choice was close, the shared one where helpers could pay
        return shared < alone / CLOSE
    return _hand_off.hand_off + alone / (helpers + 1) + _hand_off.wait < GAIN * alone


def learn_alone(kernel: object, elements: int, seconds: float) -> None:
    """A one-thread call of `elements` took `seconds`."""
    if elements > 0:  # no lock: under the GIL a lost update of a running mean is harmless
        _cost[kernel] = _smoothed(_cost.get(kernel), seconds / elements)
        if elements >= MIN_ELEMENTS:
            _seen(_seen_alone, (kernel, size_class(elements))).add(seconds / elements)
            _taken[True] = 0


def learn_shared(kernel: object, elements: int, helpers: int, clocks: tuple[int, int, int, int, int]) -> None:
    """A shared call's clocks from `runtime/pool.py` (ns: hand-off, caller, arrival or −1, helpers, wait)."""
    hand_off, caller, arrival, in_helpers, wait = (c * 1e-9 for c in clocks)
    with _lock:
        if elements > 0:
            _cost_shared[kernel] = _smoothed(_cost_shared.get(kernel), (caller + in_helpers) / elements)
            _seen(_seen_shared, (kernel, size_class(elements), helpers)).add((hand_off + caller + wait) / elements)
        # no helper arrived while the caller worked: it would have arrived later than that
        _hand_off.add(hand_off, arrival if arrival >= 0 else caller, wait)
        _taken[False] = 0


def _seen(table: dict[tuple, Seen], key: tuple) -> Seen:
    seen = table.get(key)
    if seen is None:
        seen = table[key] = Seen()
    return seen


def forget() -> None:
    """Drop everything learnt (tests; a forked child keeps its parent's estimates otherwise, which is fine)."""
    global _hand_off
    with _lock:
        _cost.clear()
        _cost_shared.clear()
        _seen_alone.clear()
        _seen_shared.clear()
        _taken.update({False: 0, True: 0})
        _hand_off = HandOff()
