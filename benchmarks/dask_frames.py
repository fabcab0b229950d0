"""A 16384² frame on a 2-worker LocalCluster (2 GB each) against the local render, in one run; where a task's time goes.

    python benchmarks/dask_frames.py [--size 16384] [--chunks 512 1024 2048 4096] [--repeats 3]
                                     [--workers 2] [--memory-limit 2GB] [--smoke]

1. Where a chunk's time goes: one 2048² chunk of the frame in this process on
   one thread, each step of the old and the new task timed apart (medians of
   interleaved rounds): the kernel, numpy's rgb8 conversion and float64 sum,
   the C pass over bands, zarr's write with and without its fill-value scan.
2. Must hold (issue 27; issue 10's memory and deaths too), in rounds that
   interleave, on a pause after each: on the cluster the frame's rgb8 Zarr
   store (`write_zarr(render_array(..., field="rgb8"))`), its `frame_mean` (no
   float64 radiance) and, as before, dask's mean of `render_array(...)`'s
   float64 chunks, each bracketed by the local `render(out=)` of a 2048² frame
   on all cores (and once a round on one thread).  Each cluster phase's Mpix/s
   is divided by the mean of the local Mpix/s just before and after it; the
   medians of those ratios must reach 0.6 (rgb8 to Zarr) and 0.8 (frame_mean).
   Worker deaths (the set of worker addresses is the same before and after)
   and peak RSS (VmHWM, reset before each phase) are kept.
   The store's middle chunk is checked against the local render's rgb8 bit for
   bit, and frame_mean against the float64 mean to 1e-12.
3. Overhead per task: the same chunks rendered one after another in this one
   process (`render(window=…)` on all cores, no Dask), each summed in C as a
   `frame_mean` task sums its bands.  Dask's overhead per task, two ways: by
   wall time, (cluster wall − single-process wall) × workers / tasks; and by CPU
   time, (the workers' CPU seconds + this process's, which runs the scheduler
   and the client, − the single process's CPU seconds) / tasks.  On a busy
   machine the first drowns in other processes' load; the second counts only
   what these processes do — including what the workers, nannies and scheduler
   burn while idle (heartbeats, memory monitors), measured apart over `IDLE_S`
   seconds and subtracted at that rate over each run's wall time, so that the
   per-task figure is what a task costs beyond its kernel.  For every chunk
   size, rows interleaved round by round; medians of `--repeats` rounds.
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
from symcompile.dask import frames  # noqa: E402
from symcompile.images import to_rgb8  # noqa: E402
from symcompile.jit.build import cpu_identity  # noqa: E402
from symcompile.runtime import available_cores, pixels  # noqa: E402
from symcompile.scene import write_atomic  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
PAUSE_S = 0.5  # after every call: the workers' and this process's threads settle, the page cache drains
MUST_HOLD_CHUNK = 2048
LOCAL_SIZE = 2048  # the local reference: render(out=) of a LOCAL_SIZE² frame, as issue 27 measures it
LOCAL_CALLS = 5  # per round: the median of this many calls
IDLE_S = 10.0  # the idle cluster's CPU rate is measured over this long
PROFILE_ROUNDS = 5
NEED = {"rgb8_zarr": 0.6, "frame_mean": 0.8}  # issue 27: cluster Mpix/s ÷ local render(out=) Mpix/s
MEAN_RTOL = 1e-12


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


def warm(scene: Scene) -> None:
    """On a worker: load the scene's kernel, the C pass, and zarr with its codec (a fresh process's first
    write imports zarr and numcodecs and starts zarr's threads, 0.26 s of CPU: once per process, which
    the first round's store paid and no later one did).  Nothing is returned: a module does not pickle."""
    from zarr.storage import MemoryStore  # by name here: the zarr.storage module object does not pickle

    render(scene, 16, 16, threads=1, window=(0, 1, 0, 1))
    pixels.module()
    z = zarr.create_array(store=MemoryStore(), shape=(64, 64, 3), chunks=(32, 32, 3), dtype=np.uint8,
                          config={"write_empty_chunks": True})
    z[:] = np.ones((64, 64, 3), np.uint8)


