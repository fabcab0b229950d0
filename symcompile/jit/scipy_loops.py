"""scipy.special's own C functions for a kernel: its ufuncs' inner loops, found and handed to the kernel.

A kernel that calls a special function (symcompile/mathfunctions.py: Bessel, zeta, …) carries, in its
`symc_info()`, the list `"scipy"` of the loops it calls, as `[module, ufunc, loop types]`, and exports
`symc_scipy_set(n, loops, data)`, which fills its table of loop pointers.  `bind` is called once when
such a library is loaded (jit/build.py), before anything can call it: it imports scipy, finds each
ufunc's loop of exactly those types — the very C function numpy calls for
`lambdify(modules=["scipy", "numpy"])` on float64 arrays, so the values are the same bits — and passes
the pointers.  A kernel without special functions has neither the list nor the setter, and scipy is
never imported for it.

Why ufunc loops and not `scipy.special.cython_special`'s capsules (numba's route): cython_special has
no Riemann or Hurwitz zeta (`scipy.special.zeta`, and so polygamma and harmonic, are ufuncs alone),
and a loop takes a whole block of SIMD lanes in one call.  The loops are found through numpy's
public `PyUFuncObject` layout (numpy/ufuncobject.h: `functions`, `data`, `ntypes`, `name`, `types`
after `PyObject_HEAD` and four ints), and that layout is checked against what Python reports of the
same ufunc (its name, `nin`, `nout`, `ntypes`, the type numbers of every loop) before a pointer is
used: a scipy or numpy whose ufuncs are laid out otherwise is a clear error naming both versions.
"""

from __future__ import annotations

import ctypes
import importlib
from collections.abc import Sequence
from pathlib import Path

SETTER = "symc_scipy_set"


class ScipyLoopError(RuntimeError):
    """scipy.special does not have the loop a kernel needs; the message names the versions."""


class _UFunc(ctypes.Structure):
    _fields_ = [("ob_refcnt", ctypes.c_ssize_t), ("ob_type", ctypes.c_void_p),
                ("nin", ctypes.c_int), ("nout", ctypes.c_int), ("nargs", ctypes.c_int), ("identity", ctypes.c_int),
                ("functions", ctypes.POINTER(ctypes.c_void_p)), ("data", ctypes.POINTER(ctypes.c_void_p)),
                ("ntypes", ctypes.c_int), ("reserved1", ctypes.c_int), ("name", ctypes.c_char_p),
                ("types", ctypes.POINTER(ctypes.c_char))]


def _versions() -> str:
    import numpy

    try:
        import scipy
    except ImportError:
        return f"numpy {numpy.__version__}, no scipy"
    return f"scipy {scipy.__version__}, numpy {numpy.__version__}"


def loop(module: str, name: str, types: str) -> tuple[int, int]:
    """(function, data) pointers of the loop `types` ("dd->d") of the ufunc `module.name`."""
    import numpy as np

    try:
        ufunc = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as err:
        raise ScipyLoopError(f"{module}.{name}: not found ({err}) in {_versions()}; symcompile expects scipy's "
                             "special functions there (symcompile/mathfunctions.py)") from None
    if not isinstance(ufunc, np.ufunc) or types not in ufunc.types:
        have = ufunc.types if isinstance(ufunc, np.ufunc) else type(ufunc).__name__
        raise ScipyLoopError(f"{module}.{name}: no {types} loop in {_versions()} (it has {have}); symcompile expects "
                             "one (symcompile/mathfunctions.py)")
    k = ufunc.types.index(types)
    raw = _UFunc.from_address(id(ufunc))
    numbers = [np.dtype(c).num for c in types.replace("->", "")]
    laid_out = (raw.name == ufunc.__name__.encode() and (raw.nin, raw.nout, raw.ntypes) ==
                (ufunc.nin, ufunc.nout, ufunc.ntypes) and raw.nargs == len(numbers) and
                [raw.types[k * raw.nargs + j][0] for j in range(raw.nargs)] == numbers)
    if not laid_out or not raw.functions[k]:
        raise ScipyLoopError(f"{module}.{name}: its ufunc is not laid out as numpy's PyUFuncObject in "
                             f"{_versions()} (or has no legacy loop {types}); symcompile cannot call it")
    return raw.functions[k], raw.data[k] or 0


def bind(path: Path, needs: Sequence[Sequence[str]]) -> None:
    """Give the loaded kernel library at `path` the loops its `symc_info()["scipy"]` lists."""
    if any(str(need[0]).startswith("scipy") for need in needs):  # numpy's own loops (complex values) need no scipy
        try:
            import scipy.special  # noqa: F401 - the loops' modules
        except ImportError:
            raise ScipyLoopError(f"the kernel {path.name} calls scipy.special's functions, and scipy is not "
                                 "installed: pip install 'symcompile[special]'") from None
    pointers = [loop(*need) for need in needs]
    n = len(pointers)
    loops = (ctypes.c_void_p * max(n, 1))(*(p for p, _ in pointers))
    data = (ctypes.c_void_p * max(n, 1))(*(d for _, d in pointers))
    library = ctypes.CDLL(str(path))  # the very library Python loaded (dlopen returns its handle)
    setter = library[SETTER]
    setter.restype, setter.argtypes = ctypes.c_int, [ctypes.c_int64, ctypes.c_void_p, ctypes.c_void_p]
    if setter(n, loops, data) != 0:
        raise ScipyLoopError(f"{path.name}: {SETTER} refused {n} loops (the kernel and its symc_info disagree)")
