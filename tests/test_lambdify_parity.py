"""compile() beside every numpy/scipy lambdify call of SymPy's own lambdify tests (benchmarks/lambdify_parity.py).

Issue 24's bar: compile() called exactly as those tests call lambdify never gives another answer and never
crashes; what it cannot compile it refuses, naming the construct.  The whole harness runs here: about 25 s
on a cold kernel cache (50 C builds, a median 0.2-0.35 s of gcc each on the shared 2-core machine: 13-18 s
in all), about 10 s warm.
"""

from __future__ import annotations

import numpy as np
import pytest

import symcompile
from benchmarks import lambdify_parity as parity

# A ratchet (sympy 1.14): 112 of 911 cases and 49 of 212 calls agreed when it was added; 177 and 114 with
# lambdify's calling conventions and containers; 396 and 158 with the special functions; 872 and 181 with
# complex numbers; 892 and 195 with strings, dicts, arrays, written-out sums, isnan/isinf; 893 and 196 with
# LambertW.  Raise these as compile() accepts more; never lower them to make a change pass.
AGREED_CASES, AGREED_CALLS = 893, 196
# The test module's numeric numpy/scipy calls, as counted at that commit: fewer means the harness stopped
# seeing them (or sympy's tests changed: then measure again and say so).
COUNTED_CASES, COUNTED_CALLS = 900, 200
# Disagreements known, by kind; each is a bug in compile() to fix, and the test fails as soon as one of them
# no longer occurs, so that its allowance goes with it.  Any other disagreement fails.  (The list/tuple
# containers and the dense result of a SparseMatrix, once here, are fixed and refused respectively.)
KNOWN_DISAGREEMENTS: set[str] = set()
# Where compile() gives SymPy's own value and lambdify another (lambdify(X, X*X.T) of a 1-D array: the dot
# product where SymPy's X*X.T is the outer product): not agreement, not a bug of compile(); listed.
DEPARTURES = 8


@pytest.fixture(scope="module")
def report() -> parity.Report:
    return parity.run()


def _kind(case: parity.Case) -> str:
    return case.detail.splitlines()[0].split(": ", 1)[1]


def test_compile_never_crashes_on_what_lambdify_evaluates(report):
    crashes = report.listed("crash")
    assert not crashes, "\n".join(f"{call.test} line {call.line}: {call.what} ({c.inputs}): {c.detail}"
                                  for call, c in crashes)


def test_compile_disagrees_with_lambdify_only_in_the_known_ways(report):
    found = {_kind(c) for _, c in report.listed("disagree")}
    unknown = [f"{call.test} line {call.line}: {call.what} ({c.inputs}): {c.detail}"
               for call, c in report.listed("disagree") if _kind(c) not in KNOWN_DISAGREEMENTS]
    assert not unknown, "\n".join(unknown)
    assert found == KNOWN_DISAGREEMENTS, f"fixed, remove from KNOWN_DISAGREEMENTS: {KNOWN_DISAGREEMENTS - found}"


def test_agreement_does_not_fall_below_the_ratchet(report):
    cases, calls = report.totals
    assert cases >= COUNTED_CASES and calls >= COUNTED_CALLS, (cases, calls)
    agreed_cases, agreed_calls = report.tally("agree")
    assert agreed_cases >= AGREED_CASES and agreed_calls >= AGREED_CALLS, (agreed_cases, agreed_calls)


def test_compile_departs_from_lambdify_only_where_it_gives_sympys_own_value(report):
    departures = report.listed(parity.DEPARTS)
    assert len(departures) <= DEPARTURES, "\n".join(c.detail for _, c in departures)
    assert all("SymPy:" in c.detail for _, c in departures)


