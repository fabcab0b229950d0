"""`f.export_c(directory, name)`: a compiled function as `name.h` and `name.c`, C99 that links libm alone.

What the files hold is printed by `emit/standalone.py` from the kernel of the
one-state call (every input a per-call scalar); this module checks what cannot
stand alone, describes the inputs and outputs from the signature, and writes
both files atomically (a reader never sees half a file).
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import sympy as sp

from symcompile.emit.reals import F32, F64, Real
from symcompile.emit.standalone import Standalone, check_name, scipy_functions
from symcompile.expressions.errors import CompileError
from symcompile.expressions.front import Signature
from symcompile.mathfunctions import TABLE, ScipyFunction

TEXT_WIDTH = 72  # an output's expression is shown in the header up to this many characters


def export_c(fn: Any, directory: str | os.PathLike, name: str, dtype: Any = None) -> tuple[Path, Path]:
    """Write `<directory>/<name>.h` and `.c` for the CompiledFunction `fn`, in float64 (`dtype` None or
    float64) or float32 arithmetic (the float32 kernel's statements); return their paths."""
    check_name(name)
    real = _real(dtype)
    folder = Path(directory)
    if not folder.is_dir():
        raise ValueError(f"directory: {str(folder)!r} is not an existing directory (export_c does not create it)")
    sig: Signature = fn.signature
    who = f"export_c of {fn!r}"
    if sig.imaginary:
        raise CompileError(f"{who}: it has complex values (I, re, im, arg or conjugate); the exported C takes "
                           "and returns real numbers only")
    kernel = fn.specialised((0,) * len(sig.args))  # the one-state call's kernel
    loops = scipy_functions(kernel)
    if loops:
        raise CompileError(f"{who}: it calls {', '.join(loops)} (from {_scipy_sources(sig)}), whose C is "
                           "scipy.special's ufunc loops, found at run time in a Python process; the exported "
                           "C links libm only")
    title = [f"{name} — symcompile function {sig.digest[:16]}, exported by symcompile's export_c; do not edit."]
    wrt = [str(sig.args[k]) for k in sig.wrt]
    notes = [f"wrt = ({', '.join(wrt)}): the derivatives follow the values, as the Python call returns "
             f"(values, jacobians{', Hessians' if sig.order == 2 else ''})."] if wrt else []
    files = Standalone(kernel, name, _inputs(sig), _outputs(sig), _arguments(sig), title, notes, real)
    inner = files.scipy_loops()  # e.g. a Sum's summand with factorial: scipy's gamma inside the loop
    if inner:
        raise CompileError(f"{who}: it calls scipy.special's loops ({', '.join(inner)}) inside a Sum's loop, found "
                           "at run time in a Python process; the exported C links libm only")
    paths = folder / f"{name}.h", folder / f"{name}.c"
    for path, text in zip(paths, (files.h(), files.c())):
        _write(path, text)
    return paths


def _real(dtype: Any) -> Real:
    if dtype is None:
        return F64
    try:
        kind = np.dtype(dtype)
    except TypeError:
        kind = None
    if kind == np.float64:
        return F64
    if kind == np.float32:
        return F32
    raise ValueError(f"dtype: must be None, numpy.float64 or numpy.float32 (the kernels' real types), got {dtype!r}")


def _write(path: Path, text: str) -> None:
    """`text` to `path` through a temporary file in the same folder and `os.replace` (atomic)."""
    fd, staged = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.chmod(staged, 0o644)
        os.replace(staged, path)
    except BaseException:
        Path(staged).unlink(missing_ok=True)
        raise


def _inputs(sig: Signature) -> list[str]:
    names = sig.names or tuple(str(a) for a in sig.args)
    return [n.replace("\n", " ") for n in names]


def _arguments(sig: Signature) -> list[str]:
    """One line per parameter of the call (per entry of a nested one): what it is and which inputs it fills."""
    names = _inputs(sig)
    if not sig.layout:  # every parameter one Symbol: in[k] is args[k]
        return [f"args[{k}] {name}: in[{k}]" for k, name in enumerate(names)] or ["(none)"]
    lines: list[str] = []

    def slots(ks: list[int]) -> str:
        contiguous = ks and ks == list(range(ks[0], ks[-1] + 1)) and len(ks) > 1
        return f"in[{ks[0]}..{ks[-1]}]" if contiguous else f"in[{', '.join(map(str, ks))}]"

    def describe(entry: tuple, where: str) -> None:
        kind = entry[0]
        if kind == "s":
            lines.append(f"{where} {names[entry[1]]}: in[{entry[1]}]")
        elif kind == "n" and entry[1] and all(part[0] == "s" for part in entry[1]):
            ks = [part[1] for part in entry[1]]
            lines.append(f"{where}: a sequence of {len(ks)} ({', '.join(names[k] for k in ks)}): {slots(ks)}")
        elif kind == "n":
            for k, part in enumerate(entry[1]):
                describe(part, f"{where}[{k}]")
        elif kind == "m":
            (m, n), ks, label = entry[1], entry[2], entry[3]
            read = [k for k in ks if k >= 0]
            lines.append(f"{where} {label}: a {m}x{n} matrix, row-major: {slots(read)}"
                         + (" (entries no expression reads have no input)" if len(read) < len(ks) else ""))
        else:
            rank, pairs, label = entry[1], entry[2], entry[4]
            lines.append(f"{where} {label}: an IndexedBase of rank {rank}, the elements the expressions read: "
                         + ", ".join(f"{label}{list(index)} in[{k}]" for index, k in pairs))

    for p, entry in enumerate(sig.layout):
        describe(entry, f"args[{p}]" if len(sig.layout) > 1 else "args")
    return lines


def _outputs(sig: Signature) -> list[tuple[str, int, int]]:
    """(description, first index, count) of each output's values, then its jacobian, then its Hessian."""
    out, at, start = [], 0, 0
    wrt = [str(sig.args[k]) for k in sig.wrt]
    texts = []
    for n, (shape, is_bool) in enumerate(zip(sig.shapes, sig.bools)):
        size = math.prod(shape)
        roots = sig.roots[start:start + size]
        start += size
        kind = "truth value: 1.0 true, 0.0 false" if is_bool else "number"
        what = f"a {'x'.join(map(str, shape))} matrix of {kind}s" if shape else f"a {kind}"
        text = f"output {n}, shape {shape}: {what}"
        if size == 1:
            short = str(roots[0]).replace("\n", " ")
            text += f" = {short if len(short) <= TEXT_WIDTH else short[:TEXT_WIDTH - 3] + '...'}"
        texts.append((text, shape))
    for text, shape in texts:
        size = math.prod(shape)
        out.append((text, at, size))
        at += size
    if wrt:
        k = len(wrt)
        for n, (_, shape) in enumerate(texts):
            size = math.prod(shape) * k
            out.append((f"jacobian of output {n}, shape {shape + (k,)}: [..., j] = d(output {n})[...]/d(wrt[j])",
                        at, size))
            at += size
    if sig.order == 2:
        k = len(wrt)
        for n, (_, shape) in enumerate(texts):
            size = math.prod(shape) * k * k
            out.append((f"Hessian of output {n}, shape {shape + (k, k)}: [..., i, j] = "
                        f"d2(output {n})[...]/d(wrt[i]) d(wrt[j]) (symmetric)", at, size))
            at += size
    return out


def _scipy_sources(sig: Signature) -> str:
    """The user's functions that lower to scipy.special's loops (their derivatives' when none does)."""
    found = set()
    for root in sig.roots:
        for node in sp.preorder_traversal(root):
            f = TABLE.get(type(node))
            if f is None:
                continue
            if f.scipy is not None:
                found.add(f.name)
            elif f.rewrite is not None and isinstance(node, sp.Function):
                rewritten = f.rewrite(*node.args)
                if any(isinstance(e, ScipyFunction) or getattr(TABLE.get(type(e)), "scipy", None)
                       for e in sp.preorder_traversal(rewritten)):
                    found.add(f.name)
    return ", ".join(sorted(found) + (["the derivatives (wrt=)"] if sig.wrt else []))
