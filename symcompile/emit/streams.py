"""Many outputs, large calls: each output written a few cache lines at a time, by non-temporal stores.

A kernel with hundreds of one-value outputs (`_Emitter.tabled`: the 20-link
pendulum's 1806) stores one vector into every output per block, so each block
touches as many cache lines as it has outputs, each only part-written; beyond
the first-level cache a line is evicted and read back before the next block
completes it, and every line is read from memory before it is written.  In a
call whose outputs are large (`SYMC_STREAM_BYTES`), the blocks of a tile row
are therefore grouped: a group of `points` elements goes to a stage (one row
of `points` values per output), and then each output's row is written out in
whole cache lines by non-temporal stores, which write a line without reading
it.  The groups start where the outputs' cache lines start (a row's elements
before the first line boundary are stored block by block, as before; its last
group may be short).  That needs every output at the same place in its cache
line, as the rows of one array are and the fresh arrays of a streaming call
(`fresh_outputs`); otherwise, and in small calls, nothing changes.  The values
are the same bits: only where they are written from changes.

Measured here (AMD EPYC Zen 1, 2 threads, numpy's 16-byte-aligned out=
arrays): the 20-link pendulum at 1e4 points 1.6x, the 10-link one at 1e5 1.3x
(beyond numpy's own fill of the same arrays).
"""

from __future__ import annotations

import math

import numpy as np

from symcompile.emit.ctext import c_text

STAGE_BYTES = 256 * 1024  # a stage of this size per thread stays in the second-level cache
STREAM_BYTES = 8 << 20  # a call's outputs at least this large are streamed (SYMC_STREAM_BYTES)
_FLOAT64 = np.dtype(np.float64)

# C helpers (emit/csrc/streams/<name>.h; VECTOR_HELPERS pulls them into the kernels that call them)
HELPERS = {
    "symc_stage": f"#ifndef SYMC_STREAM_BYTES\n#define SYMC_STREAM_BYTES {STREAM_BYTES}  "
                  "/* outputs of a call at least this large are streamed */\n#endif\n" + c_text("streams/symc_stage.h"),
    **{name: c_text(f"streams/{name}.h") for name in ("symc_line_start", "vstream", "symc_unstage")},
}


def group_points(outputs: int) -> int:
    """Elements per group: the stage (outputs × points doubles) within STAGE_BYTES, 8 to 64, a power of 2.

    Measured (A/B, 2 threads): 16 points for 1806 outputs was the best of 8/16/32, 64 for 506 of 16/32/64.
    """
    fit = max(1, STAGE_BYTES // (8 * outputs))
    return max(8, min(64, 1 << (fit.bit_length() - 1)))


def setup(m: int) -> list[str]:
    """After the per-call set-up: the stage, when this call streams (`stage` is 0 otherwise)."""
    return [f"enum {{ SYMC_GROUP_POINTS = {group_points(m)} }};  /* a multiple of SYMC_W */",
            f"double *stbl[{m}];  /* each output's row of the stage */",
            f"double *const stage = symc_stage(tbl, {m}, (double)(r1 - r0) * (double)(c1 - c0), "
            "SYMC_GROUP_POINTS, stbl);",
            "const int64_t line_place = (int64_t)((uintptr_t)tbl[0] & 63) / 8;  /* element 0's place in its line */"]


def row() -> list[str]:
    """Before a tile row's blocks: where its groups start (a0) and end (its last whole block)."""
    return ["const int64_t a0 = stage ? symc_line_start(ca, cb, line_place + (row - r0) * wc + (ca - c0)) : ca;",
            "const int64_t staged_end = stage ? a0 + (cb - a0) / SYMC_W * SYMC_W : ca;  /* a0's whole blocks */"]


LOOP = ["for (int64_t col = ca, step; col < cb; col += step) {",
        "    /* blocks of SYMC_W; a row's last one, and (streaming) the ones before a0, may be shorter */",
        "    const int64_t stop = col < a0 ? a0 : cb;",
        "    const int lanes = stop - col < SYMC_W ? (int)(stop - col) : SYMC_W;",
        "    step = lanes;"]


def head() -> list[str]:
    """The block's table of destinations: the stage inside a group, else the outputs (or `part`)."""
    return ["const int staged = col >= a0 && col < staged_end;  /* whole blocks of a group */",
            "double *const *const dst = staged ? stbl : lanes == SYMC_W ? tbl : ptbl;",
            "const int64_t at = staged ? (col - a0) % SYMC_GROUP_POINTS : lanes == SYMC_W ? idx : 0;"]


def flush(m: int) -> list[str]:
    """After a group's last block (or the row's last whole one): each output's row of the stage out."""
    return ["if (staged && (at == SYMC_GROUP_POINTS - SYMC_W || col + SYMC_W == staged_end)) {",
            f"    for (int k = 0; k < {m}; ++k) vstream(tbl[k] + idx - at, stbl[k], at + SYMC_W);",
            "}"]


TEARDOWN = ["if (stage) symc_unstage(stage);"]


def fresh_outputs(shapes: list[tuple[tuple[int, ...], bool]], many: bool,
                  dtype: np.dtype = _FLOAT64) -> list[np.ndarray]:
    """A call's new output arrays (truth values as bool, numbers of `dtype`: a float kernel's do not stream).

    For a call with `many` outputs that streams, the float arrays are views of
    one buffer, each starting at a cache line's start: one place in their lines
    for all (numpy puts arrays of a few hundred kB at varying places, and then
    nothing streams), and one allocation instead of hundreds (506 arrays of 10 000
    doubles: 0.11 ms against numpy's 1.3 ms, one at a time).  They share that
    buffer's memory, as views of one array do.
    """
    sizes = [math.prod(shape) for shape, _ in shapes]
    floats = 8 * sum(size for size, (_, is_bool) in zip(sizes, shapes) if not is_bool)
    if not many or floats < STREAM_BYTES or dtype != np.float64:
        return [np.empty(shape, bool if is_bool else dtype) for shape, is_bool in shapes]
    strides = [-(-size // 8) * 8 for size in sizes]  # whole cache lines of doubles each
    raw = np.empty(sum(st for st, (_, is_bool) in zip(strides, shapes) if not is_bool) + 8)
    at = (-raw.__array_interface__["data"][0] % 64) // 8
    arrays = []
    for (shape, is_bool), size, stride in zip(shapes, sizes, strides):
        if is_bool:
            arrays.append(np.empty(shape, bool))
        else:
            arrays.append(raw[at:at + size].reshape(shape))
            at += stride
    return arrays
