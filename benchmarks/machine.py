"""The machine's clock and vector throughputs, measured with the kernel's own compiler, flags and helpers.

Micro-benchmarks in C, built as the kernel is (`vd`, `vsqrt`, `vsin` are the
kernel's vector helpers): the clock from a chain of dependent integer adds
(one cycle each), and the reciprocal throughput of the vector mul, add, both
mixed, sqrt, div, both mixed (one shared unit or two), and the vector sine; and, in assembly, the
AVX compare, blend, AND and max alone and beside the mul or the add: which share whose pipes.
Each is timed on the thread's CPU clock, the best of many short runs, so that
other processes on a busy machine inflate them less.
"""

from __future__ import annotations

import ctypes
import dataclasses
import functools
import platform
import statistics
import subprocess
import tempfile
from pathlib import Path

import numpy as np

# PEERS.md's figures for this machine (turn of 2026-12-13), for comparison with what is measured now
PEERS_MACHINE = {"clock_ghz": 3.6, "sqrt": 8.4, "div": 4.7, "mul_per_cycle": 2.0, "add_per_cycle": 2.0}

MICRO_C = r"""
#include <time.h>
static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}
int lanes(void) { return SYMC_W; }
double dep_adds(int64_t n)  /* 100 dependent integer adds per iteration: one cycle each */
{
    uint64_t x = 1, y = 3; double t = now();
    for (int64_t i = 0; i < n; ++i) {
#define A1 "addq %1, %0\n\t"
#define A10 A1 A1 A1 A1 A1 A1 A1 A1 A1 A1
        __asm__ volatile(A10 A10 A10 A10 A10 A10 A10 A10 A10 A10 : "+r"(x) : "r"(y));
    }
    t = now() - t;
    return x == 7 ? 0 : t;
}
#define CHAINS(name, OP_A, OP_B) \
double name(int64_t n) \
{ \
    vd a0 = VB(1.0), a1 = VB(1.1), a2 = VB(1.2), a3 = VB(1.3), b0 = VB(1.4), b1 = VB(1.5), b2 = VB(1.6), \
       b3 = VB(1.7); \
    const vd c = VB(1.0000001); (void)c; \
    double t = now(); \
    for (int64_t i = 0; i < n; ++i) { \
        a0 = OP_A(a0); a1 = OP_A(a1); a2 = OP_A(a2); a3 = OP_A(a3); \
        b0 = OP_B(b0); b1 = OP_B(b1); b2 = OP_B(b2); b3 = OP_B(b3); \
    } \
    t = now() - t; \
    vd s = a0 + a1 + a2 + a3 + b0 + b1 + b2 + b3; \
    return s[0] == 12345.678 ? 0 : t; \
}
#define MUL(v) ((v) * c)
#define ADD(v) ((v) + c)
#define SQRT(v) vsqrt(v)
#define DIV(v) (c / (v))
CHAINS(mul8, MUL, MUL) CHAINS(add8, ADD, ADD) CHAINS(muladd8, MUL, ADD)
CHAINS(sqrt8, SQRT, SQRT) CHAINS(div8, DIV, DIV) CHAINS(sqrtdiv8, SQRT, DIV)
/* Which AVX operations share pipes: 8 independent instructions of a kind (A), then 8 of another (B),
   none reading what another writes, per iteration; kind 6 is "none".  Alone, a kind's time is its
   throughput; a pair that takes the sum of its kinds' times shares their pipes, one that takes the
   longer of the two does not.  Assembly: a C compare or select of constants would be folded. */
#if defined(__AVX__)
#define SYMC_OP8(ins) ins "ymm12, %%ymm13, %%ymm0\n\t" ins "ymm12, %%ymm13, %%ymm1\n\t" \
    ins "ymm12, %%ymm13, %%ymm2\n\t" ins "ymm12, %%ymm13, %%ymm3\n\t" ins "ymm12, %%ymm13, %%ymm4\n\t" \
    ins "ymm12, %%ymm13, %%ymm5\n\t" ins "ymm12, %%ymm13, %%ymm6\n\t" ins "ymm12, %%ymm13, %%ymm7\n\t"
#define SYMC_MUL SYMC_OP8("vmulpd %%")
#define SYMC_ADD SYMC_OP8("vaddpd %%")
#define SYMC_CMP SYMC_OP8("vcmplepd %%")
#define SYMC_SEL SYMC_OP8("vblendvpd %%ymm14, %%")
#define SYMC_AND SYMC_OP8("vandpd %%")
#define SYMC_MAX SYMC_OP8("vmaxpd %%")
#define SYMC_CLOBBER "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7"
#define SYMC_LOOP(body) for (int64_t i = 0; i < n; ++i) __asm__ volatile(body ::: SYMC_CLOBBER)
#define SYMC_KINDS(first) \
    switch (b) { case 0: SYMC_LOOP(first SYMC_MUL); break; case 1: SYMC_LOOP(first SYMC_ADD); break; \
                 case 2: SYMC_LOOP(first SYMC_CMP); break; case 3: SYMC_LOOP(first SYMC_SEL); break; \
                 case 4: SYMC_LOOP(first SYMC_AND); break; case 5: SYMC_LOOP(first SYMC_MAX); break; \
                 default: SYMC_LOOP(first); }
double pipes(int a, int b, int64_t n)
{
    double t = now();  /* then zero operands (a call leaves the vector registers undefined) */
    __asm__ volatile("vxorpd %%ymm12, %%ymm12, %%ymm12\n\tvxorpd %%ymm13, %%ymm13, %%ymm13\n\t"
                     "vxorpd %%ymm14, %%ymm14, %%ymm14" ::: "xmm12", "xmm13", "xmm14");
    switch (a) {
    case 0: SYMC_KINDS(SYMC_MUL) break;
    case 1: SYMC_KINDS(SYMC_ADD) break;
    case 2: SYMC_KINDS(SYMC_CMP) break;
    case 3: SYMC_KINDS(SYMC_SEL) break;
    case 4: SYMC_KINDS(SYMC_AND) break;
    default: SYMC_KINDS(SYMC_MAX) break;
    }
    return now() - t;
}
#else
double pipes(int a, int b, int64_t n) { (void)a; (void)b; (void)n; return -1.0; }
#endif
double sines(const double *x, int64_t m, int64_t reps)  /* vsin over independent inputs */
{
    vd acc = VB(0.0); double t = now();
    for (int64_t r = 0; r < reps; ++r)
        for (int64_t k = 0; k + SYMC_W <= m; k += SYMC_W) {
            vd v;
            __builtin_memcpy(&v, x + k, sizeof v);
            acc += vsin(v);
        }
    t = now() - t;
    return acc[0] == 12345.678 ? 0 : t;
}
"""


