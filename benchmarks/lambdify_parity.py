"""SymPy's own lambdify tests with `symcompile.compile` called beside every numpy/scipy lambdify call.

    python -m benchmarks.lambdify_parity [--markdown PATH] [--tests NAME ...]

Issue 24's bar is "a drop-in for lambdify": of the numeric numpy/scipy cases of
sympy/utilities/tests/test_lambdify.py, how many give what lambdify gives when
`compile(args, expr)` is called exactly as the tests call `lambdify`.  The test
module's `lambdify` name is replaced by a recorder, every `test_*` function runs
(its own skip()/raises machinery untouched), and everything is restored.

What counts (a *call* is one lambdify invocation evaluated at least once; a *case*
one evaluation of it):
- modules: None (lambdify's default: numpy and scipy when scipy is installed, as
  here), "numpy", "scipy", those modules, or lists/tuples of them.  A dict beside
  them counts only when its keys name undefined functions of the expression (user
  implementations, which compile() sees only as `f(x)`); a dict rebinding any other
  name changes what lambdify computes, so the call is not counted.  "math",
  "mpmath", "sympy", "cmath", "numexpr", "tensorflow", "jax", "cupy", [] and
  anything else are not counted, nor is a call with `printer=` (the printer, not
  the expression, says what lambdify computes).  dummify=, cse=, use_imps=,
  docstring_limit= are ignored: compile() gets exactly lambdify's `args` and `expr`.
  With cse= the reference is the same lambdify call without it (the test still
  gets the cse'd function's values): cse is an optimisation compile() always does,
  yet with sympy's cse_release_variables lambdify returns a tuple for a list.
- a case counts when lambdify's call returned (one that raised is the test's
  business) and its arguments and result are numbers: Python/numpy bools, ints,
  floats, complex, numeric ndarrays, scipy sparse matrices, in lists/tuples/dicts.
  Symbolic calls (`f(z)`) and object arrays are not numeric.
- a test that fails is rerun with the real lambdify: failing there too, it is not
  counted; passing there, the harness broke it (`interfered`, a harness bug).

Each case is one of: agree; disagree (values, or structure: list/tuple/dict/ndarray/
scalar, shape, dtype kind bool/real/complex — int and float are both real, since
compile() computes in float64; such agreements are tallied apart); lambdify departs
from SymPy (they differ, and SymPy's own value of the expression at those arguments
— `subs` and `evalf`, where the arguments are numbers or a MatrixSymbol's array —
is compile()'s and not lambdify's: e.g. lambdify(X, X*X.T) of a 1-D array gives the
dot product, not the outer product; not counted as agreeing); refused at
compile (a CompileError, grouped by the construct it names); refused at call (a
ValueError from compile's call); crash (any other exception: a bug).  A call
agrees when all its cases do; otherwise it takes its worst case's class (crash,
disagree, refused at compile, refused at call).

Values agree when |a - b| <= 1e-12 * max(|a|, |b|) + 1e-300: relative, with an
absolute floor only at the subnormal scale (a looser floor would hide exactly the
small-value results sympy's tests check, such as cosm1(1e-20) = -5e-41).  NaN
equals NaN, ±inf only the same inf; complex values compare as complex (part by
part where one is not finite); bools exactly.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import importlib
import inspect
import os
import platform
import re
import sys
import time
import traceback
import types
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import mpmath
import numpy as np
import scipy
import sympy as sp
from sympy.core.function import AppliedUndef

import symcompile
from symcompile.jit import build as jit_build

TEST_MODULE = "sympy.utilities.tests.test_lambdify"
RTOL, ATOL = 1e-12, 1e-300
DEPARTS = "lambdify departs from SymPy"
OUTCOMES = ("agree", "disagree", DEPARTS, "refused at compile", "refused at call", "crash")
WORST_FIRST = ("crash", "disagree", DEPARTS, "refused at compile", "refused at call", "agree")
NUMPY_FAMILY = ("numpy", "scipy")


@dataclasses.dataclass
class Case:
    outcome: str
    detail: str = ""  # the construct (refusals), the difference or the traceback
    inputs: str = ""
    int_float: bool = False  # agreed, but lambdify's result was an integer where compile's is a float


@dataclasses.dataclass
class Call:
    test: str
    line: int
    what: str
    args: Any = None
    expr: Any = None
    refusal: Case | None = None  # compile() raised: every case is this
    cases: list[Case] = dataclasses.field(default_factory=list)

    @property
    def outcome(self) -> str:
        found = {c.outcome for c in self.cases}
        return next(o for o in WORST_FIRST if o in found)


@dataclasses.dataclass
class Report:
    calls: list[Call]
    tests: dict[str, str]  # name → passed / skipped / failed under lambdify / interfered: …
    uncounted_calls: collections.Counter
    uncounted_cases: collections.Counter
    seconds: float
    builds: list[float]  # seconds of each C build (gcc) during the run

    def tally(self, outcome: str) -> tuple[int, int]:
        return (sum(c.outcome == outcome for call in self.calls for c in call.cases),
                sum(call.outcome == outcome for call in self.calls))

    @property
    def totals(self) -> tuple[int, int]:
        return sum(len(call.cases) for call in self.calls), len(self.calls)

    def listed(self, outcome: str) -> list[tuple[Call, Case]]:
        return [(call, c) for call in self.calls for c in call.cases if c.outcome == outcome]

    def refusals(self) -> list[tuple[str, str, int, int, str]]:
        """(class, construct, cases, calls, first test) per construct, by case count."""
        groups: dict[tuple[str, str], list] = {}
        for call in self.calls:
            for c in call.cases:
                if c.outcome.startswith("refused"):
                    g = groups.setdefault((c.outcome, c.detail), [0, set(), call.test])
                    g[0] += 1
                    g[1].add(id(call))
        rows = [(o, d, n, len(calls), test) for (o, d), (n, calls, test) in groups.items()]
        return sorted(rows, key=lambda r: (-r[2], -r[3], r[1]))


# --- what counts ---------------------------------------------------------------------------
def _undefined_names(expr: Any) -> set[str]:
    stack, names = [expr], set()
    while stack:
        item = stack.pop()
        if isinstance(item, (list, tuple)):
            stack.extend(item)
        elif isinstance(item, dict):
            stack.extend([*item.keys(), *item.values()])
        elif isinstance(item, (sp.Basic, sp.MatrixBase)):
            names |= {f.func.__name__ for f in item.atoms(AppliedUndef)}
    return names


def uncounted(modules: Any, printer: Any, expr: Any) -> str | None:
    """Why a lambdify call is not a numpy/scipy call compile() should match, or None when it is."""
    if printer is not None:
        return "printer= given"
    if modules is None:
        return None
    if isinstance(modules, (str, dict)) or not hasattr(modules, "__iter__"):
        modules = [modules]
    entries, named = list(modules), False
    if not entries:
        return "modules=[] (Python's math)"
    for m in entries:
        if isinstance(m, dict):
            rebound = sorted(set(m) - _undefined_names(expr))
            if rebound:
                return f"a namespace dict rebinding {', '.join(map(str, rebound))}"
            continue
        name = m if isinstance(m, str) else getattr(m, "__name__", type(m).__name__)
        if name not in NUMPY_FAMILY:
            return f"modules {name!r}"
        named = True
    return None if named else "a namespace dict alone"


def numeric(value: Any) -> bool:
    if isinstance(value, (list, tuple)):
        return all(numeric(v) for v in value)
    if isinstance(value, dict):
        return all(numeric(k) and numeric(v) for k, v in value.items())
    if isinstance(value, (bool, int, float, complex)):
        return True
    if isinstance(value, np.generic) or type(value) is np.ndarray or scipy.sparse.issparse(value):
        return value.dtype.kind in "biufc"
    return False


# --- comparison ----------------------------------------------------------------------------
def _structure(value: Any) -> str:
    if isinstance(value, (list, tuple, dict)):
        return type(value).__name__
    if scipy.sparse.issparse(value):
        return f"scipy.sparse {value.format}"
    return "ndarray" if isinstance(value, np.ndarray) and value.ndim else "scalar"


def _array(value: Any) -> np.ndarray:
    if scipy.sparse.issparse(value):
        return value.toarray()
    try:
        return np.asarray(value)
    except OverflowError:  # a Python int beyond float64 compares as the inf compile() gives for it
        return np.asarray(float("inf") if value > 0 else float("-inf"))


def _kind(a: np.ndarray) -> str:
    return {"b": "bool", "c": "complex"}.get(a.dtype.kind, "real")


def _real_agree(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        near = np.abs(a - b) <= RTOL * np.maximum(np.abs(a), np.abs(b)) + ATOL
        return (a == b) | (np.isnan(a) & np.isnan(b)) | (np.isfinite(a) & np.isfinite(b) & near)


def agree(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Elementwise: the rule of the module docstring (arrays of one kind and shape)."""
    if a.dtype.kind == "b":
        return a == b
    if _kind(a) == "complex":
        a, b = a.astype(complex), b.astype(complex)
        finite = np.isfinite(a) & np.isfinite(b)
        with np.errstate(all="ignore"):
            near = np.abs(a - b) <= RTOL * np.maximum(np.abs(a), np.abs(b)) + ATOL
        return (finite & near) | (~finite & _real_agree(a.real, b.real) & _real_agree(a.imag, b.imag))
    return _real_agree(a.astype(float), b.astype(float))


