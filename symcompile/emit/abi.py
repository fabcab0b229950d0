"""What the runtime and the JIT need to know of emitted kernels, without sympy.

Every kernel has the same entry point (cffi's cdef below).  It runs a window
`r0 ≤ row < r1`, `c0 ≤ col < c1` of an `n_rows × n_cols` index space (an
image; a compiled function's broadcast arguments as rows × last axis) and
writes element (row, col) to position `(row − r0)·(c1 − c0) + (col − c0)` of
each output array (values interleaved when an output has several).  `sc` holds
the per-call numbers, `arrays[k]` the array inputs (element (row, col) of a
per-element array at `row·strides[k] + col`, of a per-row one at
`row·strides[k]`).  With `next` NULL the window is one piece of work; else
every thread that calls the entry point claims `tile_rows × tile_cols` tiles
from the shared counter `*next` until none are left, so tiles of unequal cost
balance without a hand-off per tile.  It returns 0, or 1 when its scratch
memory could not be allocated, 2 from `symc_point` of a kernel it cannot
run (array inputs or byte outputs), or `LOOP_FAULT + k` when the bounds
of loop k (`symc_info()`'s "loops", a Sum's or Product's) were not finite
integers at some element — whose value is then NaN.  `symc_info()` describes the kernel's inputs and
outputs as JSON.  `symc_point(scalars, out)` evaluates one element of a
kernel without array inputs, its (f64) outputs one after another in `out`:
the one-state call of an ODE integrator.  `scalars` are the doubles as bytes
(Python's `struct.pack`, which cffi passes without a copy); it returns 2 for a
kernel that has array inputs or byte outputs.  `runtime/point.py` calls it from C
by its address (`ffi.addressof`).
"""

from __future__ import annotations

ENTRY = "symc_run"
INFO = "symc_info"
POINT = "symc_point"
NO_SCRATCH = 1  # the statuses a kernel returns besides 0 (above)
NOT_POINT = 2
LOOP_FAULT = 16
# more one-value outputs than this are stored through a table (emit/emitter.py `_Emitter.tabled`), and the
# runtime allocates fresh outputs to suit (emit/streams.py `fresh_outputs`)
TABLE_STORES = 64
CDEF = f"""
int {ENTRY}(const double *sc, const double *const *arrays, const int64_t *strides,
             int64_t n_rows, int64_t n_cols, int64_t r0, int64_t r1, int64_t c0, int64_t c1,
             void *const *outputs, int64_t tile_rows, int64_t tile_cols, int64_t *next);
const char *{INFO}(void);
int {POINT}(const char *scalars, double *out);
"""