@dataclasses.dataclass
class Machine:
    clock_ghz: float
    lanes: int
    sqrt: float  # cycles per vector op (reciprocal throughput)
    div: float
    sqrt_div_shared: bool
    mul_per_cycle: float  # vector ops per cycle
    add_per_cycle: float
    mixed_per_cycle: float  # mul and add together
    sin: float  # cycles per vector sine
    # AVX instructions per cycle of each kind alone (`pipes`: mul, add, cmp, select, logic, max), and the
    # kinds measured to share the multiplier's pipes and the adder's; empty where not measured
    rates: dict[str, float] = dataclasses.field(default_factory=dict)
    with_mul: tuple[str, ...] = ()
    with_add: tuple[str, ...] = ()

    def describe(self) -> str:
        units = "one shared unit" if self.sqrt_div_shared else "separate units"
        text = (f"clock {self.clock_ghz:.2f} GHz (dependent adds, thread CPU time); per {self.lanes}-lane vector: "
                f"sqrt {self.sqrt:.1f}, div {self.div:.1f} cycles ({units}), "
                f"mul {self.mul_per_cycle:.2f}/cycle, add {self.add_per_cycle:.2f}/cycle, mixed "
                f"{self.mixed_per_cycle:.2f}/cycle, sine {self.sin:.1f} cycles")
        if self.rates:
            text += ("; AVX instructions per cycle: " + ", ".join(f"{k} {v:.2f}" for k, v in self.rates.items())
                     + f"; sharing the multiplier's pipes: {', '.join(self.with_mul) or 'none'}; the adder's: "
                     f"{', '.join(self.with_add) or 'none'}")
        return text


