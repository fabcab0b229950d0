"""Whether the learnt thread choice (runtime/sharing.py) picks the faster of one thread and all cores.

    python benchmarks/threads.py [--sizes 32 48 64 80 96 128 256] [--points 3000 10000 30000 100000]
                                 [--repeats 21] [--pause-ms 50]

Three ways of calling the same kernel, interleaved call by call (the order
rotated every round): `threads=1`; all cores forced (the learnt choice
replaced by "always share"); all cores as learnt, the default.  First the
scene (`render(..., out=)`, the default variant, square frames), then a
light compile()d function (the README's first example, exp and cos of a
quadratic, into `out=`) at numbers of points.  Every call follows a pause
(`--pause-ms`, as benchmarks/peers.py does; 0 for back-to-back calls).  The
forced calls teach the schedule as any shared call does, so the learnt
calls see both choices measured.  Also recorded: the wake-up of an idle
vCPU before and after, a tiny numpy operation after the pause
(benchmarks/wake.py), and the schedule's estimates at the end.  Writes
benchmarks/results/threads.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402

from benchmarks.peers import machine  # noqa: E402
from benchmarks.wake import cold_start, wake_latency  # noqa: E402
from symcompile import Scene, compile, render  # noqa: E402
from symcompile.runtime import available_cores, sharing  # noqa: E402
from symcompile.scene import write_atomic  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
MODES = ("1 thread", "all cores, forced", "all cores, learnt")


def interleaved(calls: dict[str, dict[str, Callable[[], None]]], repeats: int,
                pause_s: float) -> dict[str, dict[str, float]]:
    """Median seconds per case and mode, the modes' order rotated every round."""
    learnt = sharing.share_out
    times: dict[str, dict[str, list[float]]] = {case: {m: [] for m in MODES} for case in calls}
    for r in range(repeats):
        for case, by_mode in calls.items():
            order = MODES[r % 3:] + MODES[:r % 3]
            for mode in order:
                sharing.share_out = (lambda *a: True) if mode == "all cores, forced" else learnt
                if pause_s:
                    time.sleep(pause_s)
                start = time.perf_counter()
                by_mode[mode]()
                times[case][mode].append(time.perf_counter() - start)
    sharing.share_out = learnt
    return {case: {m: statistics.median(v) for m, v in by_mode.items()} for case, by_mode in times.items()}


def scene_calls(sizes: list[int], cores: int) -> dict[str, dict[str, Callable[[], None]]]:
    scene, calls = Scene(), {}
    for n in sizes:
        out = render(scene, n, n)  # built and warmed outside the clock
        calls[f"scene {n}²"] = {m: (lambda n=n, out=out, t=(1 if m == "1 thread" else cores):
                                    render(scene, n, n, threads=t, out=out)) for m in MODES}
    return calls


def function_calls(points: list[int], cores: int) -> dict[str, dict[str, Callable[[], None]]]:
    x, y, k = sp.symbols("x y k")
    f = compile([x, y, k], sp.exp(-k * (x**2 + y**2)) * sp.cos(x * y))
    rng, calls = np.random.default_rng(0), {}
    for n in points:
        X, Y, out = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), np.empty(n)
        f(X, Y, 2.0, out=out)
        calls[f"light function, {n} points"] = {
            m: (lambda X=X, Y=Y, out=out, t=(1 if m == "1 thread" else cores): f(X, Y, 2.0, threads=t, out=out))
            for m in MODES}
    return calls


def report(results: dict[str, dict[str, float]], args: argparse.Namespace, cores: int, wake: dict) -> str:
    info = machine()
    lines = ["# The learnt thread choice against one thread and all cores forced", "",
             f"Machine: {info['cpu']}; {cores} cores; {info['platform']}; python {info['python']}, "
             f"numpy {info['numpy']}, sympy {info['sympy']}.  ",
             f"Median of {args.repeats} calls per cell, modes interleaved call by call (order rotated every "
             f"round), a {args.pause_ms:g} ms pause before every call.  "]
    if wake.get("before") and wake.get("after"):
        lines.append(f"Waking an idle vCPU (`benchmarks/wake.py`): median {wake['before']['median_us']:.0f} µs "
                     f"before, {wake['after']['median_us']:.0f} µs after; a tiny numpy operation "
                     f"{wake['cold']['warm_us']:.1f} µs back to back, {wake['cold']['after_pause_us']:.1f} µs "
                     "right after the pause.  ")
    h = sharing._hand_off
    lines += [f"The schedule's estimates at the end: hand-off {h.hand_off * 1e6:.0f} µs, first helper's "
              f"arrival {h.arrival * 1e6:.0f} µs, wait for the helpers {h.wait * 1e6:.0f} µs (medians of the "
              f"last {len(h.arrivals)} shared calls).", "",
              "| case | " + " | ".join(f"{m}, µs" for m in MODES) + " | learnt ÷ best of the other two |",
              "|---|" + "---|" * (len(MODES) + 1)]
    for case, by_mode in results.items():
        best = min(by_mode["1 thread"], by_mode["all cores, forced"])
        lines.append(f"| {case} | " + " | ".join(f"{by_mode[m] * 1e6:.0f}" for m in MODES)
                     + f" | {by_mode['all cores, learnt'] / best:.2f}x |")
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[32, 48, 64, 80, 96, 128, 256])
    parser.add_argument("--points", type=int, nargs="+", default=[3000, 10000, 30000, 100000])
    parser.add_argument("--repeats", type=int, default=21)
    parser.add_argument("--pause-ms", type=float, default=50.0)
    args = parser.parse_args()
    if min(args.sizes) < 1 or min(args.points) < 1 or args.repeats < 1 or args.pause_ms < 0:
        parser.error("--sizes and --points must be ≥ 1, --repeats ≥ 1, --pause-ms ≥ 0")
    cores = available_cores()
    if cores < 2:
        parser.error("needs at least two cores")
    wake = {"before": wake_latency(args.pause_ms or 50.0)}
    print("scene …", flush=True)
    results = interleaved(scene_calls(args.sizes, cores), args.repeats, args.pause_ms * 1e-3)
    print("light function …", flush=True)
    results.update(interleaved(function_calls(args.points, cores), args.repeats, args.pause_ms * 1e-3))
    wake["after"] = wake_latency(args.pause_ms or 50.0)
    wake["cold"] = cold_start(args.pause_ms or 50.0)
    text = report(results, args, cores, wake)
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_atomic(RESULTS / "threads.md", text.encode())
    payload = {"machine": machine(), "cores": cores, "repeats": args.repeats, "pause_ms": args.pause_ms,
               "wake": wake, "median_s": results}
    write_atomic(RESULTS / "threads.json", json.dumps(payload, indent=1).encode())
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
