"""The derived limit: what the compiled kernel executes per pixel, and the fastest this machine could do it.

    python benchmarks/limit.py [--size 1024] [--model blinn] [--selftest strict] [--depth 1]
                               [--assembly regularized] [--asm]

1. The operation mix.  Every pixel-stage assignment of the optimised IR is
   costed as the vector printer emits it (sqrt, div, sin, the shininess's
   binary-powering loop, add/sub, mul, compares, selects, mask logic, max), and
   weighted by how often it runs: the kernel skips a run of assignments under
   one guard for a block of `lanes` pixels when the guard is false on every
   lane, and a sine or symbolic power inside a select when no lane selects it.
   Those frequencies are measured on the real image: the IR is evaluated with
   numpy over every pixel (the padded last block included, as the C computes
   it) and each guard is reduced per block.
2. The machine.  Micro-benchmarks built with the kernel's own compiler, flags
   and vector helpers (`vd`, `vsqrt`, `vsin`): the clock (a chain of dependent
   integer adds, one cycle each), and the reciprocal throughput of the vector
   mul, add, both mixed, sqrt, div, both mixed (whether they share a unit), and
   the vector sine (benchmarks/machine.py).
3. The bound.  Cycles per pixel = the busier of the divider (sqrt and div, one
   unit if the mixed run says they share it) and the FP pipes (mul, add/sub,
   negation at their measured rates, plus the sines at their measured cost),
   over `lanes` pixels per vector; Mpix/s = cores × clock / that.  Given
   beside it: the sum of the two (nothing overlaps), and the bound with the
   compares, selects and mask logic also on the FP pipes (they are real
   instructions of this branch-free code: ~200 per pixel here), and the bound
   with each kind on the pipes it was measured to use (`machine.py`'s `pipes`:
   on Zen 1 the compares, blends and vmaxpd take the multiplier's pipes).

`--asm` also counts the packed instructions in the kernel's assembly beside
the IR's static counts (a cross-check of the costing, not used in the bound).
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import itertools
import json
import re
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np
import sympy as sp

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.machine import Machine, measure_machine, peers_machine  # noqa: E402
from symcompile.emit.printer import live_cases  # noqa: E402
from symcompile.scene import Scene  # noqa: E402
from symcompile.variant import Variant  # noqa: E402

ROWS_PER_CHUNK = 16


# --- the one adapter to the compiler's IR (the lead may rename these) -------------------------------
@dataclasses.dataclass(frozen=True)
class Step:
    lhs: sp.Symbol
    rhs: sp.Basic
    is_bool: bool
    stage: str  # "image", "row" or "pixel"
    guard: sp.Symbol | None  # skipped for a block where it is false on every lane


@dataclasses.dataclass(frozen=True)
class KernelIR:
    steps: list[Step]
    inputs: dict[str, sp.Symbol]  # i, j, W, H
    flags: set[sp.Symbol]
    lanes: int  # pixels per vector (SYMC_W)
    expensive: object  # value -> bool: a select of it is skipped where no lane selects it


SIMD_WIDTH = 4  # the kernels' default vector width on a CPU without AVX-512 (emit/vector.py: SYMC_W)


@functools.cache
def kernel_ir(variant: Variant) -> KernelIR:
    from symcompile.derive.chambers import derive_kernel
    from symcompile.emit import vector
    from symcompile.emit.scene_kernel import optimise

    k = optimise(derive_kernel(variant))
    stages = ("image", "row", "pixel")  # the IR's loop levels 0, 1, 2 (call, row, element)
    steps = [Step(a.lhs, a.rhs, a.is_bool, stages[a.level], a.guard) for a in k.assignments]
    inputs = {"i": k.loop["col"], "j": k.loop["row"], "W": k.loop["n_cols"], "H": k.loop["n_rows"]}
    return KernelIR(steps, inputs, set(k.flags), SIMD_WIDTH, vector._expensive)


# --- costing an expression as the vector printer emits it ---------------------------------------------
class OpCount:
    """Vector operations of one expression; ops inside a skippable select are kept apart, by condition."""

    def __init__(self, vector: set[sp.Symbol], expensive, exponents: dict[sp.Symbol, float]):
        self.vector, self.expensive, self.exponents = vector, expensive, exponents

    def is_vector(self, e: sp.Basic) -> bool:
        return bool(e.free_symbols & self.vector)

    def count(self, e: sp.Basic) -> tuple[Counter, list[tuple[sp.Basic, Counter]]]:
        base: Counter = Counter()
        gated: list[tuple[sp.Basic, Counter]] = []
        self._walk(e, base, gated, in_add=False)
        return base, gated

    def _chain(self, args: list[sp.Basic], op: str, c: Counter) -> None:
        """a ∘ b ∘ c … left to right: a partial result is a vector from the first vector operand on."""
        first = next((k for k, a in enumerate(args) if self.is_vector(a)), None)
        if first is not None:
            c[op] += len(args) - max(first, 1)

    def _walk(self, e: sp.Basic, c: Counter, gated: list, in_add: bool) -> None:
        if not self.is_vector(e) or e.is_Atom:
            return  # scalars are loop invariants, hoisted by the compiler
        if isinstance(e, sp.Add):
            terms = list(e.as_ordered_terms())
            for t in terms:
                self._walk(t, c, gated, in_add=True)
            self._chain(terms, "add", c)  # a negative term is a subtraction, not a negation
        elif isinstance(e, sp.Mul):
            coeff, rest = e.as_coeff_Mul()
            if coeff < 0 and not in_add and self.is_vector(rest):
                c["neg"] += 1
            factors = [f for f in (sp.Mul.make_args(-e if coeff < 0 else e)) if f is not sp.S.One]
            num = [f for f in factors if not (f.is_Pow and f.exp.is_Rational and f.exp.is_negative)]
            den = [sp.Pow(f.base, -f.exp) for f in factors if f not in num]
            for f in num + den:
                self._walk(f, c, gated, in_add=False)
            self._chain(num, "mul", c)
            self._chain(den, "mul", c)
            if den:
                c["div"] += 1
        elif isinstance(e, sp.Pow):
            self._pow(e, c, gated)
        elif isinstance(e, sp.Piecewise):
            cases = live_cases(e)  # as printed: a case on the literal Not of the one before ends the chain
            for k, (value, cond) in enumerate(cases[:-1]):
                self._walk(cond, c, gated, in_add=False)
                onto_zero = k == len(cases) - 2 and cases[-1][0] == 0  # vkeep: one AND
                c["logic" if onto_zero or (value.is_Number and value.is_zero) else "select"] += 1
                if self.expensive(value):
                    c["vany"] += 1
                    inner: Counter = Counter()
                    self._walk(value, inner, gated, in_add=False)
                    gated.append((cond, inner))
                else:
                    self._walk(value, c, gated, in_add=False)
            self._walk(cases[-1][0], c, gated, in_add=False)
        elif isinstance(e, (sp.And, sp.Or)):
            for a in e.args:
                self._walk(a, c, gated, in_add=False)
            c["logic"] += len(e.args) - 1
        elif isinstance(e, sp.Not):
            self._walk(e.args[0], c, gated, in_add=False)
            c["logic"] += 1
        elif isinstance(e, sp.core.relational.Relational):
            self._walk(e.lhs, c, gated, in_add=False)
            self._walk(e.rhs, c, gated, in_add=False)
            c["cmp"] += 1
        elif isinstance(e, (sp.Max, sp.Min)):
            for a in e.args:
                self._walk(a, c, gated, in_add=False)
            # the printer folds from the last argument: a number (SymPy sorts them first) is one vmaxpd
            # (vmaxn); else vmax(a, b): NaN tests a != a, b != b and their |, a + b, a > b, two selects
            for a in e.args[:-1]:
                if a.is_number and a.is_extended_real:
                    c["max"] += 1
                else:
                    vectors = 1 + self.is_vector(a)
                    c.update({"cmp": 1 + vectors, "logic": vectors - 1, "add": 1, "select": 2})
        elif isinstance(e, sp.sin):
            self._walk(e.args[0], c, gated, in_add=False)
            c["sin"] += 1
        elif type(e).__name__ == "SinSign":  # vsinsign (emit/vector.py): k, r = p − kπ in four parts, sign, parity
            self._walk(e.args[0], c, gated, in_add=False)
            c.update({"mul": 5, "add": 6, "cmp": 4, "select": 3, "logic": 3, "neg": 1})
        else:
            raise ValueError(f"no cost for {type(e).__name__}: {e}")

    def _pow(self, e: sp.Pow, c: Counter, gated: list) -> None:
        base, exp = e.args
        self._walk(base, c, gated, in_add=False)
        if exp == sp.Rational(1, 2):
            c["sqrt"] += 1
        elif exp == sp.Rational(-1, 2):
            c.update({"sqrt": 1, "div": 1})
        elif exp.is_Integer:
            c["mul"] += abs(int(exp)) - 1
            c["div"] += int(exp) < 0
        elif not exp.is_number:  # vpow: binary powering for a whole exponent in [1, 1024], else pow() per lane
            y = float(exp.subs(self.exponents))
            if 1 <= y <= 1024 and y == int(y):
                n = int(y)
                c.update({"pow_loop": 1, "pow_iterations": n.bit_length(),
                          "mul": n.bit_length() + bin(n).count("1")})
            else:
                c["pow_libm_vector"] += 1
        else:
            raise ValueError(f"no vector form for the power {e}")


# --- the IR evaluated with numpy: every guard's frequency per block -------------------------------------
def _evaluate(e: sp.Basic, env: dict):
    if e.is_Symbol:
        return env[e]
    if e is sp.true or e is sp.false:
        return bool(e)
    if e.is_Number or e is sp.pi:
        return float(e)
    ev = [_evaluate(a, env) for a in e.args] if not isinstance(e, sp.Piecewise) else None
    if isinstance(e, sp.Add):
        return functools.reduce(np.add, ev)
    if isinstance(e, sp.Mul):
        return functools.reduce(np.multiply, ev)
    if isinstance(e, sp.Pow):
        return np.power(*ev)
    if isinstance(e, sp.Piecewise):
        result = _evaluate(e.args[-1][0], env)
        for value, cond in reversed(e.args[:-1]):
            result = np.where(_evaluate(cond, env), _evaluate(value, env), result)
        return result
    if isinstance(e, sp.And):
        return functools.reduce(np.logical_and, ev)
    if isinstance(e, sp.Or):
        return functools.reduce(np.logical_or, ev)
    if isinstance(e, sp.Not):
        return np.logical_not(ev[0])
    if isinstance(e, sp.core.relational.Relational):
        ops = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal,
               "==": np.equal, "!=": np.not_equal}
        return ops[e.rel_op](*ev)
    if isinstance(e, sp.Max):
        return functools.reduce(np.maximum, ev)
    if isinstance(e, sp.Min):
        return functools.reduce(np.minimum, ev)
    if isinstance(e, sp.sin):
        return np.sin(ev[0])
    if type(e).__name__ == "SinSign":  # only guard frequencies are read off this evaluation
        return np.sign(np.sin(ev[0]))
    raise ValueError(f"cannot evaluate {type(e).__name__}: {e}")


@dataclasses.dataclass
class OpMix:
    """Per pixel (= vector operations per block of `lanes` pixels, averaged over the image's blocks)."""

    variant: str
    size: int
    lanes: int
    per_pixel: dict[str, float]  # weighted by the measured block frequencies
    per_pixel_lanewise: dict[str, float]  # as if every pixel were its own block (what 1 lane would do)
    static: dict[str, int]  # every assignment once: all guards taken
    pow_exponent: float | None
    guard_block_frequency: dict[str, float]


def _runs(pixel: list[Step]) -> list[list[Step]]:
    """The runs of consecutive assignments under one guard, as the emitter groups them into one `if`."""
    return [list(g) for _, g in itertools.groupby(pixel, key=lambda s: s.guard)]


def derive_mix(variant: Variant | None = None, size: int = 1024, scene: Scene | None = None,
               lanes: int | None = None) -> OpMix:
    """The operation mix of `variant` (default: the default one) rendering `scene` at size².

    `scene` defaults to the default scene with the variant's model, self-test and depth; `lanes` to
    the emitter's default SIMD width (pass the build's, `Machine.lanes`, where it differs).
    """
    variant = variant or Variant()
    ir = kernel_ir(variant)
    scene = scene or Scene(model=variant.model, selftest=variant.selftest, depth=variant.depth)
    values = scene.kernel_values()
    lanes, width = lanes or ir.lanes, size
    padded = -(-width // lanes) * lanes
    i_sym, j_sym, w_sym, h_sym = (ir.inputs[k] for k in ("i", "j", "W", "H"))
    env: dict = {sp.Symbol(n): (bool(v) if sp.Symbol(n) in ir.flags else float(v)) for n, v in values.items()}
    env.update({w_sym: float(width), h_sym: float(size)})
    with np.errstate(all="ignore"):
        for s in ir.steps:
            if s.stage == "image":
                env[s.lhs] = _evaluate(s.rhs, env)
    pixel = [s for s in ir.steps if s.stage == "pixel"]
    exponents = {k: v for k, v in env.items() if isinstance(v, float)}
    vector = {i_sym} | {s.lhs for s in pixel}
    counter = OpCount(vector, ir.expensive, exponents)
    costs = {s.lhs: counter.count(s.rhs) for s in pixel}
    runs = _runs(pixel)
    # conditions whose block frequency is needed: every guard, and guard ∧ gate for skippable selects
    blocks_total, lanes_total = 0, 0
    hits: Counter = Counter()  # blocks in which a condition holds on some lane
    lane_hits: Counter = Counter()  # pixels (real ones) where it holds
    keys: list[tuple] = [(s.guard, None) for s in pixel] + [(s.guard, g) for s in pixel for g, _ in costs[s.lhs][1]]
    keys = list(dict.fromkeys(keys))
    for row0 in range(0, size, ROWS_PER_CHUNK):
        rows = np.arange(row0, min(row0 + ROWS_PER_CHUNK, size), dtype=float)
        local = dict(env)
        local[i_sym] = np.broadcast_to(np.arange(padded, dtype=float), (len(rows), padded))
        local[j_sym] = rows[:, None]
        with np.errstate(all="ignore"):
            for s in ir.steps:
                if s.stage == "row":
                    local[s.lhs] = _evaluate(s.rhs, local)
            for s in pixel:
                local[s.lhs] = np.broadcast_to(_evaluate(s.rhs, local), (len(rows), padded))
            for guard, gate in keys:
                held = np.ones((len(rows), padded), bool) if guard is None else np.asarray(local[guard], bool)
                blocks = held.reshape(len(rows), -1, lanes).any(-1)
                pixels = held[:, :width]
                if gate is not None:
                    g = np.broadcast_to(np.asarray(_evaluate(gate, local), bool), held.shape)
                    blocks = blocks & g.reshape(len(rows), -1, lanes).any(-1)
                    pixels = pixels & g[:, :width]
                hits[guard, gate] += int(blocks.sum())
                lane_hits[guard, gate] += int(pixels.sum())
        blocks_total += len(rows) * padded // lanes
        lanes_total += len(rows) * width
    # vector ops per `lanes` real pixels (a padded last block costs as much as a whole one)
    scale = lanes / lanes_total
    freq = {k: hits[k] * scale for k in keys}
    lane_freq = {k: lane_hits[k] / lanes_total for k in keys}
    weighted, lanewise, static = Counter(), Counter(), Counter()
    for s in pixel:
        base, gated = costs[s.lhs]
        for name, n in base.items():
            weighted[name] += n * freq[s.guard, None]
            lanewise[name] += n * lane_freq[s.guard, None] * (name != "vany")  # one lane tests nothing
            static[name] += n
        for gate, inner in gated:
            for name, n in inner.items():
                weighted[name] += n * freq[s.guard, gate]
                lanewise[name] += n * lane_freq[s.guard, gate]
                static[name] += n
    for run in runs:  # one `if (vany(guard))` per guarded run, every block
        if run[0].guard is not None:
            weighted["vany"] += blocks_total * scale
            static["vany"] += 1
    return OpMix(variant.name, size, lanes, dict(weighted), dict(lanewise), dict(static),
                 _pow_exponent(pixel, exponents),
                 {str(g): hits[g, None] / blocks_total for g in dict.fromkeys(s.guard for s in pixel)
                  if g is not None})


def _pow_exponent(pixel: list[Step], exponents: dict) -> float | None:
    for s in pixel:
        for p in s.rhs.atoms(sp.Pow):
            if not p.exp.is_number:
                return float(p.exp.subs(exponents))
    return None


def flops(ops: dict[str, float]) -> float:
    """Floating-point arithmetic: add/sub, mul (the power loop's included), div, sqrt, negation."""
    return sum(ops.get(k, 0.0) for k in ("add", "mul", "div", "sqrt", "neg"))


@dataclasses.dataclass
class Bound:
    """Cycles per pixel on one core; `cycles_per_pixel` is the resource bound, the max of the two units."""

    divider: float  # sqrt and div
    fp_pipes: float  # the flops (add/sub, mul, negation) at the pipes' rates, plus the sines
    sine: float  # the sines' share of fp_pipes
    cycles_per_pixel: float  # the derived limit
    serial: float  # divider + fp_pipes: nothing overlaps
    mpix_s: float  # cores × clock / cycles_per_pixel
    cores: int
    with_masks: float  # the bound with the compares, selects and mask logic on the FP pipes too
    pipes: float | None = None  # the bound with every AVX kind on the pipes it was measured to use


def pipe_bound(ops: dict[str, float], m: Machine) -> float | None:
    """Cycles per vector block on the FP pipes, each kind where it was measured to run (None: not measured).

    The multiplier's pipes take the muls and every kind measured to share them (on Zen 1 the compares,
    blends and vmaxpd: 8 muls and 8 of one of them take 18 cycles, against 8 alone); the adder's the adds
    and the kinds sharing only theirs; and all of it together is bounded by the kind that runs on every FP
    pipe (the AND, twice the mul's rate).  Negation is a vxorpd: logic.
    """
    if not m.rates:
        return None
    g = lambda k: ops.get(k, 0.0)  # noqa: E731
    kinds = {"mul": g("mul"), "add": g("add"), "cmp": g("cmp"), "select": g("select"),
             "logic": g("logic") + g("neg"), "max": g("max")}
    on_mul = ("mul", *m.with_mul)
    on_add = ("add", *(k for k in m.with_add if k not in on_mul))
    mul_pipes = sum(kinds[k] / m.rates[k] for k in on_mul)
    add_pipes = sum(kinds[k] / m.rates[k] for k in on_add)
    return max(mul_pipes, add_pipes, sum(kinds.values()) / m.rates["logic"])


def bound(ops: dict[str, float], m: Machine, cores: int) -> Bound:
    """Cycles per pixel from vector ops per pixel (= per block) and the machine's reciprocal throughputs.

    The divider takes the sqrts and divs; the FP pipes the muls at the mul rate, the adds at the add
    rate, both together at the mixed rate, and the sines at their measured cost on top.  `with_masks`
    also puts the compares, selects and mask logic on the FP pipes, at the mixed rate.
    """
    g = lambda k: ops.get(k, 0.0)  # noqa: E731
    if m.sqrt_div_shared:
        divider = g("sqrt") * m.sqrt + g("div") * m.div
    else:
        divider = max(g("sqrt") * m.sqrt, g("div") * m.div)
    adds = g("add") + g("neg")
    sine = g("sin") * m.sin
    arith = max(g("mul") / m.mul_per_cycle, adds / m.add_per_cycle, (g("mul") + adds) / m.mixed_per_cycle)
    every = max(arith, (g("mul") + adds + g("cmp") + g("select") + g("logic") + g("max")) / m.mixed_per_cycle)
    fp, fp_all = (arith + sine) / m.lanes, (every + sine) / m.lanes
    divider, sine = divider / m.lanes, sine / m.lanes
    cycles = max(divider, fp)
    pipes = pipe_bound(ops, m)
    return Bound(divider, fp, sine, cycles, divider + fp, cores * m.clock_ghz * 1e3 / cycles, cores,
                 max(divider, fp_all), None if pipes is None else max(divider, (pipes + g("sin") * m.sin) / m.lanes))


# --- cross-check: packed instructions in the kernel's assembly --------------------------------------------
def assembly_counts(variant: Variant) -> dict[str, int]:
    from symcompile.jit import build as jb
    from symcompile.jit.scene_kernels import kernel_source

    source = kernel_source(variant)
    with tempfile.TemporaryDirectory() as tmp:
        c, s = Path(tmp) / "k.c", Path(tmp) / "k.s"
        c.write_text(source)
        fl = [f for f in jb.flags() if f not in ("-shared", "-fPIC") and not f.startswith("-l")]
        subprocess.run([*jb.compiler(), *fl, "-S", str(c), "-o", str(s)], check=True)
        asm = s.read_text()
    body = asm.split("symc_run:")[1].split(".size\tsymc_run,")[0]  # the kernel's entry point
    ops = Counter(re.findall(r"^\s+(v[a-z0-9]+)\s", body, re.M))
    pick = lambda *names: sum(v for k, v in ops.items() if k in names)  # noqa: E731
    return {"vsqrtpd": pick("vsqrtpd"), "vdivpd": pick("vdivpd"), "vmulpd": pick("vmulpd"),
            "vaddpd+vsubpd": pick("vaddpd", "vsubpd"), "vcmp*pd": sum(v for k, v in ops.items() if k.startswith("vcmp")
                                                                    and k.endswith("pd")),
            "sin calls": len(re.findall(r"call\s+_ZGV\w*sin", body))}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--model", default="blinn")
    parser.add_argument("--selftest", default="strict")
    parser.add_argument("--depth", type=int, default=1)
    parser.add_argument("--assembly", default="regularized")
    parser.add_argument("--asm", action="store_true", help="count the kernel's packed instructions too")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.size < 1:
        parser.error("--size must be positive")
    variant = Variant(args.model, args.selftest, args.depth, args.assembly)
    from symcompile.runtime import available_cores

    m = measure_machine()
    mix = derive_mix(variant, args.size, lanes=m.lanes)
    b = bound(mix.per_pixel, m, available_cores())
    if args.json:
        print(json.dumps({"mix": dataclasses.asdict(mix), "machine": dataclasses.asdict(m),
                          "bound": dataclasses.asdict(b)}, indent=2))
        return 0
    names = ["sqrt", "div", "sin", "pow_loop", "pow_iterations", "mul", "add", "neg", "cmp", "select", "logic", "max",
             "vany", "pow_libm_vector"]
    print(f"{mix.variant} at {mix.size}², default scene, {mix.lanes} pixels per block")
    print(f"{'op':<16}{'per pixel':>10}{'lane-wise':>11}{'static':>8}")
    for k in names:
        if k in mix.static:
            print(f"{k:<16}{mix.per_pixel.get(k, 0):>10.2f}{mix.per_pixel_lanewise.get(k, 0):>11.2f}"
                  f"{mix.static[k]:>8d}")
    print(f"{'flops':<16}{flops(mix.per_pixel):>10.1f}{flops(mix.per_pixel_lanewise):>11.1f}"
          f"{flops(mix.static):>8.0f}")
    if mix.pow_exponent is not None:
        n = mix.pow_exponent
        whole = n == int(n) and 1 <= n <= 1024
        print(f"power exponent {n:g}: " + (f"{int(n).bit_length()} loop iterations, "
                                           f"{int(n).bit_length() + bin(int(n)).count('1')} multiplies"
                                           if whole else "pow() per lane"))
    print("guard block frequencies: " + ", ".join(f"{k} {v:.3f}" for k, v in mix.guard_block_frequency.items()))
    print("machine: " + m.describe())
    for label, mm in (("measured here", m), ("with PEERS.md's throughputs", peers_machine(m))):
        bb = bound(mix.per_pixel, mm, b.cores)
        print(f"bound, {label}: divider {bb.divider:.1f}, FP pipes {bb.fp_pipes:.1f} (sines {bb.sine:.1f}) → "
              f"{bb.cycles_per_pixel:.1f} cycles/pixel (no overlap: {bb.serial:.1f}) = {bb.mpix_s:.0f} Mpix/s "
              f"on {bb.cores} cores at {mm.clock_ghz:.2f} GHz; with compares/selects/logic "
              f"{bb.with_masks:.1f} cycles/pixel"
              + ("" if bb.pipes is None else f"; each kind on its measured pipes {bb.pipes:.1f} cycles/pixel"))
    if args.asm:
        print("kernel assembly (static, packed):", assembly_counts(variant))
    return 0


if __name__ == "__main__":
    sys.exit(main())
