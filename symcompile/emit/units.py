"""The pieces the loop emitter prints and the segment splitter groups, and what the splitter asks of the emitter.

Their own module so that `loop.py` (which splits big kernels) and `segments.py`
(which splits them) both import it and neither imports the other's internals.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, Protocol

import sympy as sp

from symcompile.ir import Kernel


@dataclasses.dataclass
class Unit:
    """One printed piece of a level: an assignment, or a guarded run of them."""

    lines: list[str]  # indented relative to the level's body
    defs: list[sp.Symbol]  # what it defines, in order
    uses: set[sp.Symbol]  # what it reads (of any level)
    size: int  # assignments in it


class Emitter(Protocol):
    """What `segments.Segmented` reads of the loop emitter (`loop._Emitter` provides it)."""

    k: Kernel
    bools: set[sp.Symbol]
    sprint: Any

    def ctype(self, sym: sp.Symbol) -> str: ...

    def block_value(self, expr: sp.Basic) -> str: ...

    def used(self) -> set[sp.Symbol]: ...

    def row_pointers(self, used: set[sp.Symbol]) -> list[str]: ...

    def tabled(self) -> list[int]: ...

    def stores(self, value_of: Any, elsewhere: tuple[Sequence[str], set[int]] = ((), set())) -> list[str]: ...
