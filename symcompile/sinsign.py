"""Functions of the IR that sympy lacks, which every printer knows.

`SinSign(p)` is the sign of sin(p) for the double p, computed exactly without
a sine (the checker only needs the sign): with k the nearest integer to p/π,
sin(p) has the sign of r·(−1)^k for r = p − kπ, and r is found with π in four
parts (each k·part exact for |k| < 2²⁰), accurate to ~1e-30 — far below the
distance of any double to a multiple of π in that range.  Beyond it the C
falls back to the sign of libm's sine.  So the result equals the sign of any
correctly signed sine (libm, libmvec, numpy's), bit for bit.
"""

from __future__ import annotations

import sympy as sp


class SinSign(sp.Function):
    """sign(sin(p)): −1, 0 or 1 (0 only at p = 0), as a number."""

    nargs = 1

    @classmethod
    def eval(cls, p):
        if p.is_zero:
            return sp.S.Zero
        return None
