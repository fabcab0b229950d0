"""The exported batch function's block: the one-point statements for LANES points at a time, in lane loops.

Why loops over the points of a block, and not the statement repeated per point: GCC's -O2 (12 and later:
the very-cheap cost model) vectorises a loop whose trip count is a multiple of the vector width and that
needs no alias check (`restrict`), so `for (lane = 0; lane < 4; ++lane) { …statements… }` runs as two
SSE2 iterations of two points (one AVX2 iteration with -march=native), while statements repeated per point
were paired only in parts (measured slower than one point at a time on the 10-link pendulum).  Two things
stop a loop being vectorised, and the block is laid out around them:

- a call (sin, exp, a helper, a carried function): libm has no vector form without -ffast-math, so the
  statements are split into loops by call depth — arithmetic, then the calls that need it, then the
  arithmetic that needs those, … — and a value one loop makes and a later loop reads is kept per lane
  (`blk.<name>[lane]`);
- a strided load (`in[lane * N_IN + k]`: no vector form in SSE2): the inputs are first copied input by
  input (`blk.in[k][lane]`), whose loads are contiguous.  Outputs are stored to `out` directly (a strided
  store is vectorised: a lane's value is stored from the register), each as soon as its value is made.

Every point's statements are the one-point function's, with the same text (the assignments in the same
order; only the output stores move up), so the
values are its bits on any target that evaluates doubles in double (FLT_EVAL_METHOD 0: SSE2, AArch64).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

LANES = 4  # points per block: two SSE2 vectors, one AVX2 vector
# calls that GCC vectorises without -ffast-math (bit operations): not a reason to split a loop
_VECTOR_CALLS = frozenset({"fabs", "copysign"})
_IDENT = re.compile(r"\b[A-Za-z_]\w*\b")
_CALL = re.compile(r"\b([A-Za-z_]\w*)\s*\(")
_BLOCK = "blk"  # the struct of the block's per-lane values


@dataclass(frozen=True)
class Load:
    """An input the code reads: `const ctype name = in[index]` (a flag: `!= 0.0`)."""
    name: str
    ctype: str
    index: int
    flag: bool

    def line(self, source: str) -> str:
        return f"const {self.ctype} {self.name} = {source}{' != 0.0' if self.flag else ''};"


@dataclass(frozen=True)
class Statement:
    """One assignment (`name` set) or one output (`out` set) with its C expression."""
    ctype: str
    text: str
    name: str = ""
    out: int = -1


def block(fn: str, macro: str, loads: Sequence[Load], statements: Sequence[Statement],
          real: str = "double") -> list[str]:
    """`static void <fn>_block(in, out)`: LANES points, `in` LANES x N_IN, `out` LANES x N_OUT."""
    inputs = {load.name: load for load in loads}
    kinds = {s.name: s.ctype for s in statements if s.name}
    clash = [n for n in [*inputs, *kinds] if n in ("lane", _BLOCK)]
    if clash:
        raise ValueError(f"standalone C: the block's own names (lane, {_BLOCK}) are also the kernel's: {clash}")
    groups = _loops(_stores_early(statements), set(kinds))
    where = {s.name: k for k, group in enumerate(groups) for s in group if s.name}
    kept_set = {r for k, group in enumerate(groups) for s in group for r in _reads(s.text) if where.get(r, k) < k}
    kept = [s.name for s in statements if s.name in kept_set]  # in the order they are made
    # the inputs and the kept values in one struct: one base address for every load and store (separate
    # arrays each took a pointer of their own, kept on the stack: the struct's block took 0.91-0.95x the time)
    members = [f"{real} in[{macro}_N_IN][{LANES}];  /* the inputs, input by input: contiguous loads */"] \
        if inputs else []
    for ctype in (real, "int"):
        names = [n for n in kept if kinds[n] == ctype]
        members += [f"{ctype} " + ", ".join(f"{n}[{LANES}]" for n in names[at:at + 8]) + ";"
                    + ("  /* made by one loop, read by a later one */" if at == 0 and ctype == real else "")
                    for at in range(0, len(names), 8)]
    lines = [f"static void {fn}_block(const {real} *restrict in, {real} *restrict out)", "{"]
    if members:
        lines += ["    struct {", *(f"        {m}" for m in members), f"    }} {_BLOCK};"]
    if inputs:
        lines += [f"    for (int lane = 0; lane < {LANES}; ++lane)",
                  f"        for (int k = 0; k < {macro}_N_IN; ++k)",
                  f"            {_BLOCK}.in[k][lane] = in[lane * {macro}_N_IN + k];"]
    else:
        lines.append("    (void)in;")
    for k, group in enumerate(groups):
        calls = any(_calls(s.text) for s in group)
        lines += ["", f"    /* loop {k + 1} of {len(groups)}: "
                  + ("calls, one point at a time (libm has no vector form in C99) */" if calls
                     else "arithmetic, a loop -O2 vectorises */"),
                  f"    for (int lane = 0; lane < {LANES}; ++lane) {{"]
        read = set().union(*(_reads(s.text) for s in group))
        body = [inputs[n].line(f"{_BLOCK}.in[{inputs[n].index}][lane]") for n in inputs if n in read]
        body += [f"const {kinds[n]} {n} = {_BLOCK}.{n}[lane];" for n in kept if n in read and where[n] < k]
        for s in group:
            if s.name:
                body.append(f"const {s.ctype} {s.name} = {s.text};")
                if s.name in kept_set:
                    body.append(f"{_BLOCK}.{s.name}[lane] = {s.name};")
            else:
                body.append(f"out[lane * {macro}_N_OUT + {s.out}] = {s.text};")
        lines += [f"        {line}" for line in body] + ["    }"]
    return [*lines, "}"]


def batch(fn: str, macro: str, real: str = "double") -> list[str]:
    """`<fn>_batch`: blocks of LANES points, then the last n % LANES points one at a time."""
    return [
        f"void {fn}_batch(int64_t n, const {real} *in, {real} *out)",
        "{",
        f"    /* {LANES} points per block ({fn}_block: the one-point statements, so the same bits), the last",
        f"       n % {LANES} by the one-point function */",
        "    int64_t i = 0;",
        f"    for (; i + {LANES} <= n; i += {LANES})",
        f"        {fn}_block(in + i * {macro}_N_IN, out + i * {macro}_N_OUT);",
        "    for (; i < n; ++i)",
        f"        {fn}(in + i * {macro}_N_IN, out + i * {macro}_N_OUT);",
        "}",
    ]


def _reads(text: str) -> set[str]:
    return set(_IDENT.findall(text))


def _calls(text: str) -> bool:
    return any(f not in _VECTOR_CALLS for f in _CALL.findall(text))


def _loops(statements: Sequence[Statement], names: set[str]) -> list[list[Statement]]:
    """The statements grouped by call depth: depth d's calls, then the arithmetic of depth d, d = 0, 1, …

    A statement's depth is its operands' largest, plus one if it calls; a call of depth d reads only values
    of depth < d and arithmetic of depth d reads calls of depth ≤ d, so the groups in this order are
    topological, and within a group the original order is kept.
    """
    depth: dict[str, int] = {}
    groups: dict[tuple[int, int], list[Statement]] = {}
    for s in statements:
        d = max((depth[r] for r in _reads(s.text) & names if r in depth), default=0)
        calls = _calls(s.text)
        d += calls
        if s.name:
            depth[s.name] = d
        groups.setdefault((d, 0 if calls else 1), []).append(s)
    return [groups[key] for key in sorted(groups)]


def _stores_early(statements: Sequence[Statement]) -> list[Statement]:
    """Each output stored right after the last value it reads is made, not at the end.

    The one-point function stores its outputs last (in order, readable); there every output value stays
    live to the end.  Stored early, the scalar build (-fno-tree-vectorize) of the 10-link pendulum's block
    took 0.83x the time (neutral at -O2, 0.95-0.98x at -march=native).  Only the order changes, not a value.
    """
    at = {s.name: k for k, s in enumerate(statements) if s.name}
    after: dict[int, list[Statement]] = {}
    for s in statements:
        if not s.name:
            after.setdefault(max((at[r] for r in _reads(s.text) if r in at), default=-1), []).append(s)
    order = list(after.get(-1, []))
    for k, s in enumerate(statements):
        if s.name:
            order.append(s)
            order += after.get(k, [])
    return order
