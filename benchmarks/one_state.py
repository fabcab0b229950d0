"""One-state calls of a compiled ODE right-hand side, by the type of the numbers passed.

    python benchmarks/one_state.py [--links 10] [--calls 20000] [--rounds 7]

`compile(args, [M, F])` of sympy's n-link pendulum on a cart (its mass matrix
and forcing vector) called with one state given as Python floats, as numpy
float64 scalars (what `f(*y)` passes inside scipy.integrate), as `y.tolist()`,
as float32 and int64 scalars and as 0-d arrays, each beside Python floats of the
same numbers (a kernel's time depends on the values).  Interleaved round by
round in one process; each round times `calls` calls of each, and the median
round is reported per call with the ratio.  Prints the machine, versions and the table (markdown).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.physics.mechanics.models import n_link_pendulum_on_cart

import symcompile


def model(links: int) -> tuple[list[sp.Symbol], list]:
    """The pendulum's [M, F] with q(t), u(t) and the constants replaced by plain symbols."""
    kane = n_link_pendulum_on_cart(links, cart_force=False, joint_torques=False)
    mass, forcing = kane.mass_matrix_full, kane.forcing_full
    # the coordinates and speeds q(t), u(t) only: sin(q(t)) and cos(q(t)) stay functions the kernel computes
    functions = sorted(mass.atoms(AppliedUndef) | forcing.atoms(AppliedUndef), key=str)
    states = [sp.Symbol(f"y{k}") for k in range(len(functions))]
    swap = dict(zip(functions, states))
    constants = sorted((mass.free_symbols | forcing.free_symbols) - {sp.Symbol("t")}, key=str)
    return [*states, *constants], [mass.xreplace(swap), forcing.xreplace(swap)]


def _cpu() -> str:
    """The CPU's model name and family (Linux's /proc/cpuinfo), else what platform knows."""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return platform.processor() or platform.machine()
    info = {key.strip(): value.strip() for key, _, value in (line.partition(":") for line in lines)}
    return f"{info.get('model name', '?')} (family {info.get('cpu family', '?')})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--links", type=int, default=10)
    parser.add_argument("--calls", type=int, default=20_000)
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    symbols, exprs = model(args.links)
    f = symcompile.compile(symbols, exprs)
    y = np.random.default_rng(1).uniform(0.1, 1.0, len(symbols))
    ints = np.arange(1, len(y) + 1)
    # each kind beside Python floats of the very same numbers (the kernel's time depends on the values)
    kinds = {"numpy float64 scalars (f(*y))": (tuple(y), y), "y.tolist()": (tuple(y.tolist()), y),
             "numpy float32 scalars": (tuple(y.astype(np.float32)), y.astype(np.float32).astype(float)),
             "numpy int64 scalars": (tuple(ints), ints.astype(float)), "0-d arrays": (tuple(map(np.array, y)), y)}
    pairs = {kind: (values, tuple(map(float, same))) for kind, (values, same) in kinds.items()}
    for values, floats in pairs.values():
        f(*values), f(*floats)  # built and warm
    times: dict[str, tuple[list[float], list[float]]] = {k: ([], []) for k in pairs}
    for _ in range(args.rounds):
        for kind, both in pairs.items():
            for values, record in zip(both, times[kind]):
                start = time.perf_counter()
                for _ in range(args.calls):
                    f(*values)
                record.append((time.perf_counter() - start) / args.calls)
    print(f"machine: {_cpu()}, {os.cpu_count()} CPUs, {platform.platform()}; python "
          f"{platform.python_version()}, numpy {np.__version__}, sympy {sp.__version__}; one thread")
    print(f"{args.links}-link pendulum, compile(args, [M, F]) with {len(symbols)} arguments; median of "
          f"{args.rounds} interleaved rounds of {args.calls} calls\n")
    print("| arguments | µs per call | Python floats of the same numbers, µs | ratio |\n|---|---:|---:|---:|")
    for kind, (given, floats) in times.items():
        a, b = statistics.median(given), statistics.median(floats)
        print(f"| {kind} | {a * 1e6:.2f} | {b * 1e6:.2f} | {a / b:.2f}x |")


if __name__ == "__main__":
    main()
