"""IR functions whose C a kernel carries with it: a user's C function, and a Sum or Product as a loop.

`c_function(name, c_source)` gives a sympy function that compile() calls as the
user's C, inlined in the kernel (the vector loop calls it lane by lane).  A
`Sum`/`Product` with symbolic bounds becomes a `LoopBase` node over its
bounds and its free symbols; the emitter writes it as a C function with the
loop (emit/carried.py), its summand lowered and optimised like any kernel.
Both are named by what defines them (the C text, the summand), so the front
end's digest — and with it the cached C — changes when the definition does.
"""

from __future__ import annotations

import functools
import hashlib
import keyword
import re

import sympy as sp

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int long "
    "register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while "
    "_Bool _Complex _Imaginary".split())


class CarriedBase(sp.Function):
    """A function the kernel defines itself (named `…Base`: sympy's printers find `_print_CarriedBase` then)."""

    c_name: str = ""
    arity: int = 1  # the C function's number of arguments (sympy makes `nargs` a set)

    @classmethod
    def eval(cls, *args):
        return None  # never evaluated by SymPy: its value is the C's


class CFunctionBase(CarriedBase):
    """A user's C function (`c_function`)."""

    c_source: str = ""


class LoopBase(CarriedBase):
    """A Sum or Product with symbolic bounds: args (lo, hi, *params); the summand over (var, *params)."""

    kind: str = "Sum"
    summand: sp.Basic = sp.S.Zero
    var: sp.Symbol = sp.Symbol("k")
    params: tuple[sp.Symbol, ...] = ()


def c_function(name: str, c_source: str, nargs: int = 1) -> type[CFunctionBase]:
    """A sympy function that compile() evaluates as the C function `name` in `c_source`.

    `c_source` must define `double name(double, …)` with `nargs` arguments (make it `static inline`): it
    is pasted into each kernel that calls it, and the SIMD loop calls it lane by lane.  A compile error
    in it is reported with the compiler's message on the first call.  No derivative (wrt=) and no complex
    values.  Example: `sq = c_function("sq", "static inline double sq(double x) { return x * x; }")`.
    """
    if not isinstance(name, str) or not _IDENTIFIER.match(name) or name in _C_KEYWORDS or keyword.iskeyword(name):
        raise ValueError(f"name: must be a C identifier (letters, digits, _; not a keyword), got {name!r:.40}")
    if not isinstance(c_source, str) or not re.search(rf"\b{name}\s*\(", c_source):
        raise ValueError(f"c_source: must be C text that defines {name}(…), got {str(c_source)[:40]!r}")
    if type(nargs) is not int or not 1 <= nargs <= 64:
        raise ValueError(f"nargs: must be an integer from 1 to 64, got {nargs!r:.40}")
    return _c_function(name, c_source, nargs)


@functools.cache
def _c_function(name: str, c_source: str, nargs: int) -> type[CFunctionBase]:
    digest = hashlib.sha256(c_source.encode()).hexdigest()[:12]
    return type(name, (CFunctionBase,), {"c_name": name, "c_source": c_source, "nargs": nargs, "arity": nargs,
                                          "__doc__": f"The C function {name} ({digest}) of symcompile.c_function."})


@functools.cache
def loop_function(kind: str, summand: sp.Basic, var: sp.Symbol, params: tuple[sp.Symbol, ...]) -> type[LoopBase]:
    """The IR function of `kind` ("Sum" or "Product") of `summand` over `var` from lo to hi (its args)."""
    digest = hashlib.sha256(f"{kind} {sp.srepr(summand)} {sp.srepr(var)} {sp.srepr(params)}".encode()).hexdigest()
    name = f"symc_{kind.lower()}_{digest[:16]}"
    return type(name, (LoopBase,), {"c_name": name, "kind": kind, "summand": summand, "var": var,
                                    "params": params, "nargs": 2 + len(params), "arity": 2 + len(params)})
