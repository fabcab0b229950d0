"""The render against the kernel committed before the one-emitter rewrite (commit 0673605), side by side.

That kernel had its own entry point (`symc_render`, rows of a whole image);
its C is taken from git, built with today's compiler and flags, and timed
interleaved with `render()` on one thread into reused outputs.  Both outputs
are compared bit for bit first.

    python benchmarks/previous_kernel.py [--size 1024] [--repeats 15] [--variant blinn_strict_d1_regularized]
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

import cffi
import numpy as np
from cffi.recompiler import make_c_source

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from symcompile import Scene, render  # noqa: E402
from symcompile.jit.build import compiler, flags  # noqa: E402

COMMIT = "0673605"
OLD_CDEF = """
void symc_render(const double *params, int64_t width, int64_t height, int64_t row0, int64_t row1,
                 double *radiance, uint8_t *pcode, uint8_t *rcode, double *tvals);
const char *symc_param_names(void);
"""


def build_old(variant: str, tmp: Path):
    source = subprocess.run(["git", "show", f"{COMMIT}:kernels/{variant}.c"], capture_output=True, text=True,
                            check=True, cwd=Path(__file__).resolve().parents[1]).stdout
    ffi = cffi.FFI()
    ffi.cdef(OLD_CDEF)
    make_c_source(ffi, "previous", source, str(tmp / "previous.c"), verbose=False)
    fl = flags()
    libs = [f for f in fl if f.startswith("-l")]
    subprocess.run([*compiler(), *[f for f in fl if f not in libs], f"-I{sysconfig.get_paths()['include']}",
                    str(tmp / "previous.c"), "-o", str(tmp / "previous.so"), *libs], check=True)
    spec = importlib.util.spec_from_file_location("previous", tmp / "previous.so")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--size", type=int, default=1024)
    p.add_argument("--repeats", type=int, default=15)
    p.add_argument("--variant", default="blinn_strict_d1_regularized")
    args = p.parse_args()
    model, selftest, depth, _ = args.variant.split("_")
    scene = Scene(model=model, selftest=selftest, depth=int(depth[1:]))
    with tempfile.TemporaryDirectory() as tmp:
        m = build_old(args.variant, Path(tmp))
        values = scene.kernel_values()
        params = np.array([values[n] for n in m.ffi.string(m.lib.symc_param_names()).decode().split()])
        n = args.size
        rad, pc = np.empty((n, n, 3)), np.empty((n, n), np.uint8)
        rc = np.empty_like(pc)

        def previous() -> None:
            m.lib.symc_render(m.ffi.from_buffer("double[]", params), n, n, 0, n, m.ffi.from_buffer("double[]", rad),
                              m.ffi.from_buffer("uint8_t[]", pc), m.ffi.from_buffer("uint8_t[]", rc), m.ffi.NULL)

        new = render(scene, n, n, threads=1)
        previous()
        same = np.array_equal(rad, new.radiance) and np.array_equal(pc, new.pcode) and np.array_equal(rc, new.rcode)
        times: dict[str, list[float]] = {"previous": [], "now": []}
        for _ in range(args.repeats):
            for name, call in (("previous", previous), ("now", lambda: render(scene, n, n, threads=1, out=new))):
                t = time.perf_counter()
                call()
                times[name].append(time.perf_counter() - t)
                time.sleep(0.05)
    print(f"{args.variant} at {n}², 1 thread, reused outputs, {args.repeats} interleaved runs; outputs bit-identical: "
          f"{same}")
    for name, ts in times.items():
        print(f"  {name:8s} median {np.median(ts) * 1e3:7.2f} ms   min {min(ts) * 1e3:7.2f} ms")
    print(f"  previous / now (medians): {np.median(times['previous']) / np.median(times['now']):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
