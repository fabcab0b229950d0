"""What the vector types buy: the same generated C at the default width, at 8 pixels per vector and at 1.

    python benchmarks/simd.py [--size 1024] [--repeats 9] [--compilers gcc clang-14]

Builds the default kernel three times per compiler (-DSYMC_W=1 turns every
vector into one lane; -DSYMC_W=8 is AVX-512's width, or without it two AVX
halves: two blocks of 4 pixels interleaved instruction by instruction),
counts packed (ymm) and scalar double instructions in each object's assembly,
and times them on one thread, interleaved, on the default scene.  Without
AVX-512, GCC keeps an 8-lane vector in memory (each operation loads and stores
its halves); Clang keeps it in two registers, so Clang's 8-lane build is the
test of whether interleaving two blocks pays on this CPU.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from symcompile import Scene, render  # noqa: E402
from symcompile.jit import build as jb  # noqa: E402
from symcompile.jit import scene_kernels as js  # noqa: E402
from symcompile.variant import Variant  # noqa: E402


def instruction_mix(extra: list[str]) -> dict[str, int]:
    source = js.kernel_source(Variant())
    with tempfile.TemporaryDirectory() as tmp:
        c, s = Path(tmp) / "k.c", Path(tmp) / "k.s"
        c.write_text(source)
        flags = [f for f in jb.flags() if f not in ("-shared", "-fPIC") and not f.startswith("-l")]
        subprocess.run([*jb.compiler(), *flags, *extra, "-S", str(c), "-o", str(s)], check=True)
        asm = s.read_text()
    return {"packed (ymm) double ops": len(re.findall(r"\bv\w+pd\s[^\n]*%ymm", asm)),
            "scalar double ops": len(re.findall(r"\bv\w+sd\s", asm))}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--compilers", nargs="+", default=[os.environ.get("CC", "")],
                        help="C compilers to build with (default: $CC, else Python's)")
    args = parser.parse_args()
    scene, n = Scene(), args.size
    widths = (("default width", ""), ("8 pixels per vector", "-DSYMC_W=8"), ("1 pixel per vector", "-DSYMC_W=1"))
    builds = [(cc, label, extra) for cc in args.compilers for label, extra in widths]
    saved = {k: os.environ.get(k) for k in ("CC", "SYMCOMPILE_CFLAGS")}

    def use(cc: str, extra: str) -> None:
        os.environ["SYMCOMPILE_CFLAGS"] = extra
        if cc:
            os.environ["CC"] = cc
        else:
            os.environ.pop("CC", None)

    results = {}
    for cc, label, extra in builds:
        use(cc, extra)
        render(scene, 8, 8)  # build outside the clock
        results[cc, label] = {"mix": instruction_mix(extra.split()), "times": [], "compiler": jb.compiler()[0]}
    for _ in range(args.repeats):
        for cc, label, extra in builds:
            use(cc, extra)
            results[cc, label]["times"].append(render(scene, n, n, threads=1).seconds)
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v
    print(f"default scene, {n}², 1 thread, median of {args.repeats}, builds interleaved; flags {' '.join(jb.flags())}")
    for cc in args.compilers:
        base = statistics.median(results[cc, "1 pixel per vector"]["times"])
        for label, _ in widths:
            r = results[cc, label]
            t = statistics.median(r["times"])
            print(f"{r['compiler']:<10} {label:<22} {t * 1e3:8.1f} ms  speed-up {base / t:4.2f}x  {r['mix']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
