"""What a special function costs in the SIMD element loop: scipy.special's loop called on each block of lanes.

    python benchmarks/special_functions.py [--size 1000000] [--rounds 7]

One compiled function per row, `f(x)` on `size` float64 elements, one thread, `out=` reused (the
computation alone), beside numpy's or scipy's own call on the same array (lambdify's evaluation).
Rows: a libmvec function (sin), a libm function lane by lane (tgamma), our C helper (Mod), and scipy's
loops (erfinv, cosm1, besselj, zeta). The results must agree with lambdify(["scipy", "numpy"]) first
(bit-identical for scipy's). Interleaved round by round; the median round per element. Prints the
machine, versions and the table (markdown): benchmarks/results/special_functions.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import scipy
import sympy as sp
from sympy.codegen.scipy_nodes import cosm1

import symcompile

x = sp.Symbol("x")
ROWS = {  # name: (expression, its kind, the bits must agree)
    "sin(x)": (sp.sin(x), "libmvec", False),
    "gamma(x)": (sp.gamma(x), "libm's tgamma, lane by lane", False),
    "Mod(x, 3)": (sp.Mod(x, 3), "our helper, lane by lane", True),
    "erfinv(x/4)": (sp.erfinv(x / 4), "scipy loop", True),
    "cosm1(x)": (cosm1(x), "scipy loop", True),
    "besselj(2.5, x)": (sp.besselj(2.5, x), "scipy loop", True),
    "zeta(x + 1.5)": (sp.zeta(x + 1.5), "scipy loop", True),
}


def cpu() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=7)
    opts = parser.parse_args()
    values = np.random.default_rng(1).uniform(0.05, 3.9, opts.size)
    rows = {}
    for name, (expr, kind, bits) in ROWS.items():
        f = symcompile.compile([x], expr)
        ref = sp.lambdify([x], expr, modules=["scipy", "numpy"])
        out = np.empty_like(values)
        f(values, out=out, threads=1)
        expected = ref(values)
        agree = np.array_equal(out, expected) if bits else np.allclose(out, expected, rtol=1e-12, atol=0)
        assert agree, name
        rows[name] = (kind, lambda f=f, out=out: f(values, out=out, threads=1), lambda ref=ref: ref(values))
    times = {name: ([], []) for name in rows}
    for _ in range(opts.rounds):
        for name, (_, ours, theirs) in rows.items():
            for k, call in enumerate((ours, theirs)):
                start = time.perf_counter()
                call()
                times[name][k].append(time.perf_counter() - start)
                time.sleep(0.05)
    ns = 1e9 / opts.size
    print(f"CPU: {cpu()}, {os.cpu_count()} cores; {platform.platform()}; numpy {np.__version__}, "
          f"scipy {scipy.__version__}, sympy {sp.__version__}; load average "
          f"{Path('/proc/loadavg').read_text().split()[0]} (a shared machine)")
    print(f"`python benchmarks/special_functions.py --size {opts.size} --rounds {opts.rounds}`: "
          "ns per element, one thread, median round\n")
    print("| function | compile()'s form | compile() | lambdify (numpy/scipy) |")
    print("|---|---|---|---|")
    for name, (kind, _, _) in rows.items():
        ours, theirs = (statistics.median(t) * ns for t in times[name])
        print(f"| `{name}` | {kind} | {ours:.1f} | {theirs:.1f} |")


if __name__ == "__main__":
    main()