def difference(want: Any, got: Any, path: str = "result") -> tuple[str | None, bool]:
    """(what differs first, or None; whether an integer result met a float one)."""
    ws, gs = _structure(want), _structure(got)
    if ws != gs:  # and whether the values would agree: what fixing the container alone would give
        alike = ({ws, gs} <= {"list", "tuple"} or (ws.startswith("scipy.sparse") and gs == "ndarray")
                 or (gs.startswith("scipy.sparse") and ws == "ndarray"))
        values = difference(*((list(want), list(got)) if ws in ("list", "tuple") else (_array(want), _array(got))),
                            path)[0] if alike else "the values are not compared"
        return f"{path}: lambdify gives a {ws}, compile a {gs}; " + (values or "the values agree"), False
    if ws in ("list", "tuple", "dict"):
        if len(want) != len(got):
            return f"{path}: lambdify gives {len(want)} items, compile {len(got)}", False
        pairs = list(zip(want, got)) + (list(zip(want.values(), got.values())) if ws == "dict" else [])
        int_float = False
        for n, (w, g) in enumerate(pairs):
            diff, mixed = difference(w, g, f"{path}[{n}]")
            if diff:
                return diff, False
            int_float |= mixed
        return None, int_float
    a, b = _array(want), _array(got)
    if a.shape != b.shape:
        return f"{path}: shape {a.shape} (lambdify) vs {b.shape} (compile)", False
    if _kind(a) != _kind(b):
        return f"{path}: dtype {a.dtype} (lambdify) vs {b.dtype} (compile)", False
    bad = ~agree(a, b)
    if bad.any():
        at = tuple(int(i) for i in np.argwhere(bad)[0])
        return (f"{path}{list(at) if at else ''}: lambdify {a[at]!r}, compile {b[at]!r} "
                f"({int(bad.sum())} of {bad.size} values differ)"), False
    return None, a.dtype.kind in "iu" and b.dtype.kind == "f"


