"""symcompile — SymPy chamber expressions compiled to C, checked by a numpy oracle.

The public API: `Scene`, `render` (compiled kernel), `render_numeric` (numpy
oracle) and `ledger` (SPEC §9's two numbers).  None of these imports sympy:
it is loaded only when a kernel has to be (re)generated.
"""

from __future__ import annotations

from symcompile.ledger import Ledger, ledger
from symcompile.oracle.numeric import render_numeric
from symcompile.result import Render
from symcompile.runtime import render
from symcompile.scene import Scene, SceneError

__version__ = "0.1.0"
__all__ = ["Scene", "SceneError", "render", "render_numeric", "ledger", "Render", "Ledger"]