def fresh_workers(client: Client, scene: Scene, n: int) -> set[str]:
    """Load the kernel and the C pass on each worker, then start their peak RSS over: (their addresses)."""
    client.wait_for_workers(n)
    workers = set(client.scheduler_info()["workers"])
    for address in workers:  # every worker loads the kernel (and the C pass) before timing starts
        client.submit(warm, scene, workers=[address], pure=False).result()
    client.run(reset_peak_rss)
    return workers


# --- 1. where a chunk's time goes ---------------------------------------------------------------------
def profile(scene: Scene, size: int, chunk: int, rounds: int, folder: Path) -> dict:
    """One chunk (the middle one) on one thread in this process: each step of the old and new tasks, ms."""
    middle = (size // chunk // 2) * chunk
    window = (middle, min(middle + chunk, size), middle, min(middle + chunk, size))
    rows, cols = window[1] - window[0], window[3] - window[2]
    reused = render(scene, size, size, threads=1, window=window)
    radiance = reused.radiance
    rgb = pixels.rgb8(radiance)
    block_info = {None: {"array-location": [(window[0], window[1]), (window[2], window[3]), (0, 3)],
                         "chunk-location": (middle // chunk, middle // chunk, 0)}}
    stores = {}
    for name, empty in (("scan", False), ("no_scan", True)):
        stores[name] = zarr.create_array(store=str(folder / f"profile-{name}.zarr"), shape=(size, size, 3),
                                         chunks=(chunk, chunk, 3), dtype=np.uint8,
                                         config={"write_empty_chunks": empty})
    where = (slice(window[0], window[1]), slice(window[2], window[3]))

    def bands_only() -> None:
        for _ in frames.render_bands(scene, size, size, window, 1, "regularized", 1):
            pass

    steps = {
        "kernel, whole chunk (render(window=, out=), 1 thread)":
            lambda: render(scene, size, size, threads=1, window=window, out=reused),
        "kernel in bands (render_bands, 1 thread)": bands_only,
        "old: images.to_rgb8 of the chunk (numpy)": lambda: to_rgb8(radiance),
        "new: rgb8 in C of the chunk (from memory)": lambda: pixels.rgb8(radiance),
        "old: zarr write of the rgb8 chunk (write_empty_chunks=False: fill-value scan)":
            lambda: stores["scan"].__setitem__(where, rgb),
        "new: zarr write of the rgb8 chunk (write_empty_chunks=True)":
            lambda: stores["no_scan"].__setitem__(where, rgb),
        "old: numpy float64 sum of the chunk over (rows, cols)": lambda: radiance.sum(axis=(0, 1)),
        "new: channel sums in C of the chunk (from memory)": lambda: pixels.channel_sums(radiance),
        "old rgb8 task: render(window=) + to_rgb8":
            lambda: to_rgb8(render(scene, size, size, threads=1, window=window).radiance),
        "new rgb8 task: render_chunk(field='rgb8'), banded":
            lambda: frames.render_chunk(scene, size, size, 1, "regularized", "rgb8", 1, block_info=block_info),
        "old mean task: render(window=) + float64 sum":
            lambda: render(scene, size, size, threads=1, window=window).radiance.sum(axis=(0, 1)),
        "new mean task: chunk_sums, banded":
            lambda: frames.chunk_sums(scene, size, size, 1, "regularized", 1, chunk, chunk, block_info=block_info),
    }
    times: dict[str, list[float]] = {name: [] for name in steps}
    for _ in range(rounds):
        for name, step in steps.items():
            start = time.perf_counter()
            step()
            times[name].append(time.perf_counter() - start)
            time.sleep(0.05)
    for store in stores.values():
        shutil.rmtree(store.store.root)
    return {"window": window, "pixels": rows * cols, "rounds": rounds,
            "ms": {name: statistics.median(t) * 1e3 for name, t in times.items()},
            "ms_runs": {name: [v * 1e3 for v in t] for name, t in times.items()}}


# --- 2. must hold: the cluster against the local render, in one run ------------------------------------
def local_mpix(scene: Scene, threads: int) -> tuple[float, float]:
    """render(out=) of a LOCAL_SIZE² frame on `threads` threads: (Mpix/s, the median of LOCAL_CALLS calls;
    Mpix per CPU second, over them all)."""
    out = render(scene, LOCAL_SIZE, LOCAL_SIZE, threads=threads)
    seconds, cpu = [], cpu_seconds()
    for _ in range(LOCAL_CALLS):
        start = time.perf_counter()
        render(scene, LOCAL_SIZE, LOCAL_SIZE, threads=threads, out=out)
        seconds.append(time.perf_counter() - start)
    cpu = cpu_seconds() - cpu
    return LOCAL_SIZE ** 2 / statistics.median(seconds) / 1e6, LOCAL_CALLS * LOCAL_SIZE ** 2 / cpu / 1e6


def cluster_phase(client: Client, scene: Scene, workers: int, run) -> dict:
    """One phase on fresh workers: wall s, CPU s, peak RSS per worker, deaths, and what `run` returned."""
    before = fresh_workers(client, scene, workers)
    cpu, start = cluster_cpu(client), time.perf_counter()
    value = run()
    seconds = time.perf_counter() - start
    cpu = cluster_cpu(client) - cpu
    after = set(client.scheduler_info()["workers"])
    return {"seconds": seconds, "cpu_s": cpu, "peaks": sorted(client.run(peak_rss_mib).values()),
            "died": len(before - after), "value": value}


def must_hold(client: Client, scene: Scene, size: int, workers: int, rounds: int, folder: Path) -> dict:
    """Rounds of: local render(out=) (all cores, one thread), rgb8 → Zarr, frame_mean, float64 mean."""
    chunk, path = MUST_HOLD_CHUNK, folder / "frame.zarr"

    def zarr_store():
        sd.write_zarr(sd.render_array(scene, size, size, chunks=chunk, field="rgb8"), path, client=client)
        return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())

    phases = {
        "rgb8_zarr": zarr_store,
        "frame_mean": lambda: client.compute(sd.frame_mean(scene, size, size, chunks=chunk)).result().tolist(),
        "float64_mean": lambda: client.compute(sd.render_array(scene, size, size, chunks=chunk)
                                               .mean(axis=(0, 1))).result().tolist(),
    }
    runs: list[dict] = []
    for _ in range(rounds):
        row: dict = {"load": os.getloadavg()[0]}
        row["local_1_thread"], row["local_1_thread_mpix_per_cpu_s"] = local_mpix(scene, 1)
        time.sleep(PAUSE_S)
        row["local"], row["local_mpix_per_cpu_s"] = local_mpix(scene, available_cores())
        row["local_first"], row["local_first_mpix_per_cpu_s"] = row["local"], row["local_mpix_per_cpu_s"]
        time.sleep(PAUSE_S)
        for name, run in phases.items():
            row[name] = cluster_phase(client, scene, workers, run)
            time.sleep(PAUSE_S)
            # the local reference just before this phase and just after it: their mean is the phase's
            after, after_per_cpu = local_mpix(scene, available_cores())
            time.sleep(PAUSE_S)
            local, local_per_cpu = (row["local"] + after) / 2, (row["local_mpix_per_cpu_s"] + after_per_cpu) / 2
            row[name]["local_mpix_s"], row[name]["local_mpix_per_cpu_s"] = local, local_per_cpu
            row[name]["mpix_s"] = size * size / row[name]["seconds"] / 1e6
            row[name]["ratio"] = row[name]["mpix_s"] / local
            row[name]["mpix_per_cpu_s"] = size * size / row[name]["cpu_s"] / 1e6
            row[name]["cpu_ratio"] = row[name]["mpix_per_cpu_s"] / local_per_cpu
            row["local"], row["local_mpix_per_cpu_s"] = after, after_per_cpu  # the next phase's "before"
        runs.append(row)
    out: dict = {"chunk": chunk, "tasks": (-(-size // chunk)) ** 2, "rounds": runs}
    # the last round's store: its middle chunk against the local render of that window
    middle = (size // chunk // 2) * chunk
    window = (middle, min(middle + chunk, size), middle, min(middle + chunk, size))
    local = render(scene, size, size, window=window)
    stored = zarr.open_array(str(path), mode="r")[window[0]:window[1], window[2]:window[3]]
    out["chunk_equals_local_window"] = bool(np.array_equal(stored, to_rgb8(local.radiance)))
    radiance_chunk = sd.render_array(scene, size, size, chunks=chunk).blocks[middle // chunk, middle // chunk]
    out["radiance_chunk_equals_local_window"] = bool(np.array_equal(client.compute(radiance_chunk).result(),
                                                                    local.radiance))
    shutil.rmtree(path)
    means = np.array([r["frame_mean"]["value"] for r in runs])
    floats = np.array([r["float64_mean"]["value"] for r in runs])
    out["mean_rel_diff"] = float(np.max(np.abs(means - floats) / np.abs(floats)))
    summary = {name: statistics.median(r[name]["ratio"] for r in runs) for name in phases}
    out["ratios"] = summary
    out["died"] = sum(r[name]["died"] for r in runs for name in phases)
    out["held"] = bool(all(summary[name] >= need for name, need in NEED.items()) and out["died"] == 0
                       and out["chunk_equals_local_window"] and out["radiance_chunk_equals_local_window"]
                       and out["mean_rel_diff"] <= MEAN_RTOL)
    return out


# --- 3. overhead per task, chunk size against chunk size ---------------------------------------------
def single_mean(scene: Scene, size: int, chunk: int) -> tuple[float, float, np.ndarray]:
    """The same chunks in this process, one after another on all cores, each summed in C."""
    cpu, start = cpu_seconds(), time.perf_counter()
    total = np.zeros(3)
    for r0 in range(0, size, chunk):
        for c0 in range(0, size, chunk):
            window = (r0, min(r0 + chunk, size), c0, min(c0 + chunk, size))
            total += pixels.channel_sums(render(scene, size, size, window=window).radiance)
    return time.perf_counter() - start, cpu_seconds() - cpu, total / (size * size)


def cluster_mean(client: Client, scene: Scene, size: int, chunk: int) -> tuple[float, float, np.ndarray]:
    """(wall s, CPU s of the workers and this process, frame_mean)."""
    mean = sd.frame_mean(scene, size, size, chunks=chunk)
    cpu, start = cluster_cpu(client), time.perf_counter()
    value = client.compute(mean).result()
    return time.perf_counter() - start, cluster_cpu(client) - cpu, value


def scaling(client: Client, scene: Scene, size: int, chunks: list[int], repeats: int, workers: int,
            reference: np.ndarray, idle_rate: float) -> list[dict]:
    """Cluster against single process for every chunk size, interleaved round by round; medians.

    Every run's mean is compared with `reference` (the must-hold run's frame_mean)."""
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


def _spread(runs: list[float], digits: int = 1) -> str:
    return f"{statistics.median(runs):.{digits}f} ({min(runs):.{digits}f}–{max(runs):.{digits}f})"


PHASES = {"rgb8_zarr": "uint8 RGB Zarr store (`write_zarr(render_array(field=\"rgb8\"))`)",
          "frame_mean": "mean, no float64 radiance (`frame_mean`)",
          "float64_mean": "mean of float64 chunks (`render_array().mean(axis=(0, 1))`)"}


def markdown(result: dict) -> str:
    m, h, args, prof = result["machine"], result["must_hold"], result["args"], result["profile"]
    loads = ", ".join(f"{r['load']:.2f}" for r in h["rounds"])
    busy = (f"Load average (1 min) {result['load_before'][0]:.2f} before, {loads} at the rounds' starts, "
            f"{result['load_after'][0]:.2f} after, on {m['cores']} cores")
    runs = h["rounds"]
    lines = [
        f"# A {args['size']}² frame on Dask against the local render: {args['workers']} worker processes × 1 "
        f"thread, {args['memory_limit']} each",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, numpy {m['numpy']}, "
        f"dask {m['dask']}, distributed {m['distributed']}, zarr {m['zarr']}, symcompile {m['symcompile']}. "
        f"Scene: chapter4 defaults, spp 1. {busy}"
        + (" — a busy shared machine: wall times are noisy; the ratios are taken within each round."
           if result["busy"] else "."),
        "",
        f"## Must hold (issue 27): {args['size']}² in chunks of {h['chunk']} ({h['tasks']} tasks) — "
        + ("held" if h["held"] else "NOT HELD"),
        "",
        f"{len(runs)} rounds; in each, every cluster phase on fresh workers is bracketed by the local reference "
        f"(`render(out=)` of a {LOCAL_SIZE}² frame on all {m['cores']} cores, the median of {LOCAL_CALLS} calls), "
        "a pause after each. *Ratio*: the phase's Mpix/s ÷ the mean of the local Mpix/s just before and just "
        "after it; its median over the "
        f"rounds is what must reach {NEED['rgb8_zarr']} (rgb8 to Zarr) and {NEED['frame_mean']} (the mean "
        "without float64 radiance). Medians (min–max) over the rounds. *Mpix per CPU s* counts the CPU time "
        "of the workers and of this process (scheduler and client) — or of the local calls — instead of the "
        "wall time: on a busy machine, where other processes take cores from either side, it says what the "
        "work itself costs.",
        "",
        "| what | Mpix/s | ratio to local render(out=) | must reach | wall s | CPU s (workers + client) | "
        "Mpix per CPU s | its ratio to local | peak RSS per worker (MiB) | workers died |",
        "|---|---|---|---|---|---|---|---|---|---|",
        f"| local `render(out=)` {LOCAL_SIZE}², {m['cores']} threads | "
        f"{_spread([r[n]['local_mpix_s'] for r in runs for n in PHASES])} | 1 | | | | "
        f"{_spread([r[n]['local_mpix_per_cpu_s'] for r in runs for n in PHASES])} | 1 | | |",
        f"| local `render(out=)` {LOCAL_SIZE}², 1 thread | {_spread([r['local_1_thread'] for r in runs])} | "
        f"{_spread([r['local_1_thread'] / r['local_first'] for r in runs], 2)} | | | | "
        f"{_spread([r['local_1_thread_mpix_per_cpu_s'] for r in runs])} | "
        f"{_spread([r['local_1_thread_mpix_per_cpu_s'] / r['local_first_mpix_per_cpu_s'] for r in runs], 2)} "
        "| | |",
    ]
    for name, label in PHASES.items():
        rows = [r[name] for r in runs]
        need = NEED.get(name)
        lines.append(f"| cluster: {label} | {_spread([r['mpix_s'] for r in rows])} | "
                     f"**{_spread([r['ratio'] for r in rows], 2)}** | {need if need else '—'} | "
                     f"{_spread([r['seconds'] for r in rows])} | {_spread([r['cpu_s'] for r in rows])} | "
                     f"{_spread([r['mpix_per_cpu_s'] for r in rows])} | {_spread([r['cpu_ratio'] for r in rows], 2)} | "
                     f"{max(max(r['peaks']) for r in rows):.0f} | {sum(r['died'] for r in rows)} |")
    stored = runs[-1]["rgb8_zarr"]["value"]
    mean = runs[-1]["frame_mean"]["value"]
    lines += [
        "",
        f"The store's middle chunk equals the local render of its window: uint8 "
        f"{'yes' if h['chunk_equals_local_window'] else 'NO'}, float64 radiance "
        f"{'yes' if h['radiance_chunk_equals_local_window'] else 'NO'} (bit for bit); the store holds "
        f"{stored / 2**20:.0f} MiB on disk ({args['size'] ** 2 * 3 / 2**20:.0f} MiB raw). `frame_mean` = "
        f"{', '.join(f'{v:.6f}' for v in mean)} agrees with the float64 mean to {h['mean_rel_diff']:.1e} relative "
        f"(must be ≤ {MEAN_RTOL:g}; most of it is the float64 mean's own error: numpy sums a chunk's rows and "
        "columns one after another, not pairwise).",
        "",
        f"## Where a {MUST_HOLD_CHUNK}² chunk's time goes (one thread, this process)",
        "",
        f"The frame's middle chunk, each step timed apart; medians (min–max) of {prof['rounds']} interleaved "
        "rounds, ms. *Old* is the task before issue 27 (numpy's rgb8 conversion and float64 sum over a whole "
        "float64 chunk, zarr scanning each chunk for the fill value); *new* renders in bands of "
        f"{frames.BAND_PIXELS:,} pixels into a reused buffer and reduces each band in C while it is in cache.",
        "",
        "| step | ms | ÷ kernel |",
        "|---|---|---|",
    ]
    kernel = prof["ms"]["kernel, whole chunk (render(window=, out=), 1 thread)"]
    for name, runs_ms in prof["ms_runs"].items():
        lines.append(f"| {name} | {_spread(runs_ms)} | {statistics.median(runs_ms) / kernel:.2f} |")
    lines += [
        "",
        f"## Chunk-size scaling: `frame_mean` of the {args['size']}² frame, cluster against one process",
        "",
        f"Medians of {args['repeats']} interleaved rounds. *One process*: the same chunks one after another in this "
        f"process (`render(window=…)` on all {m['cores']} cores, no Dask), each summed in C. "
        "Wall times as median (min–max). *Overhead per task*: by wall time, (cluster − one process) × workers / "
        "tasks; by CPU time, (CPU s of the workers and of this process, which runs the scheduler and the client, − "
        "CPU s of the one process) / tasks — the one to read on a busy machine, where other processes' load "
        f"swamps the wall times. The idle cluster burns {result['idle_cpu_rate']:.3f} CPU s per s (heartbeats, "
        f"memory monitors; measured over {IDLE_S:.0f} s): *beyond idle* subtracts that over each run's wall "
        "time, leaving what the tasks themselves cost beyond the kernel.",
        "",
        "| chunk | tasks | cluster wall s | cluster Mpix/s | one process wall s | cluster / one process | overhead per "
        "task, wall (ms) | cluster CPU s | one process CPU s | overhead per task, CPU (ms) | per task, CPU beyond "
        "idle (ms) | peak RSS per worker (MiB) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in result["scaling"]:
        lines.append(f"| {row['chunk']} | {row['tasks']} | {_spread(row['cluster_runs'])} | {row['mpix_s']:.1f} | "
                     f"{_spread(row['single_runs'])} | {row['ratio']:.2f}x | {row['overhead_ms_per_task']:.1f} | "
                     f"{row['cluster_cpu_s']:.1f} | {row['single_cpu_s']:.1f} | "
                     f"{row['cpu_overhead_ms_per_task']:.1f} | {row['task_cpu_overhead_ms']:.1f} | "
                     f"{row['worker_peak_mib']:.0f} |")
    spread = max(row["mean_rel_spread"] for row in result["scaling"])
    lines += ["", f"Every run's mean (cluster and one process, every chunk size) agrees with the must-hold run's "
              f"`frame_mean` to {spread:.1e} relative (pairwise sums, in another order).",
              "", f"Command: `{result['command']}`; total {result['seconds']:.0f} s."]
    return "\n".join(lines) + "\n"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=int, default=16384)
    p.add_argument("--chunks", type=int, nargs="+", default=[512, 1024, 2048, 4096])
    p.add_argument("--repeats", type=int, default=3, help="rounds of the must-hold phases and of the scaling")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--memory-limit", default="2GB")
    p.add_argument("--smoke", action="store_true", help="a small run (4096², chunks 512 1024, 1 round), not written")
    args = p.parse_args()
    if args.smoke:
        args.size, args.chunks, args.repeats = 4096, [512, 1024], 1
    scene = Scene()
    started, load_before = time.perf_counter(), os.getloadavg()
    render(scene, 64, 64)  # the kernel is built (or loaded) before the workers start: they find it in the cache
    pixels.module()
    with tempfile.TemporaryDirectory(prefix="symc-dask-bench-") as tmp:
        prof = profile(scene, args.size, MUST_HOLD_CHUNK, 1 if args.smoke else PROFILE_ROUNDS, Path(tmp))
        print(json.dumps(prof["ms"], indent=1), flush=True)
        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                          memory_limit=args.memory_limit, dashboard_address=None,
                          silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            held = must_hold(client, scene, args.size, args.workers, args.repeats, Path(tmp))
            print(json.dumps({k: v for k, v in held.items() if k != "rounds"}, indent=1), flush=True)
            fresh_workers(client, scene, args.workers)
            idle_rate = idle_cpu_rate(client)
            reference = np.array(held["rounds"][-1]["frame_mean"]["value"])
            rows = scaling(client, scene, args.size, args.chunks, args.repeats, args.workers, reference, idle_rate)
    load_after = os.getloadavg()
    result = {"args": vars(args), "machine": machine(), "profile": prof, "must_hold": held, "scaling": rows,
              "idle_cpu_rate": idle_rate, "load_before": load_before, "load_after": load_after,
              "busy": max([load_before[0], load_after[0]] + [r["load"] for r in held["rounds"]])
              > 0.5 * available_cores(),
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