def construct(error: BaseException) -> str:
    """The construct an error names, without the expression's details, so that like refusals group."""
    text = " ".join(str(error).split("; symcompile compiles")[0].split())
    text = re.sub(r"^(args|expr|wrt|out)(\[\d+\])+", r"\1", text)
    text = re.sub(r" \(.*\)(?= is not supported$)", "", text)  # "F (its expression, maybe cut short…)"
    text = re.sub(r"'[^']*'|\"[^\"]*\"", "", text)
    while re.search(r"\([^()]*\)", text):
        text = re.sub(r"\s*\([^()]*\)", "", text)
    text = re.sub(r"(got (?:a |an )?\w+) .*$", r"\1", text)
    if not re.match(r"(args|expr|wrt|out|arguments):", text):
        text = re.sub(r"^[^\s:]{1,40}: ", "", text)  # a call's message starts with the argument's name
    return " ".join(text.split()).replace(" ;", ";")


def _show(value: Any, width: int = 300) -> str:
    with np.printoptions(threshold=12, precision=17):
        text = " ".join(repr(value).split())  # one line: a Matrix prints over several
    return text if len(text) <= width else text[:width - 1] + "…"


# --- the recorder --------------------------------------------------------------------------
class Recorder:
    """Stands in for lambdify in the test module: lambdify's function is what the test sees."""

    def __init__(self, real: Callable, compile_fn: Callable) -> None:
        self.real, self.compile_fn, self.signature = real, compile_fn, inspect.signature(real)
        self.calls: list[Call] = []
        self.uncounted_calls: collections.Counter = collections.Counter()
        self.uncounted_cases: collections.Counter = collections.Counter()
        self.test = ""

    def __call__(self, *a: Any, **kw: Any) -> Any:
        caller = sys._getframe(1)
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                fn = self.real(*a, **kw)  # lambdify's own errors go to the test unchanged
        finally:  # its warnings too, at its caller's line as if no recorder stood between (sympy checks that)
            for w in caught:
                here = w.filename == __file__
                warnings.warn_explicit(w.message, w.category, caller.f_code.co_filename if here else w.filename,
                                       caller.f_lineno if here else w.lineno, source=w.source)
        bound = self.signature.bind(*a, **kw)
        bound.apply_defaults()
        args, expr = bound.arguments["args"], bound.arguments["expr"]
        why = uncounted(bound.arguments["modules"], bound.arguments["printer"], expr)
        if why:
            self.uncounted_calls[why] += 1
            return fn
        call = Call(self.test, caller.f_lineno, f"lambdify({_show(args, 80)}, {_show(expr, 160)}"
                    + (f", {_show(bound.arguments['modules'], 60)})" if bound.arguments["modules"] else ")"),
                    args, expr)
        compiled = None
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                compiled = self.compile_fn(args, expr)
        except symcompile.CompileError as err:
            call.refusal = Case("refused at compile", construct(err))
        except Exception as err:
            call.refusal = Case("crash", "compile() raised " + "".join(traceback.format_exception(err)[-4:]))
        recorder, plain = self, None
        if bound.arguments["cse"]:
            bound.arguments["cse"] = False
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                plain = self.real(*bound.args, **bound.kwargs)

        def evaluate(*values: Any, **options: Any) -> Any:
            result = fn(*values, **options)  # raised: the test's business, and not a case
            recorder._case(call, compiled, values, options, result, plain)
            return result

        # the test inspects what lambdify returned: its docstring, name, source (inspect follows __wrapped__)
        # and source file, which inspect.getsourcefile reads from the code object (`<lambdifygenerated-N>`)
        for name in ("__doc__", "__name__", "__qualname__", "__module__"):
            setattr(evaluate, name, getattr(fn, name))
        evaluate.__wrapped__ = fn  # type: ignore[attr-defined]
        evaluate.__code__ = evaluate.__code__.replace(co_filename=fn.__code__.co_filename)
        return evaluate

    def _case(self, call: Call, compiled: Any, values: tuple, options: dict, result: Any,
              plain: Callable | None) -> None:
        if options or not numeric(values) or not numeric(result):
            self.uncounted_cases["keyword arguments" if options else "not numeric (arguments or result)"] += 1
            return
        if plain is not None:  # the reference is lambdify without cse= (the module docstring says why)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    result = plain(*values)
            except Exception:
                self.uncounted_cases["lambdify without cse= raised"] += 1
                return
        if not call.cases:
            self.calls.append(call)
        inputs = ", ".join(_show(v, 120) for v in values)
        if call.refusal is not None:
            call.cases.append(dataclasses.replace(call.refusal, inputs=inputs))
            return
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                got = compiled(*values)
        except ValueError as err:
            call.cases.append(Case("refused at call", construct(err), inputs))
            return
        except Exception as err:
            call.cases.append(Case("crash", "".join(traceback.format_exception(err)[-4:]), inputs))
            return
        diff, int_float = difference(result, got)
        exact = sympy_value(call.args, call.expr, values) if diff else None
        if diff and exact is not None and difference(exact, got)[0] is None and difference(exact, result)[0]:
            call.cases.append(Case(DEPARTS, f"{diff}\n  lambdify: {_show(result)}\n  compile:  {_show(got)}\n"
                                   f"  SymPy:    {_show(exact)}", inputs))
        elif diff:
            call.cases.append(Case("disagree", f"{diff}\n  lambdify: {_show(result)}\n  compile:  {_show(got)}",
                                   inputs))
        else:
            call.cases.append(Case("agree", inputs=inputs, int_float=int_float))


