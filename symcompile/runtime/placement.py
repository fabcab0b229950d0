"""Python's pool threads placed off the caller's CPU for the wake-up of a hand-off, in C.

Woken by a caller that had slept, a helper was put on the caller's own CPU and
preempted it: a two-thread 256² frame took as long as one thread's.  `place(tids)`
lets the threads `tids` run on every CPU the caller may except the one it is on;
a helper, once running, calls `release()` to be free again (runtime/loop.py's
`helpers`).  The native hand-off (runtime/pool.py) places its own threads with
the same rule (csrc/off_caller_cpu.h).  Linux only: elsewhere `place` changes
nothing and returns -1.  Compiled once per machine into the kernel cache by
`jit/build.py::build_extension` (csrc/placement.c).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from symcompile.jit.build import build_extension

SOURCE = Path(__file__).with_name("csrc") / "placement.c"  # the C, shipped as package data


@functools.cache
def module() -> Any:
    """The built extension (built on first use, then from the cache)."""
    return build_extension("symc_placement", SOURCE)
