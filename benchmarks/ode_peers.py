"""ODE right-hand sides of M(q)·ẏ = F: `symcompile.ode_function` beside PyDy's `generate_ode_function`.

    python benchmarks/ode_peers.py [--links 10] [--calls 20000] [--rounds 7] [--ivp-rounds 5]
                                   [--results benchmarks/results/ode_peers.md]

The model is PyDy's `n_link_pendulum_on_cart(links, False, False)` (KanesMethod's mass_matrix_full and
forcing_full).  Rows:

- one `rhs` call at one state: symcompile's `ode_function` (M, F and the LU solve in one C call);
  PyDy's `generate_ode_function(..., generator="cython", constants_arg_type="array", time_first=True)`
  (its C evaluates M and F, numpy.linalg.solve solves); and `compile(args, [M, F])` +
  numpy.linalg.solve, what compile() alone gives;
- one `scipy.integrate.solve_ivp` run (RK45, `--t-end` s simulated, rtol/atol as given) with each rhs.

Timings are interleaved round by round in one process (each round times `calls` calls of every rhs, or
one solve_ivp run of each) and the median round is reported.  Set-up (sympy, code generation, the C
compiler) is timed once, from an empty kernel cache for symcompile unless `--warm`.  One thread: every
rhs is a one-state call.  Writes the markdown table to `--results` (atomically) and prints it.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

import numpy as np


def cpu() -> str:
    """The CPU's model name and its vector extensions (Linux's /proc/cpuinfo), else what platform knows."""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return platform.processor() or platform.machine()
    info = {key.strip(): value.strip() for key, _, value in (line.partition(":") for line in lines)}
    flags = set(info.get("flags", "").split())
    vector = [f if f in flags else f"no {f}" for f in ("avx2", "fma", "avx512f")]
    return f"{info.get('model name', '?')} (family {info.get('cpu family', '?')}; {', '.join(vector)})"


def load() -> str:
    """The 1-minute load average (Linux), to read the timings of a shared machine by."""
    try:
        return Path("/proc/loadavg").read_text().split()[0]
    except OSError:
        return "?"


def versions() -> str:
    names = ["numpy", "scipy", "sympy", "pydy", "Cython"]
    found = [f"{n} {metadata.version(n)}" for n in names]
    cc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[:1]
    return f"python {platform.python_version()}, {', '.join(found)}, {cc[0] if cc else 'gcc ?'}"


def per_call(fn, args: tuple, calls: int) -> float:
    start = time.perf_counter()
    for _ in range(calls):
        fn(*args)
    return (time.perf_counter() - start) / calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--links", type=int, default=10)
    parser.add_argument("--calls", type=int, default=20_000)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--ivp-rounds", type=int, default=5)
    parser.add_argument("--t-end", type=float, default=10.0)
    parser.add_argument("--rtol", type=float, default=1e-8)
    parser.add_argument("--atol", type=float, default=1e-8)
    parser.add_argument("--warm", action="store_true", help="use the kernel cache as it is (default: an empty one)")
    parser.add_argument("--results", type=Path, default=Path(__file__).with_name("results") / "ode_peers.md")
    args = parser.parse_args()
    if not args.warm:
        os.environ["SYMCOMPILE_CACHE"] = tempfile.mkdtemp(prefix="symc-ode-peers-")

    from pydy.codegen.ode_function_generators import generate_ode_function
    from pydy.models import n_link_pendulum_on_cart
    from scipy.integrate import solve_ivp

    import symcompile

    load_before = load()
    started = time.perf_counter()
    system = n_link_pendulum_on_cart(args.links, False, False)
    kane = system.eom_method
    M, F = kane.mass_matrix_full, kane.forcing_full
    states = [*system.coordinates, *system.speeds]
    constants = sorted(system.constants_symbols, key=str)
    model_s = time.perf_counter() - started

    start = time.perf_counter()
    pydy = generate_ode_function(F, system.coordinates, system.speeds, constants, mass_matrix=M,
                                 generator="cython", constants_arg_type="array", time_first=True)
    rng = np.random.default_rng(2)
    y = np.concatenate([rng.uniform(-1, 1, len(states) // 2), rng.uniform(-1, 1, len(states) - len(states) // 2)])
    p = rng.uniform(0.5, 1.5, len(constants))
    pydy(0.0, y, p)
    pydy_setup = time.perf_counter() - start

    start = time.perf_counter()
    ours = symcompile.ode_function(M, F, states, constants)
    ours(0.0, y, p)
    ours_setup = time.perf_counter() - start

    start = time.perf_counter()
    f = symcompile.compile([*states, *constants], [M, F])

    def compiled_numpy(t, x, c):
        m, b = f(*x, *c)
        return np.linalg.solve(m, b.ravel())

    compiled_numpy(0.0, y, p)
    compiled_setup = time.perf_counter() - start

    start = time.perf_counter()
    with_jac = symcompile.ode_function(M, F, states, constants, jac=True)
    with_jac.jac(0.0, y, p)
    jac_setup = time.perf_counter() - start
    h = 1e-6  # central differences of our rhs, for the Jacobian's agreement
    differences = np.stack([(ours(0.0, y + h * e, p) - ours(0.0, y - h * e, p)) / (2 * h)
                            for e in np.eye(len(y))], axis=1)
    jac_error = float(np.abs(with_jac.jac(0.0, y, p) - differences).max() / np.abs(differences).max())

    rows = {"symcompile ode_function rhs": (ours, ours_setup),
            "PyDy generate_ode_function (cython) rhs": (pydy, pydy_setup),
            "symcompile compile(args, [M, F]) + numpy.linalg.solve": (compiled_numpy, compiled_setup)}
    reference = pydy(0.0, y, p)
    agreement = {name: float(np.abs(fn(0.0, y, p) - reference).max() / np.abs(reference).max())
                 for name, (fn, _) in rows.items()}

    times: dict[str, list[float]] = {name: [] for name in rows}
    jac_times: list[float] = []
    for _ in range(args.rounds):
        for name, (fn, _) in rows.items():
            times[name].append(per_call(fn, (0.0, y, p), args.calls))
        jac_times.append(per_call(with_jac.jac, (0.0, y, p), max(1, args.calls // 10)))

    y0 = np.concatenate([np.zeros(1), np.full(len(states) // 2 - 1, 0.5), np.zeros(len(states) - len(states) // 2)])
    ivp_rows = {"symcompile ode_function rhs": ours, "PyDy generate_ode_function (cython) rhs": pydy}
    ivp_times: dict[str, list[float]] = {name: [] for name in ivp_rows}
    runs = {}
    for _ in range(args.ivp_rounds):
        for name, fn in ivp_rows.items():
            start = time.perf_counter()
            runs[name] = solve_ivp(fn, (0.0, args.t_end), y0, method="RK45", args=(p,), rtol=args.rtol, atol=args.atol)
            ivp_times[name].append(time.perf_counter() - start)
    ours_run, pydy_run = runs["symcompile ode_function rhs"], runs["PyDy generate_ode_function (cython) rhs"]
    assert ours_run.success and pydy_run.success, (ours_run.message, pydy_run.message)
    end_difference = float(np.abs(ours_run.y[:, -1] - pydy_run.y[:, -1]).max())

    base = statistics.median(times["symcompile ode_function rhs"])
    lines = [
        f"# ODE right-hand sides: symcompile.ode_function beside PyDy ({args.links}-link pendulum on a cart)", "",
        f"Machine: {cpu()}, {os.cpu_count()} CPUs, {platform.platform()}; one thread (one state per call).  ",
        f"Versions: {versions()}, symcompile {symcompile.__version__}.  ",
        f"Command: `python benchmarks/ode_peers.py {' '.join(sys.argv[1:])}`.  ",
        f"Model: pydy.models.n_link_pendulum_on_cart({args.links}, False, False), KanesMethod's mass_matrix_full "
        f"({M.rows}×{M.cols}) and forcing_full; {len(states)} states, {len(constants)} constants; "
        f"sympy model {model_s:.1f} s.  symcompile solves {ours.unit_rows} unit rows of M directly and "
        f"factorises the other {len(states) - ours.unit_rows}.  ",
        f"Set-up: {'a warm kernel cache' if args.warm else 'an empty kernel cache'} for symcompile.  ",
        f"Load average (1 min) before and after: {load_before}, {load()}.", "",
        f"## One rhs call (median of {args.rounds} interleaved rounds of {args.calls} calls; y and p float64 arrays)",
        "",
        "| rhs | µs per call | ÷ ode_function | set-up s | max rel diff from PyDy |", "|---|---:|---:|---:|---:|",
    ]
    for name, (_, setup) in rows.items():
        median = statistics.median(times[name])
        lines.append(f"| {name} | {median * 1e6:.2f} | {median / base:.1f}x | {setup:.1f} | {agreement[name]:.1e} |")
    jac_calls = max(1, args.calls // 10)
    lines += ["", f"`rhs.jac` (jac=True; ∂ẏ/∂y, {len(y)}×{len(y)}, in the same rounds, {jac_calls} calls "
              f"each): {statistics.median(jac_times) * 1e6:.2f} µs per call; set-up {jac_setup:.1f} s; max rel diff "
              f"from central differences (h = 1e-6) of the rhs: {jac_error:.1e}.  PyDy generates no Jacobian."]
    ivp_base = statistics.median(ivp_times["symcompile ode_function rhs"])
    lines += [
        "", f"## solve_ivp (RK45, {args.t_end:g} s simulated, rtol {args.rtol:g}, atol {args.atol:g}; median of "
        f"{args.ivp_rounds} interleaved runs)", "",
        "| rhs | s per run | ÷ ode_function | rhs calls | steps |", "|---|---:|---:|---:|---:|",
    ]
    for name, run in runs.items():
        median = statistics.median(ivp_times[name])
        lines.append(f"| {name} | {median:.3f} | {median / ivp_base:.1f}x | {run.nfev} | {len(run.t) - 1} |")
    inside = {name: statistics.median(ivp_times[name]) / runs[name].nfev for name in runs}
    lines += ["", f"Final states of the two runs differ by at most {end_difference:.1e} (max |y|: "
              f"{np.abs(pydy_run.y[:, -1]).max():.2f}).  Per rhs call inside solve_ivp (the run's time ÷ its "
              "rhs calls): " + "; ".join(f"{name} {t * 1e6:.1f} µs (alone {statistics.median(times[name]) * 1e6:.2f})"
                                         for name, t in inside.items()) + "."]
    text = "\n".join(lines) + "\n"
    print(text)
    args.results.parent.mkdir(parents=True, exist_ok=True)
    staged = args.results.with_name(f".{args.results.name}.{os.getpid()}.tmp")
    staged.write_text(text)
    os.replace(staged, args.results)


if __name__ == "__main__":
    main()
