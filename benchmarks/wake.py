"""How long a sleeping thread takes to run once another CPU wakes it: the floor of every hand-off to a helper.

    python benchmarks/wake.py [--pause-ms 50] [--rounds 41]

A helper thread pinned to one CPU waits on a futex; the waker, pinned to
another, sleeps `pause`, wakes it and busy-waits; the latency is from the wake
call to the helper's first instruction after its wait.  Plain C, nothing of
symcompile: what `runtime/pool.py` can never beat.  Under this machine's VM
an idle vCPU is woken through the host, and that cost moves with the host's
load (in one session: ~50 µs for half an hour, then ~300 µs), so
`benchmarks/peers.py` measures it before and after its run and reports both:
a small frame on two threads gains only if its helper arrives before the
caller has done the work alone.  It also times a tiny numpy operation back to
back and right after the same sleep (`cold_start`): the first work after a
pause runs on cold caches, a cost every row of a paused benchmark pays.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import tempfile
from pathlib import Path

WAKE_C = r"""
#define _GNU_SOURCE
#include <linux/futex.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

static _Atomic unsigned word;
static _Atomic double woke;
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static void pin(int cpu) { cpu_set_t s; CPU_ZERO(&s); CPU_SET(cpu, &s); sched_setaffinity(0, sizeof s, &s); }

static void *helper(void *arg)
{
    pin(*(int *)arg);
    for (unsigned seen = 0;;) {
        while (atomic_load(&word) == seen)
            syscall(SYS_futex, &word, FUTEX_WAIT_PRIVATE, seen, NULL, NULL, 0);
        atomic_store(&woke, now());
        seen = atomic_load(&word);
    }
    return NULL;
}

int main(int argc, char **argv)
{
    int waker = atoi(argv[1]), sleeper = atoi(argv[2]), rounds = atoi(argv[3]), pause_us = atoi(argv[4]);
    pin(waker);
    pthread_t thread;
    pthread_create(&thread, NULL, helper, &sleeper);
    usleep(10000);
    for (int k = 0; k < rounds; ++k) {
        usleep(pause_us);
        atomic_store(&woke, 0.0);
        const double t = now();
        atomic_fetch_add(&word, 1);
        syscall(SYS_futex, &word, FUTEX_WAKE_PRIVATE, 1, NULL, NULL, 0);
        while (atomic_load(&woke) == 0.0 && now() - t < 0.1) {}  /* the waker stays busy, as a caller would */
        printf("%.3f\n", (atomic_load(&woke) - t) * 1e6);
    }
    return 0;
}
"""


def wake_latency(pause_ms: float = 50.0, rounds: int = 41) -> dict[str, float] | None:
    """Microseconds from a futex wake to the woken thread running on another CPU: min, median, max.

    None where it cannot be measured (not Linux, one CPU, no C compiler).
    """
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    compiler = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if len(cpus) < 2 or compiler is None:
        return None
    with tempfile.TemporaryDirectory(prefix="symc-wake-") as tmp:
        source, exe = Path(tmp) / "wake.c", Path(tmp) / "wake"
        source.write_text(WAKE_C)
        subprocess.run([compiler, "-O2", "-pthread", str(source), "-o", str(exe)], check=True, capture_output=True)
        done = subprocess.run([str(exe), str(cpus[0]), str(cpus[1]), str(rounds), str(int(pause_ms * 1000))],
                              check=True, capture_output=True, text=True)
    samples = [float(line) for line in done.stdout.split()]
    return {"min_us": min(samples), "median_us": statistics.median(samples), "max_us": max(samples),
            "pause_ms": pause_ms, "rounds": rounds}


def cold_start(pause_ms: float = 50.0, rounds: int = 41) -> dict[str, float]:
    """Microseconds a tiny numpy operation takes back to back and as the first work after a sleep.

    The same cost every row of a benchmark with pauses pays per call, whatever it runs: after a
    sleep this VM's caches and TLBs are cold (on one measurement a 3.7 µs operation took 71 µs).
    """
    import time

    import numpy as np

    a = np.arange(64.0)

    def once() -> float:
        start = time.perf_counter()
        (a * 2.0).sum()
        return (time.perf_counter() - start) * 1e6

    warm = [once() for _ in range(rounds)]
    cold = []
    for _ in range(rounds):
        time.sleep(pause_ms * 1e-3)
        cold.append(once())
    return {"warm_us": statistics.median(warm), "after_pause_us": statistics.median(cold), "pause_ms": pause_ms,
            "rounds": rounds}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--pause-ms", type=float, default=50.0)
    parser.add_argument("--rounds", type=int, default=41)
    args = parser.parse_args()
    if args.pause_ms < 0 or args.rounds < 1:
        parser.error("--pause-ms must be ≥ 0 and --rounds ≥ 1")
    result = wake_latency(args.pause_ms, args.rounds)
    if result is None:
        print("wake.py: needs Linux, two CPUs and a C compiler")
        return 1
    print(f"wake-up of a thread on another CPU after a {args.pause_ms:g} ms sleep: min {result['min_us']:.1f}, "
          f"median {result['median_us']:.1f}, max {result['max_us']:.1f} µs ({args.rounds} rounds)")
    cold = cold_start(args.pause_ms, args.rounds)
    print(f"a tiny numpy operation (64 doubles doubled and summed): median {cold['warm_us']:.1f} µs back to back, "
          f"{cold['after_pause_us']:.1f} µs right after a {args.pause_ms:g} ms sleep")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
