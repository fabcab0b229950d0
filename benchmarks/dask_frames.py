"""A 16384² frame on a 2-worker LocalCluster (2 GB each): time, worker memory, Dask's overhead per task.

    python benchmarks/dask_frames.py [--size 16384] [--chunks 512 1024 2048 4096] [--repeats 3]
                                     [--workers 2] [--memory-limit 2GB] [--smoke]

1. Must hold (issue 10): the frame's mean (`render_array(...).mean(axis=(0, 1))`)
   and its uint8 RGB Zarr store (`write_zarr(render_array(..., field="rgb8"))`)
   complete on `--workers` worker processes of one thread each under a memory
   limit of `--memory-limit` each, with no worker dying (the set of worker
   addresses is the same before and after; a nanny's restart would change it).
   Each worker's peak RSS (VmHWM) is reset before each phase, so it is that
   phase's.  One chunk is checked against the local render
   of its window, bit for bit, and the mean against the single-process one.
2. Overhead per task: the same chunks rendered one after another in this one
   process (`render(window=…)` on all cores, no Dask), each reduced (the mean:
   a per-chunk sum) exactly as the tasks are.  Dask's overhead per task, two
   ways: by wall time, (cluster wall − single-process wall) × workers / tasks;
   and by CPU time, (the workers' CPU seconds + this process's, which runs the
   scheduler and the client, − the single process's CPU seconds) / tasks.  On a
   busy machine the first drowns in other processes' load; the second counts
   only what these processes do — including what the workers, nannies and
   scheduler burn while idle (heartbeats, memory monitors), measured apart over
   `IDLE_S` seconds and subtracted at that rate over each run's wall time, so
   that the per-task figure is what a task costs beyond its kernel.
3. Chunk-size scaling: both, for every chunk size, rows interleaved round by
   round with a pause after each call; medians of `--repeats` rounds.
Writes benchmarks/results/dask_frames.{md,json} (`--smoke`: a small run, written nowhere).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import resource
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import dask  # noqa: E402
import distributed  # noqa: E402
import zarr  # noqa: E402
from distributed import Client, LocalCluster  # noqa: E402

import symcompile  # noqa: E402
import symcompile.dask as sd  # noqa: E402
from symcompile import Scene, render  # noqa: E402
from symcompile.images import to_rgb8  # noqa: E402
from symcompile.jit.build import cpu_identity  # noqa: E402
from symcompile.runtime import available_cores  # noqa: E402
from symcompile.scene import write_atomic  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
PAUSE_S = 0.5  # after every call: the workers' and this process's threads settle, the page cache drains
MUST_HOLD_CHUNK = 2048
IDLE_S = 10.0  # the idle cluster's CPU rate is measured over this long


def reset_peak_rss() -> None:
    """Start this process's peak RSS (VmHWM) over from its current RSS (Linux: /proc/self/clear_refs)."""
    Path("/proc/self/clear_refs").write_text("5")


def peak_rss_mib() -> float:
    """This process's peak resident set since the last reset (VmHWM), run on each worker."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmHWM in /proc/self/status")


def cpu_seconds() -> float:
    """User + system CPU time of this process (all its threads) so far; run on each worker too."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def cluster_cpu(client: Client) -> float:
    """CPU seconds of every worker process and of this one (the scheduler and the client) so far."""
    return sum(client.run(cpu_seconds).values()) + cpu_seconds()


def idle_cpu_rate(client: Client) -> float:
    """CPU seconds per second that the idle cluster (workers, nannies, scheduler, client) spends."""
    cpu, start = cluster_cpu(client), time.perf_counter()
    time.sleep(IDLE_S)
    return (cluster_cpu(client) - cpu) / (time.perf_counter() - start)


def fresh_workers(client: Client, scene: Scene, n: int) -> set[str]:
    """Load the kernel on each worker, then start their peak RSS over: (their addresses)."""
    client.wait_for_workers(n)
    workers = set(client.scheduler_info()["workers"])
    for address in workers:  # every worker loads the kernel before timing starts
        client.submit(render, scene, 16, 16, threads=1, window=(0, 1, 0, 1), workers=[address], pure=False).result()
    client.run(reset_peak_rss)
    return workers


def cluster_mean(client: Client, scene: Scene, size: int, chunk: int) -> tuple[float, float, np.ndarray]:
    """(wall s, CPU s of the workers and this process, the mean)."""
    arr = sd.render_array(scene, size, size, chunks=chunk)
    cpu, start = cluster_cpu(client), time.perf_counter()
    mean = client.compute(arr.mean(axis=(0, 1))).result()
    return time.perf_counter() - start, cluster_cpu(client) - cpu, mean