def sympy_value(args: Any, expr: Any, values: tuple) -> Any:
    """SymPy's own value of `expr` at numeric arguments (numbers, or a MatrixSymbol's array), as numpy
    would hold it; None where the arguments are anything else."""
    params = [args] if isinstance(args, (sp.Symbol, sp.MatrixSymbol)) else list(args) \
        if isinstance(args, (list, tuple)) else None
    if params is None or len(params) != len(values) or not isinstance(expr, sp.Basic):
        return None
    subs = {}
    for a, v in zip(params, values):
        if isinstance(a, sp.Symbol) and np.ndim(v) == 0:
            subs[a] = sp.sympify(v.item() if isinstance(v, np.generic) else v)
        elif isinstance(a, sp.MatrixSymbol) and np.size(v) == int(a.shape[0]) * int(a.shape[1]):
            subs[a] = sp.ImmutableMatrix(np.reshape(v, tuple(int(d) for d in a.shape)).tolist())
        else:
            return None
    value = expr.subs(subs).doit()
    if isinstance(value, (sp.MatrixBase, sp.MatrixExpr)):
        value = sp.Matrix(value)
        return np.array(value.evalf().tolist(), dtype=float)
    return float(value.evalf()) if value.is_real else None


def _skipped_types() -> tuple[type, ...]:
    from sympy.testing import pytest as sympy_pytest

    found = [getattr(sympy_pytest, "Skipped", None)]
    try:
        from _pytest.outcomes import Skipped  # sympy's skip() is pytest's when sympy's conftest runs it
        found.append(Skipped)
    except ImportError:
        pass
    return tuple(t for t in found if t is not None)