def test_sympys_own_value_arbitrates():
    import sympy as sp

    X = sp.MatrixSymbol("X", 3, 1)
    v = np.array([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(parity.sympy_value(X, X * X.T, (v,)), np.outer(v, v))
    x = sp.Symbol("x")
    assert parity.sympy_value([x], sp.sin(x), (0.5,)) == np.sin(0.5)
    assert parity.sympy_value([x], x, (np.ones(3),)) is None  # arrays of a Symbol: not arbitrated


def test_the_harness_changes_no_test_and_names_every_refusal(report):
    interfered = {name: o for name, o in report.tests.items() if o.startswith("interfered")}
    assert not interfered
    assert report.tests["test_issue_20070"] == "skipped"  # numba.jit of lambdify's function: run as without numba
    assert sum(o == "passed" for o in report.tests.values()) >= 100  # the tests ran, not just their skips
    refused = [c for call in report.calls for c in call.cases if c.outcome.startswith("refused")]
    assert refused and all(c.detail for c in refused)
    assert all(row[1] for row in report.refusals())


def test_the_report_says_every_number(report, tmp_path):
    text = parity.markdown(report)
    cases, calls = report.totals
    assert f"| counted | {cases} | {calls} |" in text
    for outcome in parity.OUTCOMES:
        n, m = report.tally(outcome)
        assert f"| {outcome} | {n} " in text
    assert text.count("\n- `") == len(report.listed("disagree")) + len(report.listed("crash")) + len(
        report.listed(parity.DEPARTS)) + sum(
        o not in ("passed", "skipped") for o in report.tests.values())
    path = tmp_path / "parity.md"
    parity.write_atomically(path, text)
    assert path.read_text() == text and [p.name for p in tmp_path.iterdir()] == ["parity.md"]


# --- the instrument itself: it must see what it is there to see -----------------------------
def _agrees(want, got) -> bool:
    return parity.difference(want, got)[0] is None


def test_the_rule_of_agreement():
    assert _agrees(1.0, np.float64(1.0 + 1e-13)) and not _agrees(1.0, 1.0 + 1e-11)
    assert _agrees(float("nan"), np.float64("nan")) and not _agrees(float("nan"), 0.0)
    assert _agrees(float("inf"), np.inf) and not _agrees(float("inf"), -np.inf)
    assert not _agrees(-5e-41, 0.0)  # cosm1(1e-20): no loose absolute floor
    assert _agrees(0.0, -0.0) and _agrees(1e-310, 0.0)  # below the subnormal floor
    assert _agrees(complex(1, np.nan), np.complex128(complex(1, np.nan)))
    assert not _agrees(complex(1, 1), complex(1, 1 + 1e-9)) and not _agrees(complex(1, 0), 1.0)
    assert not _agrees(np.array([True, False]), np.array([True, True])) and not _agrees(True, 1.0)
    assert not _agrees([1.0, 2.0], (1.0, 2.0)) and not _agrees(np.array([1.0]), 1.0)
    assert parity.difference([1.0], (1.0,))[0] == "result: lambdify gives a list, compile a tuple; the values agree"
    assert parity.difference([1.0], (2.0,))[0].startswith("result: lambdify gives a list, compile a tuple; result[0]:")
    assert not _agrees(np.zeros((2, 1)), np.zeros((1, 2))) and not _agrees([1.0], [1.0, 2.0])
    assert _agrees(np.array(3.0), 3.0)  # a 0-d array is a scalar
    assert parity.difference(2, np.float64(2.0)) == (None, True)  # int and float are both real: tallied apart
    assert parity.difference([1, (2.0, [3])], [1.0, (2.0, [3.5])])[0].startswith("result[1][1][0]:")


def test_what_counts():
    import sympy as sp

    x = sp.Symbol("x")
    f = sp.Function("f")
    for counted in (None, "numpy", "scipy", np, ["numpy"], ("scipy", "numpy"), [{"f": abs}, "numpy"]):
        assert parity.uncounted(counted, None, f(x) + 1) is None, counted
    for uncounted in ("math", "mpmath", "sympy", "numexpr", "jax", [], ["numpy", "math"], {"f": abs},
                      [{"sin": abs}, "numpy"]):
        assert parity.uncounted(uncounted, None, f(x) + 1), uncounted
    assert parity.uncounted("numpy", object(), x)
    assert parity.numeric([1, 2.0, np.float32(1), (True, 1j)]) and parity.numeric({1: np.arange(3)})
    assert not parity.numeric(x) and not parity.numeric(np.array([x])) and not parity.numeric("1")


def test_the_harness_classifies_what_compile_does_and_restores_everything():
    """A stand-in compile(): values a little off, a refusal, a crash at the call, a refusal at the call."""
    import sympy as sp
    import sympy.utilities.tests.test_lambdify as module

    tests = ["test_exponentiation", "test_docs", "test_numpy_piecewise"]

    def off(args, expr):
        g = sp.lambdify(args, expr, "numpy")
        return lambda *v: np.asarray(g(*v), dtype=float) * (1 + 1e-9) + 1e-9

    def refusing(args, expr):
        raise symcompile.CompileError("expr: frobnicate (frobnicate(x)) is not supported; symcompile compiles: …")

    def raising(error):
        return lambda args, expr: lambda *v: (_ for _ in ()).throw(error)

    np.random.seed(7)  # the sympy tests seed numpy's global generator: the harness puts it back
    state = np.random.get_state()
    real_lambdify, real_build = module.lambdify, parity.jit_build._compile
    for fake, outcome, detail in ((off, "disagree", None), (refusing, "refused at compile", "expr: frobnicate is not "
                                  "supported"), (raising(TypeError("boom")), "crash", None),
                                  (raising(ValueError("x: no such luck (here)")), "refused at call", "no such luck")):
        got = parity.run(tests, compile_fn=fake)
        cases = [c for call in got.calls for c in call.cases]
        assert len(cases) >= 8 and {c.outcome for c in cases} == {outcome}, (outcome, {c.outcome for c in cases})
        assert detail is None or {c.detail for c in cases} == {detail}
        assert set(got.tests.values()) == {"passed"}
    assert module.lambdify is real_lambdify and parity.jit_build._compile is real_build
    assert all(np.array_equal(a, b) for a, b in zip(np.random.get_state(), state))
    with pytest.raises(ValueError, match="no such tests"):
        parity.run(["test_nothing_of_the_kind"])
