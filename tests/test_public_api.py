"""The public surface documents itself: help() on it is the reference, and its example runs."""

from __future__ import annotations

import doctest

import pytest

import symcompile
from symcompile.cli import main


def test_help_of_compile_is_the_reference_and_its_example_runs():
    doc = symcompile.compile.__doc__
    for part in ("Parameters", "args :", "expr :", "wrt :", "Returns", "threads", "out", "Raises", "CompileError",
                 "docs/compile.md"):
        assert part in doc, part
    failures, tried = doctest.testmod(symcompile, verbose=False)
    assert tried >= 3 and failures == 0


def test_fit_says_the_method_it_uses(capsys):
    """`fit --help` said Gauss-Newton while the README said scipy's trf (issue 28 item 6)."""
    assert "trf" in symcompile.fit.__doc__ and "Gauss" not in symcompile.fit.__doc__
    with pytest.raises(SystemExit) as exit_:
        main(["--help"])
    listing = capsys.readouterr().out
    assert exit_.value.code == 0 and "least_squares, method trf" in " ".join(listing.split())


def test_a_float_constant_is_its_correctly_rounded_double_not_rounded_twice():
    """Floats were printed as 17 decimal digits and rounded again by C: this one, just past the halfway
    point between 1 and the next double, came out as 1.0 where float() and lambdify give 1.0000000000000002
    (issue 28 item 19)."""
    import numpy as np
    import sympy as sp

    x = sp.Symbol("x")
    for digits in ("1.00000000000000011102230246251565404236316680908203126",
                   "0.100000000000000005551115123125782702118158340454101563"):
        v = sp.Float(digits, 60)
        f = symcompile.compile([x], v * x)
        expected = sp.lambdify([x], v * x)(1.0)
        assert float(v) == expected and f(1.0) == expected and f(np.ones(3))[0] == expected
    g = symcompile.compile([x], sp.Float(0.85) * x)  # an ordinary Float keeps sympy's text
    assert "(0.84999999999999998)*in0" in g.c_source


def test_integer_powers_below_minus_eight_keep_their_subnormal_results():
    """x**-1024 at 2 was 0 (1/x**1024 overflows first) where numpy gives 5.56e-309 (issue 28 item 14)."""
    import numpy as np
    import sympy as sp

    x = sp.Symbol("x")
    for n, v in [(-1024, 2.0), (-1025, 2.0), (-1025, -2.0), (-9, 1e35), (-9, 3.0), (-12, -1.5), (-300, 1.5)]:
        f = symcompile.compile([x], x**n)
        want = np.power(v, float(n))
        assert f(v) == want, (n, v)  # libm's pow, as numpy's
        np.testing.assert_array_max_ulp(f(np.full(9, v)), np.full(9, want), maxulp=4)  # libmvec: within 4 ulp