def single_mean(scene: Scene, size: int, chunk: int) -> tuple[float, float, np.ndarray]:
    """The same chunks in this process, one after another on all cores, each summed as its task sums it."""
    cpu, start = cpu_seconds(), time.perf_counter()
    total = np.zeros(3)
    for r0 in range(0, size, chunk):
        for c0 in range(0, size, chunk):
            window = (r0, min(r0 + chunk, size), c0, min(c0 + chunk, size))
            total += render(scene, size, size, window=window).radiance.sum(axis=(0, 1))
    return time.perf_counter() - start, cpu_seconds() - cpu, total / (size * size)


def cluster_zarr(client: Client, scene: Scene, size: int, chunk: int, folder: Path) -> tuple[float, int]:
    path = folder / "frame.zarr"
    start = time.perf_counter()
    sd.write_zarr(sd.render_array(scene, size, size, chunks=chunk, field="rgb8"), path, client=client)
    seconds = time.perf_counter() - start
    stored = sum(f.stat().st_size for f in path.rglob("*") if f.is_file())
    return seconds, stored


def single_zarr(scene: Scene, size: int, chunk: int, folder: Path) -> float:
    """The same chunks rendered, converted and written into a Zarr array by this one process."""
    path = folder / "single.zarr"
    start = time.perf_counter()
    z = zarr.create_array(store=str(path), shape=(size, size, 3), chunks=(chunk, chunk, 3), dtype=np.uint8)
    for r0 in range(0, size, chunk):
        for c0 in range(0, size, chunk):
            r1, c1 = min(r0 + chunk, size), min(c0 + chunk, size)
            z[r0:r1, c0:c1] = to_rgb8(render(scene, size, size, window=(r0, r1, c0, c1)).radiance)
    seconds = time.perf_counter() - start
    shutil.rmtree(path)
    return seconds


