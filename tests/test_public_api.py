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
