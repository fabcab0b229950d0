"""What a gradient render costs against a plain render of the same frame (issue 9: ≤ 1 + k, aim 1 + k/2).

    python benchmarks/gradient_cost.py [--sizes 256 512 1024] [--threads 1 2] [--repeats 9]
                                       [--sets R Cb_x matA_r Cb Cb,L0_pos,matA]

Default scene (depth 1, blinn, strict), spp 1 (the grid kernel alone: values and tangents in one pass),
fresh outputs as a user's call makes them.  For every size and thread count the plain render and the
gradient render of every parameter set run interleaved, each call followed by a 20 ms pause; the
ratio is median(gradient) / median(plain) of the same run.  Writes benchmarks/results/gradient_cost.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.compile_ports.report import machine  # noqa: E402
from symcompile import Scene, render  # noqa: E402
from symcompile.gradients.names import expand  # noqa: E402
from symcompile.scene import write_atomic  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
PAUSE_S = 0.02
DEFAULT_SETS = ["R", "Cb_x", "matA_r", "Cb", "Cb,L0_pos,matA"]


def _seconds(fn) -> float:
    start = time.perf_counter()
    fn()
    took = time.perf_counter() - start
    time.sleep(PAUSE_S)
    return took


def measure(size: int, threads: int, sets: list[tuple[str, ...]], repeats: int) -> list[dict]:
    scene = Scene()
    for names in sets:  # warm: compiled, loaded, pages of the allocator touched
        render(scene, size, size, grad=names, threads=threads)
    render(scene, size, size, threads=threads)
    plain: list[float] = []
    grads: dict[tuple[str, ...], list[float]] = {names: [] for names in sets}
    for _ in range(repeats):
        plain.append(_seconds(lambda: render(scene, size, size, threads=threads)))
        for names in sets:
            grads[names].append(_seconds(lambda n=names: render(scene, size, size, grad=n, threads=threads)))
    base = statistics.median(plain)
    return [{"size": size, "threads": threads, "parameters": ",".join(names), "k": len(names),
             "plain_ms": base * 1e3, "gradient_ms": statistics.median(t) * 1e3,
             "ratio": statistics.median(t) / base, "bound": 1 + len(names), "aim": 1 + len(names) / 2,
             "plain_s": plain, "gradient_s": t} for names, t in grads.items()]


def markdown(rows: list[dict], info: dict) -> str:
    lines = ["# Gradient render cost against a plain render (spp 1, default scene)", "",
             f"Machine: {info['cpu']}, {info['cores']} cores; {info['platform']}; Python {info['python']}, "
             f"numpy {info['numpy']}, {info['gcc']}; commit {info.get('commit', '?')}; "
             f"{info['repeats']} interleaved repeats, medians; "
             f"1-min load average {info['load']:.2f} at the start.", "",
             "| size | threads | parameters | k | plain ms | gradient ms | ratio | bound 1 + k | aim 1 + k/2 |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mark = "" if r["ratio"] <= r["bound"] else " (over)"
        lines.append(f"| {r['size']}² | {r['threads']} | {r['parameters']} | {r['k']} | {r['plain_ms']:.1f} | "
                     f"{r['gradient_ms']:.1f} | {r['ratio']:.2f}{mark} | {r['bound']} | {r['aim']:g} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--sets", nargs="+", default=DEFAULT_SETS,
                        help="parameter sets, each comma-separated names or vector fields (default: %(default)s)")
    args = parser.parse_args()
    if args.repeats < 1 or any(s < 1 for s in args.sizes) or any(t < 1 for t in args.threads):
        parser.error("--repeats, --sizes and --threads must be positive")
    try:
        sets = [expand(tuple(s.split(","))) for s in args.sets]
    except ValueError as err:
        parser.error(f"--sets: {err}")
    with open("/proc/loadavg") as f:
        load = float(f.read().split()[0])
    info = {**machine(), "repeats": args.repeats, "load": load}
    rows = []
    for size in args.sizes:
        for threads in args.threads:
            rows += measure(size, threads, sets, args.repeats)
            for r in rows[-len(sets):]:
                print(f"{size}² {threads} thread(s) {r['parameters']}: {r['ratio']:.2f}x "
                      f"({r['gradient_ms']:.1f} / {r['plain_ms']:.1f} ms)", flush=True)
    RESULTS.mkdir(parents=True, exist_ok=True)
    write_atomic(RESULTS / "gradient_cost.json", json.dumps({"machine": info, "rows": rows}, indent=1).encode())
    write_atomic(RESULTS / "gradient_cost.md", markdown(rows, info).encode())
    print(markdown(rows, info))
    return 0


if __name__ == "__main__":
    sys.exit(main())
