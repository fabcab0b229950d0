"""What the runtime and the JIT need to know of emitted kernels, without sympy.

The entry point's C declaration (cffi's cdef) and the front-end fingerprint
that every generated file records in its header.  The entry point renders rows
`row0 ≤ row < row1` of a `width × height` image into buffers that hold just
those rows: radiance (3 doubles a pixel), pcode, rcode, and tvals (2 doubles a
pixel: the primary ray's t and the first reflected ray's t', 0 where none; NULL
when the caller does not want them).  `symc_render_shared` renders the same
rows in chunks claimed from a counter that any number of threads share: each
thread calls it once and returns when no rows are left, so rows of unequal
cost balance without a hand-off per chunk.
"""

from __future__ import annotations

import hashlib
from importlib.metadata import version
from pathlib import Path

ENTRY = "symc_render"
SHARED_ENTRY = "symc_render_shared"
CDEF = f"""
void {ENTRY}(const double *params, int64_t width, int64_t height, int64_t row0, int64_t row1,
             double *radiance, uint8_t *pcode, uint8_t *rcode, double *tvals);
void {SHARED_ENTRY}(const double *params, int64_t width, int64_t height, int64_t row0, int64_t row1,
                    int64_t chunk, int64_t *next, double *radiance, uint8_t *pcode, uint8_t *rcode,
                    double *tvals);
const char *symc_param_names(void);
const char *symc_variant(void);
"""
_PACKAGE = Path(__file__).resolve().parents[1]
_FRONT_END = ("ir.py", "scene.py", "variant.py", "derive", "passes", "emit")


def front_end_fingerprint() -> str:
    """Hash of every source file that shapes the generated C, plus sympy's version."""
    h = hashlib.sha256(f"sympy {version('sympy')}\n".encode())
    for entry in _FRONT_END:
        path = _PACKAGE / entry
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for f in files:
            h.update(f.relative_to(_PACKAGE).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:16]
