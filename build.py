"""Regenerate kernels/ from the sympy front end and prebuild every variant.

    python build.py            # regenerate kernels/*.c (byte-identical if nothing changed) + compile
                               # them and the runtime's C helpers into the cache
    python build.py --check    # fail if kernels/ is stale, compile nothing
"""

from __future__ import annotations

import argparse
import sys
import time

from symcompile.jit.build import cache_dir
from symcompile.jit.prebuild import regenerate, regenerate_and_prebuild
from symcompile.runtime import build_helpers


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="only check that kernels/ is current")
    parser.add_argument("--jobs", type=int, default=2, help="parallel compiles (default 2)")
    args = parser.parse_args()
    start = time.perf_counter()
    if args.check:
        stale = [v.name for v in regenerate(write=False)]
        if stale:
            print(f"kernels/ is stale for {len(stale)} variants: {', '.join(stale)}", file=sys.stderr)
            return 1
        print("kernels/ is current")
        return 0
    changed, seconds = regenerate_and_prebuild(jobs=args.jobs, progress=print)
    print(f"kernels/: {len(changed)} file(s) changed"
          + (f" ({', '.join(v.name for v in changed)})" if changed else ""))
    t = time.perf_counter()
    build_helpers()
    seconds += time.perf_counter() - t
    print(f"{'runtime helpers':<32} {time.perf_counter() - t:6.2f} s")
    print(f"regenerated and prebuilt into {cache_dir()} in {seconds:.1f} s (total {time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
