"""The box filter's cost (docs/scene.md §13): a filtered spp-1 render against an unfiltered one.

    python benchmarks/box_filter.py [--rounds 15] [--sizes 256,1024] [--threads 1] [--out FILE.md]

For each preset (moire, chapter4) and size, the two renders alternate round by round in one process
(interleaved: a busy machine slows both alike), each round the median of `repeat` calls into reused
outputs (`out=`); the table gives the median round of each and their ratio, with unfiltered spp 4
and spp 16 beside them for scale.  The kernels are built and warm before the clock starts.
Prints the machine, versions and a markdown table; `--out` also writes it (atomically).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

import symcompile
from symcompile.scene import write_atomic

CASES = (("point spp 1", 1, None), ("box spp 1", 1, "box"), ("point spp 4", 4, None), ("point spp 16", 16, None))


def _cpu() -> str:
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return platform.processor() or platform.machine()
    info = {key.strip(): value.strip() for key, _, value in (line.partition(":") for line in lines)}
    return f"{info.get('model name', '?')} (family {info.get('cpu family', '?')})"


def measure(preset: str, size: int, rounds: int, threads: int, repeat: int) -> dict[str, float]:
    """Median round (seconds per render) of each case, the cases interleaved round by round."""
    scene = symcompile.Scene.preset(preset)
    outs = {}
    for name, spp, filt in CASES:
        outs[name] = symcompile.render(scene, size, size, spp=spp, filter=filt, threads=threads)  # build, warm
    times: dict[str, list[float]] = {name: [] for name, _, _ in CASES}
    for _ in range(rounds):
        for name, spp, filt in CASES:
            calls = []
            for _ in range(repeat if spp == 1 else 1):
                t = time.perf_counter()
                symcompile.render(scene, size, size, spp=spp, filter=filt, threads=threads,
                                  out=outs[name] if spp == 1 else None)
                calls.append(time.perf_counter() - t)
            times[name].append(statistics.median(calls))
    return {name: statistics.median(v) for name, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--sizes", default="256,1024")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    lines = [
        "# Box filter cost (benchmarks/box_filter.py)", "",
        f"machine: {_cpu()}, {os.cpu_count()} CPUs; Python {platform.python_version()}, numpy {np.__version__}, "
        f"symcompile {symcompile.__version__}; threads={args.threads}; {args.rounds} interleaved rounds, "
        f"each the median of {args.repeat} spp-1 calls (reused outputs) or one supersampled call", "",
        "| preset | size | point spp 1 (ms) | box spp 1 (ms) | box / point | point spp 4 (ms) | point spp 16 (ms) |",
        "|---|---|---|---|---|---|---|",
    ]
    for size in (int(s) for s in args.sizes.split(",")):
        for preset in ("moire", "chapter4"):
            t = measure(preset, size, args.rounds, args.threads, args.repeat)
            ratio = t["box spp 1"] / t["point spp 1"]
            lines.append(f"| {preset} | {size}² | {1e3 * t['point spp 1']:.3f} | {1e3 * t['box spp 1']:.3f} | "
                         f"{ratio:.2f} | {1e3 * t['point spp 4']:.2f} | {1e3 * t['point spp 16']:.2f} |")
            print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        write_atomic(Path(args.out), text.encode())


if __name__ == "__main__":
    main()