@functools.cache
def measure_machine(repeats: int = 30) -> Machine:
    """The micro-benchmarks, built with the kernel's compiler, flags and vector helpers."""
    from symcompile.emit.printer import HELPERS, helpers_for
    from symcompile.emit.vector import VECTOR_BASE, VECTOR_HELPERS
    from symcompile.jit.build import compiler, flags

    if platform.machine() not in ("x86_64", "AMD64"):
        raise RuntimeError("the clock micro-benchmark is x86-64 assembly: no bound on this machine")
    registry = {**HELPERS, **VECTOR_HELPERS}
    used = "".join(registry[h] for h in helpers_for(MICRO_C, registry))
    source = "#include <math.h>\n#include <stdint.h>\n#include <stdlib.h>\n" + VECTOR_BASE + used + MICRO_C
    with tempfile.TemporaryDirectory(prefix="symc-limit-") as tmp:
        c_file, lib = Path(tmp) / "micro.c", Path(tmp) / "micro.so"
        c_file.write_text(source)
        cflags = [f for f in flags() if not f.startswith("-l")]
        libs = [f for f in flags() if f.startswith("-l")]
        subprocess.run([*compiler(), *cflags, str(c_file), "-o", str(lib), *libs], check=True,
                       capture_output=True, text=True)
        so = ctypes.CDLL(str(lib))
    for name in ("dep_adds", "mul8", "add8", "muladd8", "sqrt8", "div8", "sqrtdiv8"):
        getattr(so, name).restype, getattr(so, name).argtypes = ctypes.c_double, [ctypes.c_int64]
    so.sines.restype, so.sines.argtypes = ctypes.c_double, [ctypes.c_void_p, ctypes.c_int64, ctypes.c_int64]

    n = 50_000  # a few ms a run: short runs, many of them

    def cycles(fn, *args, per_run: float) -> float:
        """Cycles per op: each run beside a run of the clock chain, the median of their ratios (robust to
        a busy machine's slow patches, which inflate both runs of a pair alike)."""
        ratios = []
        for _ in range(repeats):
            clock_s = so.dep_adds(n)
            ratios.append(fn(*args) / clock_s)
        return statistics.median(ratios) * 100 * n / per_run

    hz = 100 * n / min(so.dep_adds(n) for _ in range(3 * repeats))  # the best run: the least disturbed
    per_op = {}  # cycles per vector op, 8 independent chains per run
    for name, iters in (("mul8", n), ("add8", n), ("muladd8", n), ("sqrt8", n // 10), ("div8", n // 10),
                        ("sqrtdiv8", n // 10)):
        per_op[name] = cycles(getattr(so, name), iters, per_run=8 * iters)
    rates, with_mul, with_add = _pipes(so, cycles, n)
    x = np.random.default_rng(0).uniform(-40.0, 40.0, 4096)  # π·(a floor coordinate)
    lanes = so.lanes()
    reps = 4
    sin_cycles = cycles(so.sines, x.ctypes.data, x.size, reps, per_run=reps * (x.size // lanes))
    # 4 sqrt and 4 div chains: one shared unit takes (sqrt + div)/2 per op, two units max(sqrt, div)/2
    s, d, both = per_op["sqrt8"], per_op["div8"], per_op["sqrtdiv8"]
    shared = abs(both - (s + d) / 2) < abs(both - max(s, d) / 2)
    return Machine(hz / 1e9, lanes, per_op["sqrt8"], per_op["div8"], shared, 1 / per_op["mul8"],
                   1 / per_op["add8"], 1 / per_op["muladd8"], sin_cycles, rates, with_mul, with_add)


PIPE_KINDS = ("mul", "add", "cmp", "select", "logic", "max")  # `pipes`' kinds 0-5 (vmulpd … vmaxpd); 6: none


def _pipes(so, cycles, n: int) -> tuple[dict[str, float], tuple[str, ...], tuple[str, ...]]:
    """Each kind's rate alone, and which kinds share the multiplier's or the adder's pipes (`pipes` in C)."""
    so.pipes.restype, so.pipes.argtypes = ctypes.c_double, [ctypes.c_int, ctypes.c_int, ctypes.c_int64]
    if so.pipes(0, 6, 1) < 0:
        return {}, (), ()  # no AVX
    iters = n // 2
    per_iter = lambda a, b: cycles(so.pipes, a, b, iters, per_run=iters)  # noqa: E731  cycles per 8 (+ 8)
    alone = {k: per_iter(i, 6) for i, k in enumerate(PIPE_KINDS)}
    rates = {k: 8 / t for k, t in alone.items()}

    def shares(first: str) -> tuple[str, ...]:
        out = []
        for k in PIPE_KINDS[2:]:
            both = per_iter(PIPE_KINDS.index(first), PIPE_KINDS.index(k))
            if abs(both - (alone[first] + alone[k])) < abs(both - max(alone[first], alone[k])):
                out.append(k)
        return tuple(out)

    return rates, shares("mul"), shares("add")


def peers_machine(measured: Machine) -> Machine:
    """PEERS.md's figures (2 ymm mul/add/FMA per cycle, read as 2 in all, mixed too); the sine as measured here."""
    p = PEERS_MACHINE
    return Machine(p["clock_ghz"], 4, p["sqrt"], p["div"], True, p["mul_per_cycle"], p["add_per_cycle"],
                   p["mul_per_cycle"], measured.sin * 4 / measured.lanes)
