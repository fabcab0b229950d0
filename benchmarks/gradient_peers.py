"""The gradient image of the scene by symcompile, Dr.Jit AD and JAX: time for k parameters, and agreement.

    python benchmarks/gradient_peers.py [--sizes 256 512] [--params Cb,L0_pos,matA,shin] [--repeats 5]

Same scene (the defaults: depth 1, blinn, strict), same pixels (spp 1: point samples, so every pixel
is an interior pixel and automatic differentiation of the samples is the exact derivative), same
parameters, one run.  Two jobs:

- the image's Jacobian d radiance / dθ, (H, W, 3, k): symcompile's gradient render (one compiled
  pass, forward-mode tangents cse'd with the values), Dr.Jit forward mode (`drjit.llvm.ad`: one traced
  forward pass per parameter), JAX `jax.jit(jax.jacfwd(f))` (x64, CPU);
- the gradient of a loss Σ (I − target)², (k,): symcompile from the same Jacobian (2 Jᵀr), Dr.Jit
  reverse mode (one backward pass), JAX `jax.jit(jax.grad(loss))`.

The peers run one array program (`benchmarks/ports/ad_port.py`) with every scene number a variable of
the trace.  Every row is checked against symcompile before it is timed: the largest |Δ| over pixels and
channels relative to the largest |symcompile| of that parameter (worst parameter), or the largest
relative difference of the loss gradient.  First calls (tracing, JIT, compiling) are timed apart;
warm calls are interleaved row by row, each followed by a 50 ms pause (Dr.Jit's workers spin after
returning), and the median is reported.  Writes benchmarks/results/gradient_peers.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from importlib.metadata import version
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from symcompile import Scene, render  # noqa: E402
from symcompile.gradients.names import expand  # noqa: E402
from symcompile.runtime import available_cores  # noqa: E402
from symcompile.scene import write_atomic  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
PAUSE_S = 0.05
THREADS = 2
TOO_SLOW_S = 20.0  # a row whose warm call takes longer is timed once at a size, and not run at larger sizes


class Row:
    def __init__(self, name: str, job: str, run: Callable[[], np.ndarray], note: str = ""):
        self.name, self.job, self.run, self.note = name, job, run, note
        self.first_s: float | None = None
        self.times: list[float] = []
        self.agreement: float | None = None


def symcompile_rows(scene: Scene, target: np.ndarray, names: tuple[str, ...], n: int) -> list[Row]:
    def jacobian() -> np.ndarray:
        out = render(scene, n, n, grad=names, threads=THREADS)
        return next(iter(out.grad.values())).base

    def loss_gradient() -> np.ndarray:
        out = render(scene, n, n, grad=names, threads=THREADS)
        jac = next(iter(out.grad.values())).base
        return 2.0 * np.einsum("hwc,hwck->k", out.radiance - target, jac)

    return [Row("symcompile plain render (no derivatives)", "plain", lambda: render(scene, n, n, threads=THREADS)
                .radiance, f"{THREADS} threads"),
            Row("symcompile gradient render", "jacobian", jacobian, f"{THREADS} threads, one compiled pass"),
            Row("symcompile gradient render + 2 Jᵀr", "loss gradient", loss_gradient, f"{THREADS} threads")]


def drjit_rows(scene: Scene, target: np.ndarray, names: tuple[str, ...], n: int) -> list[Row]:
    from benchmarks.ports.ad_port import DrJitOps, scene_values, trace

    ops = DrJitOps()
    dr = ops.dr
    values = scene_values(scene)
    goal = [ops.Float64(np.ascontiguousarray(target[..., i]).ravel()) for i in range(3)]

    def forward() -> np.ndarray:
        out = np.empty((n, n, 3, len(names)))
        for k, name in enumerate(names):
            p = {m: ops.Float64(v) for m, v in values.items()}
            dr.enable_grad(p[name])
            rgb = trace(ops, p, scene, n, n)
            dr.forward(p[name])
            grads = [dr.grad(c) for c in rgb]
            dr.eval(grads)
            dr.sync_thread()
            out[..., k] = np.stack([g.numpy() for g in grads], -1).reshape(n, n, 3)
        return out

    def reverse() -> np.ndarray:
        p = {m: ops.Float64(v) for m, v in values.items()}
        for name in names:
            dr.enable_grad(p[name])
        rgb = trace(ops, p, scene, n, n)
        loss = dr.sum(sum((c - g) * (c - g) for c, g in zip(rgb, goal)))
        dr.backward(loss)
        grads = [dr.grad(p[name]) for name in names]
        dr.eval(grads)
        dr.sync_thread()
        return np.array([g.numpy()[0] for g in grads])

    def primal() -> np.ndarray:
        p = {m: ops.Float64(v) for m, v in values.items()}
        rgb = trace(ops, p, scene, n, n)
        dr.eval(rgb)
        dr.sync_thread()
        return np.stack([c.numpy() for c in rgb], -1).reshape(n, n, 3)

    note = f"drjit {version('drjit')}, llvm, traced per call"
    return [Row("Dr.Jit image, no derivatives (the same program)", "plain", primal, note),
            Row("Dr.Jit AD forward mode (one pass per parameter)", "jacobian", forward, note),
            Row("Dr.Jit AD reverse mode (one backward pass)", "loss gradient", reverse, note)]


def jax_rows(scene: Scene, target: np.ndarray, names: tuple[str, ...], n: int) -> list[Row]:
    from benchmarks.ports.ad_port import JaxOps, scene_values, trace

    ops = JaxOps()
    import jax
    import jax.numpy as jnp

    values = scene_values(scene)
    base = {m: jnp.float64(v) for m, v in values.items()}
    goal = jnp.asarray(target)

    def image(theta):
        p = dict(base)
        p.update({name: theta[k] for k, name in enumerate(names)})
        return jnp.stack(trace(ops, p, scene, n, n), -1).reshape(n, n, 3)

    theta = jnp.array([values[name] for name in names])
    jac = jax.jit(jax.jacfwd(image))
    grad = jax.jit(jax.grad(lambda t: jnp.sum((image(t) - goal) ** 2)))
    plain = jax.jit(image)
    note = f"jax {version('jax')}, x64, CPU, jit"
    return [Row("JAX image, no derivatives (the same program)", "plain",
                lambda: np.asarray(plain(theta).block_until_ready()), note),
            Row("JAX jacfwd", "jacobian", lambda: np.asarray(jac(theta).block_until_ready()), note),
            Row("JAX grad (reverse) of the loss", "loss gradient", lambda: np.asarray(grad(theta).block_until_ready()),
                note)]


def agreement(row: Row, reference: dict[str, np.ndarray]) -> float:
    value = row.run()
    if row.job == "plain":
        return float(np.abs(value - reference["plain"]).max())
    if row.job == "jacobian":
        ref = reference["jacobian"]
        scale = np.maximum(np.abs(ref).max(axis=(0, 1, 2)), 1e-300)
        return float((np.abs(value - ref).max(axis=(0, 1, 2)) / scale).max())
    ref = reference["loss gradient"]
    return float((np.abs(value - ref) / np.maximum(np.abs(ref), 1e-300)).max())


def measure(rows: list[Row], reference: dict[str, np.ndarray], repeats: int) -> None:
    for row in rows:
        start = time.perf_counter()
        row.agreement = agreement(row, reference)  # the first call: trace, JIT, compile (or the cache)
        row.first_s = time.perf_counter() - start
        time.sleep(PAUSE_S)
    for _ in range(repeats):
        for row in rows:
            if row.times and row.times[-1] > TOO_SLOW_S:  # one warm call is measure enough
                continue
            start = time.perf_counter()
            row.run()
            row.times.append(time.perf_counter() - start)
            time.sleep(PAUSE_S)


def machine() -> dict[str, str]:
    return {"machine": platform.machine(), "cores": str(available_cores()), "python": platform.python_version(),
            "numpy": version("numpy"), "sympy": version("sympy"), "date": time.strftime("%Y-%m-%d %H:%M"),
            "load": f"{os.getloadavg()[0]:.2f}"}


def report(results: dict, names: tuple[str, ...], repeats: int) -> str:
    m = results["machine"]
    lines = ["# Gradient peers", "",
             f"Default scene (blinn, strict, depth 1), spp 1, k = {len(names)} parameters ({', '.join(names)}); "
             f"warm medians of {repeats}, rows interleaved, {PAUSE_S * 1e3:.0f} ms pause after every call; "
             f"{m['machine']}, {m['cores']} cores, Python {m['python']}, {m['date']}. "
             f"1-min load average {m['load']} at the start (2 cores: above ~0.5 the timings are noisy).", "",
             "| size | job | row | first call s | warm ms | vs symcompile plain | vs symcompile same job | agreement | "
             "notes |", "|---|---|---|---|---|---|---|---|---|"]
    for size, rows in results["sizes"].items():
        plain = rows[0]["median_s"]
        ours = {r["job"]: r["median_s"] for r in rows if r["name"].startswith("symcompile")}
        for r in rows:
            same = r["median_s"] / ours[r["job"]] if r["job"] in ours else float("nan")
            lines.append(f"| {size}² | {r['job']} | {r['name']} | {r['first_s']:.2f} | {r['median_s'] * 1e3:.1f} | "
                         f"{r['median_s'] / plain:.2f}x | {same:.2f}x | {r['agreement']:.1e} | {r['note']} |")
    slow = sorted({r["name"] for rows in results["sizes"].values() for r in rows if r["median_s"] > TOO_SLOW_S})
    if slow:
        lines += ["", f"Not run at larger sizes (a warm call over {TOO_SLOW_S:g} s): {', '.join(slow)}."]
    lines += ["", "Agreement: jacobian rows, the largest |Δ| relative to symcompile's largest |d I/dθ| of that "
              "parameter (worst parameter); loss-gradient rows, the largest relative difference; the plain row, "
              "max |ΔI| against the gradient render's radiance.",
              f"The bound of issue 9 for the gradient render: (1 + k) = {1 + len(names)} plain renders "
              f"(aim 1 + k/2 = {1 + len(names) / 2:g})."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512])
    parser.add_argument("--params", default="Cb,L0_pos,matA,shin")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", default=str(RESULTS))
    args = parser.parse_args(argv)
    names = expand(args.params.split(","), "--params")
    scene = Scene()
    results = {"machine": machine(), "parameters": list(names), "sizes": {}}
    too_slow: set[str] = set()
    for n in args.sizes:
        target = render(scene.replace(Cb=(0.51, 0.5, 1.3)), n, n).radiance
        out = render(scene, n, n, grad=names, threads=THREADS)
        jac = next(iter(out.grad.values())).base
        reference = {"plain": out.radiance, "jacobian": jac,
                     "loss gradient": 2.0 * np.einsum("hwc,hwck->k", out.radiance - target, jac)}
        rows = symcompile_rows(scene, target, names, n) + drjit_rows(scene, target, names, n) + \
            jax_rows(scene, target, names, n)
        rows = [r for r in rows if r.name not in too_slow]
        measure(rows, reference, args.repeats)
        too_slow |= {r.name for r in rows if statistics.median(r.times) > TOO_SLOW_S}
        results["sizes"][str(n)] = [{"name": r.name, "job": r.job, "first_s": r.first_s,
                                     "median_s": statistics.median(r.times), "times_s": r.times,
                                     "agreement": r.agreement, "note": r.note} for r in rows]
        print(f"{n}²: " + ", ".join(f"{r.name} {statistics.median(r.times) * 1e3:.1f} ms" for r in rows), flush=True)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(out_dir / "gradient_peers.json", (json.dumps(results, indent=2) + "\n").encode())
    text = report(results, names, args.repeats)
    write_atomic(out_dir / "gradient_peers.md", text.encode())
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
