"""Kernel calls on several threads handed off in C: no Python between the caller and its helpers.

Handing a kernel call to Python threads costs a wake-up, the GIL and a future
per helper (tens of µs each: at 64², ~250 µs of work, two threads took as
long as one).  Here one C call does it all without the GIL: helpers are
native threads, each parked on its own futex word; the caller places them
off its own CPU (csrc/off_caller_cpu.h: woken by
a caller that had slept, a helper was put on the caller's CPU and preempted
it; a helper stays placed until the caller runs elsewhere, since moving a
thread can take milliseconds), publishes the job, rings only the helpers the
job asks for, runs the kernel itself on the shared tile counter, then
withdraws the helper slots nobody took (a helper still waking up never
touches the job) and waits only for the helpers that joined.  Its clocks go
back to the caller (`runtime/sharing.py` learns from them when helpers
pay).  Waking an idle CPU of a VM costs 50–300 µs, as the host allows
(`benchmarks/wake.py`, plain C): the floor of any hand-off, and why small
frames stay on one thread.

Linux only (futexes, thread affinity); elsewhere `available()` is false and
runtime/calls.py runs everything on the calling thread.  Python work shared out
(`runtime/calls.py::share`) runs on these helpers too, through a callback.  Helpers do not survive fork: a child
starts its own (`pthread_atfork`).  One hand-off at a time: a caller on another
Python thread that finds it `busy()` runs alone (runtime/calls.py) rather than
wait on the mutex for another thread's frame.
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Any

from symcompile.jit.build import build_extension

MAX_HELPERS = 255  # the C's too (-DSYMC_MAX_HELPERS): its arrays' size
SOURCE = Path(__file__).with_name("csrc") / "pool.c"  # the C, shipped as package data

_LINUX = sys.platform.startswith("linux")


def available() -> bool:
    """Native hand-offs need Linux's futexes and thread affinity."""
    return _LINUX


@functools.cache
def module() -> Any:
    """The built extension (built on first use, then from the cache)."""
    return build_extension("symc_pool", SOURCE, ("-pthread", f"-DSYMC_MAX_HELPERS={MAX_HELPERS}"))
