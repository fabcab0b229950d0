"""symcompile — SymPy chamber expressions compiled to C, checked by a numpy oracle.

The public API: `Scene`, `render` (compiled kernel), `render_numeric` (numpy
oracle) and `ledger` (SPEC §9's two numbers).  Imports are lazy so that
`render_numeric` never pays for sympy or the compiler.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"
__all__ = ["Scene", "SceneError", "render", "render_numeric", "ledger", "Render", "Ledger"]

if TYPE_CHECKING:
    from symcompile.ledger import Ledger, ledger
    from symcompile.oracle.numeric import render_numeric
    from symcompile.result import Render
    from symcompile.runtime import render
    from symcompile.scene import Scene, SceneError

_WHERE = {
    "Scene": "symcompile.scene",
    "SceneError": "symcompile.scene",
    "render": "symcompile.runtime",
    "render_numeric": "symcompile.oracle.numeric",
    "ledger": "symcompile.ledger",
    "Ledger": "symcompile.ledger",
    "Render": "symcompile.result",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        import importlib

        return getattr(importlib.import_module(_WHERE[name]), name)
    raise AttributeError(f"module 'symcompile' has no attribute {name!r}")