def _outcome(test: Callable[[], Any]) -> str:
    try:
        test()
    except (KeyboardInterrupt, SystemExit, GeneratorExit):
        raise
    except _skipped_types():
        return "skipped"
    except BaseException as err:  # noqa: B036  pytest's outcomes are BaseExceptions
        return f"{type(err).__name__}: {str(err)[:120]}"
    return "passed"


def run(tests: Iterable[str] | None = None, compile_fn: Callable | None = None) -> Report:
    """Run the test module's `test_*` functions (all, or those named) with the recorder; restore everything."""
    module = importlib.import_module(TEST_MODULE)
    real = module.lambdify
    recorder = Recorder(real, compile_fn or symcompile.compile)
    wanted = set(tests) if tests is not None else None
    functions = [(name, f) for name, f in vars(module).items() if name.startswith("test_")
                 and isinstance(f, types.FunctionType) and (wanted is None or name in wanted)]
    if wanted is not None and len(functions) != len(wanted):
        raise ValueError(f"no such tests in {TEST_MODULE}: {sorted(wanted - {n for n, _ in functions})}")
    random_state, dps, errstate, builds = np.random.get_state(), mpmath.mp.dps, np.geterr(), []
    real_build = jit_build._compile

    def timed_build(*a: Any, **kw: Any) -> None:
        start = time.perf_counter()
        real_build(*a, **kw)
        builds.append(time.perf_counter() - start)

    outcomes: dict[str, str] = {}
    start = time.perf_counter()
    numba = getattr(module, "numba", None)
    try:
        jit_build._compile = timed_build
        mpmath.mp.dps = 15  # sympy's tests assume mpmath's default precision, whatever the caller set
        # as on a machine without numba (its tests skip): the one that numba.jit-s lambdify's Python function
        # cannot take the recorder's wrapper, nor compile()'s callable, and the report must not depend on
        # what else is installed
        module.numba = None
        with warnings.catch_warnings():
            for name, test in functions:
                recorder.test, kept = name, len(recorder.calls)
                module.lambdify = recorder
                outcome = _outcome(test)
                if outcome not in ("passed", "skipped"):
                    dropped = recorder.calls[kept:]
                    recorder.uncounted_cases["in a failing test"] += sum(len(c.cases) for c in dropped)
                    del recorder.calls[kept:]
                    module.lambdify = real
                    alone = _outcome(test)
                    outcome = ("failed under lambdify: " if alone != "passed" else "interfered: ") + outcome
                outcomes[name] = outcome
    finally:
        module.lambdify, jit_build._compile, module.numba = real, real_build, numba
        np.random.set_state(random_state)
        mpmath.mp.dps = dps
        np.seterr(**errstate)
        sp.core.cache.clear_cache()  # the tests' implemented functions and Symbol subclasses leave the cache
    return Report(recorder.calls, outcomes, recorder.uncounted_calls, recorder.uncounted_cases,
                  time.perf_counter() - start, builds)