def must_hold(client: Client, scene: Scene, size: int, workers: int, folder: Path) -> dict:
    """Mean and uint8 Zarr of the frame, each on fresh workers: time, peaks, deaths; one chunk checked."""
    out: dict = {"chunk": MUST_HOLD_CHUNK, "tasks": (-(-size // MUST_HOLD_CHUNK)) ** 2}
    before = fresh_workers(client, scene, workers)
    seconds, _, mean = cluster_mean(client, scene, size, MUST_HOLD_CHUNK)
    after = set(client.scheduler_info()["workers"])
    out["mean"] = {"seconds": seconds, "value": mean.tolist(), "worker_peak_mib": sorted(client.run(peak_rss_mib)
                                                                                          .values()),
                   "workers_died": len(before - after)}
    time.sleep(PAUSE_S)
    before = fresh_workers(client, scene, workers)
    seconds, stored = cluster_zarr(client, scene, size, MUST_HOLD_CHUNK, folder)
    after = set(client.scheduler_info()["workers"])
    out["zarr"] = {"seconds": seconds, "stored_bytes": stored, "raw_bytes": size * size * 3,
                   "worker_peak_mib": sorted(client.run(peak_rss_mib).values()), "workers_died": len(before - after)}
    # one chunk (the middle one) of the stored image against the local render of its window
    middle = (size // MUST_HOLD_CHUNK // 2) * MUST_HOLD_CHUNK
    window = (middle, min(middle + MUST_HOLD_CHUNK, size), middle, min(middle + MUST_HOLD_CHUNK, size))
    stored_chunk = zarr.open_array(str(folder / "frame.zarr"), mode="r")[window[0]:window[1], window[2]:window[3]]
    local = render(scene, size, size, window=window)
    out["chunk_equals_local_window"] = bool(np.array_equal(stored_chunk, to_rgb8(local.radiance)))
    radiance_chunk = sd.render_array(scene, size, size, chunks=MUST_HOLD_CHUNK).blocks[
        middle // MUST_HOLD_CHUNK, middle // MUST_HOLD_CHUNK]
    out["radiance_chunk_equals_local_window"] = bool(np.array_equal(client.compute(radiance_chunk).result(),
                                                                    local.radiance))
    shutil.rmtree(folder / "frame.zarr")
    out["held"] = (out["mean"]["workers_died"] == 0 and out["zarr"]["workers_died"] == 0
                   and out["chunk_equals_local_window"] and out["radiance_chunk_equals_local_window"])
    return out


def scaling(client: Client, scene: Scene, size: int, chunks: list[int], repeats: int, workers: int,
            reference: np.ndarray, idle_rate: float) -> list[dict]:
    """Cluster against single process for every chunk size, interleaved round by round; medians.

    Every run's mean is compared with `reference` (the must-hold run's)."""
    rows = {c: {"chunk": c, "tasks": (-(-size // c)) ** 2, "cluster_s": [], "single_s": [], "peaks": [],
                "cluster_cpu": [], "single_cpu": []} for c in chunks}
    means: dict[int, list] = {c: [] for c in chunks}
    for _ in range(repeats):
        for c in chunks:
            fresh_workers(client, scene, workers)
            seconds, cpu, mean = cluster_mean(client, scene, size, c)
            rows[c]["cluster_s"].append(seconds)
            rows[c]["cluster_cpu"].append(cpu)
            rows[c]["peaks"].append(max(client.run(peak_rss_mib).values()))
            means[c].append(mean)
            time.sleep(PAUSE_S)
            seconds, cpu, single = single_mean(scene, size, c)
            rows[c]["single_s"].append(seconds)
            rows[c]["single_cpu"].append(cpu)
            means[c].append(single)
            time.sleep(PAUSE_S)
    out = []
    for c, row in rows.items():
        cluster, single = statistics.median(row["cluster_s"]), statistics.median(row["single_s"])
        cluster_cpu, single_cpu = statistics.median(row["cluster_cpu"]), statistics.median(row["single_cpu"])
        busy_cpu = statistics.median(c - idle_rate * w for c, w in zip(row["cluster_cpu"], row["cluster_s"]))
        spread = max(float(np.max(np.abs(m - reference) / np.abs(reference))) for m in means[c])
        out.append({"chunk": c, "tasks": row["tasks"], "cluster_s": cluster, "single_s": single,
                    "cluster_runs": row["cluster_s"], "single_runs": row["single_s"],
                    "ratio": cluster / single,
                    "overhead_ms_per_task": (cluster - single) * workers / row["tasks"] * 1e3,
                    "cluster_cpu_s": cluster_cpu, "single_cpu_s": single_cpu,
                    "cluster_cpu_runs": row["cluster_cpu"], "single_cpu_runs": row["single_cpu"],
                    "cpu_overhead_ms_per_task": (cluster_cpu - single_cpu) / row["tasks"] * 1e3,
                    "cluster_cpu_less_idle_s": busy_cpu,
                    "task_cpu_overhead_ms": (busy_cpu - single_cpu) / row["tasks"] * 1e3,
                    "mpix_s": size * size / cluster / 1e6, "worker_peak_mib": max(row["peaks"]),
                    "mean_rel_spread": spread})
    return out


def machine() -> dict:
    versions = {"python": platform.python_version(), "numpy": np.__version__, "dask": dask.__version__,
                "distributed": distributed.__version__, "zarr": zarr.__version__, "symcompile": symcompile.__version__}
    return {"cpu": cpu_identity().split(" | ")[0], "cores": available_cores(), "platform": platform.platform(),
            **versions}


def markdown(result: dict) -> str:
    m, h, args = result["machine"], result["must_hold"], result["args"]
    busy = (f"load average {result['load_before'][0]:.2f} before, {result['load_after'][0]:.2f} after (1 min) on "
            f"{m['cores']} cores")
    lines = [
        f"# A {args['size']}² frame on Dask: {args['workers']} worker processes × 1 thread, "
        f"{args['memory_limit']} each",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, numpy {m['numpy']}, "
        f"dask {m['dask']}, distributed {m['distributed']}, zarr {m['zarr']}, symcompile {m['symcompile']}. "
        f"Scene: chapter4 defaults, spp 1. {busy}"
        + (" — a busy shared machine: these numbers are noisy, not final." if result["busy"] else "."),
        "",
        f"## Must hold: {args['size']}² in chunks of {h['chunk']} ({h['tasks']} tasks) — "
        + ("held" if h["held"] else "NOT HELD"),
        "",
        "| phase | wall s | Mpix/s | peak RSS per worker (MiB) | workers died | result |",
        "|---|---|---|---|---|---|",
        f"| mean (float64 radiance, never stored) | {h['mean']['seconds']:.1f} | "
        f"{args['size'] ** 2 / h['mean']['seconds'] / 1e6:.1f} | "
        f"{', '.join(f'{p:.0f}' for p in h['mean']['worker_peak_mib'])} | {h['mean']['workers_died']} | "
        f"mean RGB {', '.join(f'{v:.6f}' for v in h['mean']['value'])} |",
        f"| uint8 RGB Zarr store | {h['zarr']['seconds']:.1f} | {args['size'] ** 2 / h['zarr']['seconds'] / 1e6:.1f} | "
        f"{', '.join(f'{p:.0f}' for p in h['zarr']['worker_peak_mib'])} | {h['zarr']['workers_died']} | "
        f"{h['zarr']['stored_bytes'] / 2**20:.0f} MiB on disk ({h['zarr']['raw_bytes'] / 2**20:.0f} MiB raw) |",
        "",
        f"The middle chunk equals the local render of its window: uint8 "
        f"{'yes' if h['chunk_equals_local_window'] else 'NO'}, float64 radiance "
        f"{'yes' if h['radiance_chunk_equals_local_window'] else 'NO'} (bit for bit).",
        "",
        f"## Chunk-size scaling: the mean of the {args['size']}² frame, cluster against one process",
        "",
        f"Medians of {args['repeats']} interleaved rounds. *One process*: the same chunks one after another in this "
        f"process (`render(window=…)` on all {m['cores']} cores, no Dask), each summed as its task sums it. "
        "Wall times as median (min–max). *Overhead per task*: by wall time, (cluster − one process) × workers / "
        "tasks; by CPU time, (CPU s of the workers and of this process, which runs the scheduler and the client, − "
        "CPU s of the one process) / tasks — the one to read on a busy machine, where other processes' load "
        f"swamps the wall times. The idle cluster burns {result['idle_cpu_rate']:.3f} CPU s per s (heartbeats, "
        "memory monitors; measured over "
        f"{IDLE_S:.0f} s): *beyond idle* subtracts that over each run's wall time, leaving what the tasks "
        "themselves cost beyond the kernel.",
        "",
        "| chunk | tasks | cluster wall s | one process wall s | cluster / one process | overhead per task, "
        "wall (ms) | cluster CPU s | one process CPU s | overhead per task, CPU (ms) | per task, CPU beyond idle "
        "(ms) | peak RSS per worker (MiB) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def spread(runs: list[float]) -> str:
        return f"{statistics.median(runs):.1f} ({min(runs):.1f}–{max(runs):.1f})"

    for row in result["scaling"]:
        lines.append(f"| {row['chunk']} | {row['tasks']} | {spread(row['cluster_runs'])} | "
                     f"{spread(row['single_runs'])} | {row['ratio']:.2f}x | {row['overhead_ms_per_task']:.1f} | "
                     f"{row['cluster_cpu_s']:.1f} | {row['single_cpu_s']:.1f} | "
                     f"{row['cpu_overhead_ms_per_task']:.1f} | {row['task_cpu_overhead_ms']:.1f} | "
                     f"{row['worker_peak_mib']:.0f} |")
    spread = max(row["mean_rel_spread"] for row in result["scaling"])
    lines += ["", f"Every run's mean (cluster and one process, every chunk size) agrees with the must-hold run's to "
              f"{spread:.1e} relative (summation order differs).",
              "", f"Command: `{result['command']}`; total {result['seconds']:.0f} s."]
    return "\n".join(lines) + "\n"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=int, default=16384)
    p.add_argument("--chunks", type=int, nargs="+", default=[512, 1024, 2048, 4096])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--memory-limit", default="2GB")
    p.add_argument("--smoke", action="store_true", help="a small run (2048², chunks 256 512, 1 round), not written")
    args = p.parse_args()
    if args.smoke:
        args.size, args.chunks, args.repeats = 2048, [256, 512], 1
    scene = Scene()
    started, load_before = time.perf_counter(), os.getloadavg()
    render(scene, 64, 64)  # the kernel is built (or loaded) before the workers start: they find it in the cache
    with tempfile.TemporaryDirectory(prefix="symc-dask-bench-") as tmp, \
            LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                         memory_limit=args.memory_limit, dashboard_address=None,
                         silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        held = must_hold(client, scene, args.size, args.workers, Path(tmp))
        print(json.dumps(held, indent=1), flush=True)
        fresh_workers(client, scene, args.workers)
        idle_rate = idle_cpu_rate(client)
        rows = scaling(client, scene, args.size, args.chunks, args.repeats, args.workers,
                       np.array(held["mean"]["value"]), idle_rate)
    load_after = os.getloadavg()
    result = {"args": vars(args), "machine": machine(), "must_hold": held, "scaling": rows,
              "idle_cpu_rate": idle_rate,
              "load_before": load_before, "load_after": load_after,
              "busy": max(load_before[0], load_after[0]) > 0.5 * available_cores(),
              "seconds": time.perf_counter() - started, "command": "python " + " ".join(sys.argv)}
    text = markdown(result)
    print(text)
    if not args.smoke:
        RESULTS.mkdir(exist_ok=True)
        write_atomic(RESULTS / "dask_frames.json", (json.dumps(result, indent=1) + "\n").encode())
        write_atomic(RESULTS / "dask_frames.md", text.encode())
    return 0 if held["held"] else 1


if __name__ == "__main__":
    sys.exit(main())
