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
threshold decides, as before this module.  A decision against helpers is
revisited every `PROBE_EVERY` calls by sharing anyway, so an estimate made
while the host woke vCPUs slowly does not keep small frames on one thread
once it wakes them fast.

The results never depend on this: a kernel's outputs are the same bits on
any number of threads (tests/test_jit.py).
"""

from __future__ import annotations

import statistics
import threading
from collections import deque
from dataclasses import dataclass, field

GAIN = 0.95  # helpers must save at least 5 %: near a tie one thread leaves the other cores free
PROBE_EVERY = 64  # calls decided against helpers before one shares anyway, to re-measure the hand-off
KEPT = 9  # the median of this many recent shared calls is the estimate (one slow wake-up is noise)
SMOOTHING = 0.25  # weight of a new observation in the running mean of a kernel's cost


def _smoothed(old: float | None, new: float) -> float:
    return new if old is None else old + SMOOTHING * (new - old)


def _recent() -> deque:
    return deque(maxlen=KEPT)


@dataclass
class HandOff:
    """What sharing out costs in this process, in seconds: the medians of recent shared calls."""

    hand_offs: deque = field(default_factory=_recent)
    arrivals: deque = field(default_factory=_recent)
    waits: deque = field(default_factory=_recent)
    declined: int = 0  # decisions against helpers since the last shared call

    def known(self) -> bool:
        return bool(self.arrivals)

    def hand_off(self) -> float:
        return statistics.median(self.hand_offs) if self.hand_offs else 0.0

    def arrival(self) -> float:
        return statistics.median(self.arrivals) if self.arrivals else 0.0

    def wait(self) -> float:
        return statistics.median(self.waits) if self.waits else 0.0


_hand_off = HandOff()
_cost: dict[object, float] = {}  # seconds per element, per kernel, from one-thread calls
_cost_shared: dict[object, float] = {}  # the same from shared calls (the caller's and helpers' time)
_lock = threading.Lock()


def predicted(elements: int, alone_cost: float, shared_cost: float, helpers: int,
              hand_off: HandOff) -> tuple[float, float]:
    """(one thread, shared) seconds for `elements` of a kernel costing `alone_cost` each on one thread
    and `shared_cost` each (the caller's and the helpers' time together) when shared."""
    alone = elements * alone_cost
    arrival = min(hand_off.arrival(), alone)
    work = max(elements * shared_cost - arrival, 0.0)
    return alone, hand_off.hand_off() + arrival + work / (helpers + 1) + hand_off.wait()


def _costs(kernel: object) -> tuple[float, float] | None:
    alone, shared = _cost.get(kernel), _cost_shared.get(kernel)
    if alone is None and shared is None:
        return None
    return alone or shared, shared or alone  # type: ignore[return-value]


def share_out(kernel: object, elements: int, helpers: int, fixed_threshold: int) -> bool:
    """Whether `helpers` (≥ 1) helper threads should join a call of `elements` elements of `kernel`."""
    costs = _costs(kernel)
    if costs is None or not _hand_off.known():
        return elements >= fixed_threshold
    alone, shared = predicted(elements, *costs, helpers, _hand_off)
    if shared < GAIN * alone:
        return True
    with _lock:
        _hand_off.declined += 1
        if _hand_off.declined < PROBE_EVERY:
            return False
        _hand_off.declined = 0
    # a probe: worth it only where helpers could pay at all, were they to arrive at once
    return _hand_off.hand_off() + alone / (helpers + 1) + _hand_off.wait() < GAIN * alone


def learn_alone(kernel: object, elements: int, seconds: float) -> None:
    """A one-thread call of `elements` took `seconds`."""
    if elements > 0:  # no lock: under the GIL a lost update of a running mean is harmless
        old = _cost.get(kernel)
        _cost[kernel] = seconds / elements if old is None else old + SMOOTHING * (seconds / elements - old)


def learn_shared(kernel: object, elements: int, clocks: tuple[int, int, int, int, int]) -> None:
    """A shared call's clocks from `runtime/pool.py` (ns: hand-off, caller, arrival or −1, helpers, wait)."""
    hand_off, caller, arrival, in_helpers, wait = (c * 1e-9 for c in clocks)
    with _lock:
        if elements > 0:
            _cost_shared[kernel] = _smoothed(_cost_shared.get(kernel), (caller + in_helpers) / elements)
        _hand_off.hand_offs.append(hand_off)
        _hand_off.waits.append(wait)
        # no helper arrived while the caller worked: it would have arrived later than that
        _hand_off.arrivals.append(arrival if arrival >= 0 else caller)
        _hand_off.declined = 0


def forget() -> None:
    """Drop everything learnt (tests; a forked child keeps its parent's estimates otherwise, which is fine)."""
    global _hand_off
    with _lock:
        _cost.clear()
        _cost_shared.clear()
        _hand_off = HandOff()
