"""The one optimisation pipeline: every kernel's passes, in one order, chosen by options.

    complex values as pairs of reals (when asked) → dead code → value numbering → joint cse
      → derivatives: forward mode → dead code → cse over the tangents
        (order 2: forward mode again over the tangents → dead code → cse over the second tangents)
      → products with reciprocals as divisions → first-use order (`optimise`)
    → the inputs' loop levels → hoisting → cheap invariants recomputed
      → guards dropped                                           (`specialise`)

The scene kernels, the three gradient kernels and `compile()` all run it; they
differ only in the options (`SCENE`, `gradient`, `function` below say which and
why), never in the order.  The first half does not depend on which inputs are
per-call numbers and which are arrays, so `compile()` runs it once per function
and the second half once per pattern of argument levels.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence

import sympy as sp

from symcompile.ir import Assignment, Kernel
from symcompile.passes.complex_parts import split_complex
from symcompile.passes.cse import common_subexpressions, eliminate_dead
from symcompile.passes.derivatives import forward, jacobian_outputs
from symcompile.passes.divisions import as_divisions
from symcompile.passes.first_use import order_by_first_use
from symcompile.passes.hoist import hoist_invariants, recompute_cheap_invariants
from symcompile.passes.numbering import number_values

Observer = Callable[[str, Kernel], None]  # called with each pass's name and the kernel it returned

# sympy.cse took 0.8 s for the 10-link pendulum's 1 226 assignments (−30 % ops), ~4 s for a 12 000-deep
# chain where it found nothing: beyond this many assignments a function keeps what its lowering merged
CSE_LIMIT = 10_000


@dataclasses.dataclass(frozen=True)
class Derivatives:
    """Forward-mode tangents d(output)/d(wrt[k]), stored as `<output><suffix>` with k fastest.

    `of`: the outputs differentiated (None: every one); `keep`: the value
    outputs stored beside the tangents (None: every one), in the kernel's order.
    """

    wrt: tuple[sp.Symbol, ...]
    of: tuple[str, ...] | None = None
    keep: tuple[str, ...] | None = None
    suffix: str = "_jac"
    order: int = 1  # 2: also d²(output)/d(wrt[i])d(wrt[j]) as `<output>_hess`, j fastest (forward over forward)


@dataclasses.dataclass(frozen=True)
class Options:
    """Which passes run; the order is fixed (`optimise`, `specialise`)."""

    complex_inputs: tuple[sp.Symbol, ...] | None = None  # None: no complex values; else split them into parts
    number_values: bool = True
    cse_limit: int | None = None  # no cse over more assignments than this
    derivatives: Derivatives | None = None
    first_use_order: bool = False
    recompute_cheap_invariants: bool = False
    guards: bool = True  # False: every value computed for every element


# The scene's kernels: the front end names some values twice (value numbering merges them); a guard's run
# of assignments must stay together (no first-use order); their invariants are few and worth hoisting.
SCENE = Options()
# The gradient render's probe kernel: the scene's passes, guards dropped (see `gradient`).
PROBE = Options(guards=False)


def gradient(wrt: Sequence[sp.Symbol], of: str, keep: Sequence[str], guards: bool = True) -> Options:
    """A gradient kernel: the scene's passes plus d(`of`)/d(wrt) as `<of>_grad` beside the outputs `keep`.

    The probe and velocity kernels drop their guards (`guards=False`): an atom's
    value at a probe must not depend on which probes share its vector block."""
    return Options(derivatives=Derivatives(tuple(wrt), (of,), tuple(keep), "_grad"), guards=guards)


def function(wrt: Sequence[sp.Symbol] = (), order: int = 1,
             complex_inputs: Sequence[sp.Symbol] | None = None) -> Options:
    """A `compile()`d function, with d(every output)/d(wrt) as `<output>_jac` when `wrt` is given (and
    with `order=2` the second derivatives as `<output>_hess`).

    Its lowering already names each distinct node once (nothing for value
    numbering to merge); cse is capped (`CSE_LIMIT`); a wide lowered sum is
    reordered by first use (GCC's time grows with the live set); a one-operation
    invariant used only per element is recomputed there (3000 hoisted `k*y`
    cost GCC ~90 s and saved nothing)."""
    return Options(complex_inputs=None if complex_inputs is None else tuple(complex_inputs),
                   number_values=False, cse_limit=CSE_LIMIT,
                   derivatives=Derivatives(tuple(wrt), order=order) if wrt else None,
                   first_use_order=True, recompute_cheap_invariants=True)


def _ignore(name: str, kernel: Kernel) -> None:
    pass


class Trace:
    """An observer that keeps the kernel after each pass (the first of a name) and when it was done:
    the lab counts the derivation's values after dead code without running dead code twice."""

    def __init__(self) -> None:
        self.after: dict[str, tuple[Kernel, float]] = {}

    def __call__(self, name: str, kernel: Kernel) -> None:
        self.after.setdefault(name, (kernel, time.perf_counter()))


def optimise(kernel: Kernel, options: Options, observe: Observer = _ignore) -> Kernel:
    """The passes that do not depend on the inputs' loop levels, in the pipeline's order."""

    def step(name: str, result: Kernel) -> Kernel:
        observe(name, result)
        return result

    if options.complex_inputs is not None:
        kernel = step("complex parts", split_complex(kernel, options.complex_inputs))
    kernel = step("dead code", eliminate_dead(kernel))
    if options.number_values:
        kernel = step("value numbering", number_values(kernel))
    kernel = step("cse", _cse(kernel, options.cse_limit))
    if options.derivatives is not None:
        # the values stay as computed without derivatives, bit for bit: cse over values and tangents
        # together would reorder sums (a gradient render would not be the plain render's values)
        values = frozenset(a.lhs for a in kernel.assignments)
        kernel = step("derivatives", _with_tangents(kernel, options.derivatives))
        kernel = step("dead code after derivatives", eliminate_dead(kernel))
        kernel = step("cse over the tangents", _cse(kernel, options.cse_limit, keep=values))
        if options.derivatives.order == 2:  # and the first tangents as computed without the second
            firsts = frozenset(a.lhs for a in kernel.assignments)
            kernel = step("second derivatives", _with_second_tangents(kernel, options.derivatives))
            kernel = step("dead code after second derivatives", eliminate_dead(kernel))
            kernel = step("cse over the second tangents", _cse(kernel, options.cse_limit, keep=firsts))
    kernel = step("divisions", as_divisions(kernel))
    if options.first_use_order:
        kernel = step("first-use order", order_by_first_use(kernel))
    return kernel


def specialise(kernel: Kernel, options: Options, inputs: Sequence[tuple[sp.Symbol, int]] | None = None,
               observe: Observer = _ignore) -> Kernel:
    """The passes for one set of input levels: `inputs` (symbol, level) read at level 0 as per-call
    numbers, at 1 and 2 from arrays (None: the kernel's own params and arrays)."""

    def step(name: str, result: Kernel) -> Kernel:
        observe(name, result)
        return result

    if inputs is not None:
        kernel = dataclasses.replace(kernel, params=[s for s, level in inputs if level == 0],
                                     arrays=[(s, level) for s, level in inputs if level > 0])
    kernel = step("hoisting", hoist_invariants(kernel))
    if options.recompute_cheap_invariants:
        kernel = step("cheap invariants recomputed", recompute_cheap_invariants(kernel))
    if not options.guards:
        kernel = step("guards dropped", _unguarded(kernel))
    return kernel


def run(kernel: Kernel, options: Options, observe: Observer = _ignore) -> Kernel:
    """The whole pipeline over a kernel whose inputs' levels are its own."""
    return specialise(optimise(kernel, options, observe), options, observe=observe)


def _cse(kernel: Kernel, limit: int | None, keep: frozenset[sp.Symbol] = frozenset()) -> Kernel:
    if limit is not None and len(kernel.assignments) > limit:
        return kernel
    return common_subexpressions(kernel, keep=keep)


def _with_tangents(kernel: Kernel, d: Derivatives) -> Kernel:
    """The tangents' assignments appended and their outputs after the kept values."""
    kernel, tangents = forward(kernel, list(d.wrt))
    jacobians = jacobian_outputs(kernel, tangents, d.suffix)
    values = [o for o in kernel.outputs if d.keep is None or o.name in d.keep]
    wanted = [j for o, j in zip(kernel.outputs, jacobians) if d.of is None or o.name in d.of]
    return dataclasses.replace(kernel, outputs=[*values, *wanted])


def _with_second_tangents(kernel: Kernel, d: Derivatives) -> Kernel:
    """Forward over forward: the tangents of the jacobians' values, as Hessians (k × k, j fastest).

    Only H[i][j] with i <= j is formed (d/dθj of the θi-tangent); H[j][i] is the same value, so the
    tangents of the lower triangle are dead code and never computed."""
    k = len(d.wrt)
    values = [o for o in kernel.outputs if not o.name.endswith(d.suffix)]
    jacobians = [o for o in kernel.outputs if o.name.endswith(d.suffix)]
    kernel, tangents = forward(dataclasses.replace(kernel, outputs=jacobians), list(d.wrt), prefix="dd")
    hessians, n = [], 0
    for jac in jacobians:
        entries = []
        for _ in range(len(jac.values) // k):
            rows = tangents[n:n + k]  # rows[i][j] = d/dθj (d value/dθi)
            n += k
            entries += [rows[min(i, j)][max(i, j)] for i in range(k) for j in range(k)]
        hessians.append(dataclasses.replace(jac, name=jac.name.removesuffix(d.suffix) + "_hess",
                                            values=tuple(entries)))
    return dataclasses.replace(kernel, outputs=[*values, *jacobians, *hessians])


def _unguarded(kernel: Kernel) -> Kernel:
    return dataclasses.replace(kernel, assignments=[_no_guard(a) for a in kernel.assignments])


def _no_guard(a: Assignment) -> Assignment:
    return dataclasses.replace(a, guard=None)