# --- the report ----------------------------------------------------------------------------
def _machine() -> str:
    try:
        info = dict(line.partition(":")[::2] for line in Path("/proc/cpuinfo").read_text().splitlines())
        cpu = " ".join(info.get("model name\t", platform.processor()).split())
    except OSError:
        cpu = platform.processor() or platform.machine()
    return (f"{cpu}, {os.cpu_count()} CPUs, {platform.platform()}; python {platform.python_version()}, "
            f"sympy {sp.__version__}, numpy {np.__version__}, scipy {scipy.__version__}, "
            f"symcompile {symcompile.__version__}, {' '.join(jit_build.compiler())}")


def _pct(n: int, total: int) -> str:
    return f"{100 * n / total:.1f} %" if total else "-"


def markdown(report: Report) -> str:
    cases, calls = report.totals
    lines = ["# compile() beside SymPy's own lambdify tests", "",
             "Produced by `python -m benchmarks.lambdify_parity --markdown PATH` (what counts and the rule of "
             "agreement: that module's docstring).", "",
             f"Machine: {_machine()}.", "",
             f"Run: {report.seconds:.1f} s, {len(report.builds)} C builds ({sum(report.builds):.1f} s of gcc"
             + (f", median {np.median(report.builds):.2f} s" if report.builds else "") + ").", "",
             "| | cases | calls |", "|---|---:|---:|", f"| counted | {cases} | {calls} |"]
    for outcome in OUTCOMES:
        n, m = report.tally(outcome)
        lines.append(f"| {outcome} | {n} ({_pct(n, cases)}) | {m} ({_pct(m, calls)}) |")
    mixed = sum(c.int_float for call in report.calls for c in call.cases)
    tests = collections.Counter(o.split(":")[0] for o in report.tests.values())
    lines += ["", f"Agreements where lambdify's result is an integer and compile's a float: {mixed} cases.", "",
              "Tests: " + ", ".join(f"{n} {o}" for o, n in sorted(tests.items())) + ".",
              "Not counted, calls: " + (", ".join(f"{n} {why}" for why, n in report.uncounted_calls.most_common())
                                        or "none") + ".",
              "Not counted, cases: " + (", ".join(f"{n} {why}" for why, n in report.uncounted_cases.most_common())
                                        or "none") + ".", ""]
    odd = {name: o for name, o in report.tests.items() if o not in ("passed", "skipped")}
    lines += [f"- `{name}`: {o}" for name, o in odd.items()] + ([""] if odd else [])
    lines += ["## Refusals by construct", "", "| class | construct | cases | calls | first in |",
              "|---|---|---:|---:|---|"]
    lines += [f"| {o} | {d.replace('|', '/')} | {n} | {m} | {t} |" for o, d, n, m, t in report.refusals()]
    for outcome, title in (("disagree", "Disagreements"), (DEPARTS, "Where lambdify departs from SymPy"),
                           ("crash", "Crashes")):
        listed = report.listed(outcome)
        lines += ["", f"## {title}: {len(listed)}", ""]
        for call, c in listed:
            lines += [f"- `{call.test}` line {call.line}: `{call.what}` called with `({c.inputs})`", "",
                      "  ```", *("  " + s for s in c.detail.rstrip().splitlines()), "  ```", ""]
    return "\n".join(lines).rstrip() + "\n"


def write_atomically(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown", type=Path, help="write the report there (atomically)")
    parser.add_argument("--tests", nargs="+", help="only these test functions")
    options = parser.parse_args(argv)
    text = markdown(run(options.tests))
    print(text)
    if options.markdown:
        write_atomically(options.markdown, text)


if __name__ == "__main__":
    main()
