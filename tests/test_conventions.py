"""lambdify's calling conventions through compile(): nested arguments, matrices, indexed bases, f(t) and
derivatives, truth-valued symbols, and lambdify's containers for the results — each against lambdify itself
on the same values (docs/compile.md, "Arguments and results")."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import sympy as sp

from symcompile import CompileError, compile

x, y, z, t = sp.symbols("x y z t")
RTOL = 1e-13


def _same(ours: object, theirs: object) -> None:
    """The same containers (list, tuple), the same shapes, the same values to RTOL."""
    if isinstance(theirs, (list, tuple)):
        assert type(ours) is type(theirs), (ours, theirs)
        assert len(ours) == len(theirs)
        for a, b in zip(ours, theirs):
            _same(a, b)
        return
    a, b = np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)
    assert a.shape == b.shape, (a.shape, b.shape)
    np.testing.assert_allclose(a, b, rtol=RTOL, atol=0)


def test_nested_arguments_take_the_same_nesting_as_lambdify():
    rng = np.random.default_rng(1)
    args, expr = [x, (y, [z, t])], x * y - sp.sin(z) * t
    ours, theirs = compile(args, expr), sp.lambdify(args, expr)
    for values in [(0.5, (2.0, [3.0, -1.0])),
                   (rng.normal(size=7), (2.0, (rng.normal(size=7), 4.0))),
                   (1.0, np.array([2.0, np.array([3.0, 4.0])], dtype=object)),
                   (1.0, [rng.normal(size=(2, 3)), rng.normal(size=(2, 2, 3))])]:  # an array unpacks along axis 0
        _same(ours(*values), theirs(*values))
    with pytest.raises(ValueError, match=r"argument 1: must hold 2 values \(args nests it so\), got 3"):
        ours(1.0, (1.0, 2.0, 3.0))
    with pytest.raises(ValueError, match=r"argument 1\[1\]: must be a sequence of 2 values"):
        ours(1.0, (1.0, 2.0))
    with pytest.raises(ValueError, match="arguments: takes 2 values, got 1"):
        ours(1.0)


def test_a_matrix_symbol_is_an_array_argument_of_trailing_shape_m_n():
    X = sp.MatrixSymbol("X", 2, 2)
    a = np.array([[1.0, 2.0], [3.0, 4.5]])
    # entries, a matrix product, an inverse: as lambdify (numpy's matmul and inv) gives them
    for expr in (X[0, 1] + 2 * X[1, 0], X * X, X**-1, X.T * X + X, 3 * X):
        _same(compile(X, expr)(a), np.asarray(sp.lambdify(X, expr)(a), dtype=float))
    batch = np.random.default_rng(2).normal(size=(5, 2, 2))
    det = compile([X], sp.Matrix(X).det())
    np.testing.assert_allclose(det(batch), np.linalg.det(batch), rtol=1e-12)
    v = sp.MatrixSymbol("v", 3, 1)
    norm = compile(v, v.T * v)  # lambdify's flat form: three values in a row for a 3×1 matrix
    assert norm(np.array([1.0, 2.0, 3.0])).tolist() == [[14.0]]
    assert norm(np.array([[1.0], [2.0], [3.0]])).tolist() == [[14.0]]
    with pytest.raises(ValueError, match=r"argument 0 \(X\): must be an array whose trailing shape is \(2, 2\)"):
        det(np.ones((2, 3)))


def test_a_matrix_of_symbols_is_a_flat_sequence_or_an_m_n_array():
    w = sp.Symbol("w")
    M = sp.Matrix([[x, y], [z, w]])
    expr = x * w - y * z
    theirs = sp.lambdify([M], expr)
    ours = compile([M], expr)
    assert ours([1.0, 2.0, 3.0, 4.0]) == theirs([1.0, 2.0, 3.0, 4.0])
    assert ours(np.array([[1.0, 2.0], [3.0, 4.0]])) == theirs([1.0, 2.0, 3.0, 4.0])
    # a Matrix *as* args is iterated, as lambdify does: one parameter per entry
    _same(compile(sp.Matrix([x, y]), x - y)(1.0, 4.0), sp.lambdify(sp.Matrix([x, y]), x - y)(1.0, 4.0))


def test_an_indexed_base_is_read_at_the_integer_indices_the_expressions_use():
    a = sp.IndexedBase("a")
    b = np.array([1.0, 2.0, 3.0])
    _same(compile(a, a[0] + a[2] * 2)(b), sp.lambdify(a, a[0] + a[2] * 2)(b))
    m = np.array([[1.0, 2.0], [3.0, 4.0]])
    total = sp.Sum(a[x, y], (x, 0, 1), (y, 0, 1)).doit()
    assert compile(a, total)(m) == sp.lambdify(a, total)(m) == 10
    batch = np.arange(12.0).reshape(3, 4)  # trailing axis indexed, leading axis a batch
    np.testing.assert_array_equal(compile([a], a[1] - a[3])(batch), batch[:, 1] - batch[:, 3])
    with pytest.raises(ValueError, match=r"argument 0 \(a\): the expressions read a\[2\], beyond its indexed shape"):
        compile(a, a[2])(np.ones(2))
    shaped = sp.IndexedBase("s", shape=(3,))
    with pytest.raises(ValueError, match=r"argument 0 \(s\): must be an array of trailing shape \(3,\)"):
        compile(shaped, shaped[0])(np.ones(4))


def test_function_applications_and_derivatives_are_arguments_as_in_lambdify():
    f = sp.Function("f")(t)
    args = (f.diff(t, 2), f.diff(t), f, x, y)
    expr = x * f.diff(t, 2) + y * f.diff(t) + x * y * f + x**2
    values = (0.5, -1.25, 2.0, 3.0, 0.75)
    _same(compile(args, expr)(*values), sp.lambdify(args, expr)(*values))
    fx = sp.Function("f")(x).diff(x)
    assert compile(fx, 1 + fx)(41.0) == 42.0
    g, h = sp.Function("g")(y), sp.Function("h")(y)
    assert compile(((g, h), z), z + (g**4 + h**5) * (g**3 + (h * g)**3))((1.0, 2.0), 3.0) == 300.0
    value, jac = compile([f, x], f**2 * x, wrt=[f])(3.0, 2.0)  # a derivative with respect to f(t)
    assert value == 18.0 and jac.tolist() == [12.0]


def test_symbols_used_as_truth_values_take_bool_arrays():
    p = np.array([True, False, True, False])
    q = np.array([True, True, False, False])
    for expr in (sp.And(x, y), sp.Or(x, y), sp.Not(x), sp.And(x, sp.Not(y)), sp.Xor(x, y)):
        theirs = sp.lambdify([x, y], expr)(p, q)
        ours = compile([x, y], expr)(p, q)
        assert ours.dtype == bool and np.array_equal(ours, theirs), expr
    choose = sp.Piecewise((z, x), (-z, True))
    np.testing.assert_array_equal(compile([x, z], choose)(p, np.arange(4.0)), np.where(p, np.arange(4.0),
                                                                                           -np.arange(4.0)))


def test_results_keep_lambdifys_containers_and_out_takes_the_same_nesting():
    expr = [x + 1, (x * 2, [x**2, sp.Matrix([x, 1])])]
    ours, theirs = compile(x, expr), sp.lambdify(x, expr)
    _same(ours(3.0), theirs(3.0))
    v = np.linspace(0, 1, 9)
    got = ours(v)
    assert type(got) is list and type(got[1]) is tuple and type(got[1][1]) is list
    out = [np.empty(9), (np.empty(9), [np.empty(9), np.empty((9, 2, 1))])]
    assert ours(v, out=out) is out
    np.testing.assert_array_equal(out[1][1][0], got[1][1][0])
    with pytest.raises(ValueError, match=r"out\[1\]: must be a tuple of 2 arrays"):
        ours(v, out=[np.empty(9), np.empty(9)])


def test_structured_functions_pickle_and_refuse_dask_arrays_with_a_clear_error():
    X = sp.MatrixSymbol("X", 2, 2)
    f = sp.Function("f")(t)
    fn = compile([X, f], [X[0, 0] * f, X[1, 1]])
    again = pickle.loads(pickle.dumps(fn))
    a = np.array([[1.0, 2.0], [3.0, 4.0]])
    _same(again(a, 2.0), fn(a, 2.0))
    da = pytest.importorskip("dask.array")
    with pytest.raises(ValueError, match="arguments: dask arrays are taken by functions of plain Symbols only"):
        fn(da.ones((2, 2)), 2.0)


def test_argument_errors_name_the_place():
    with pytest.raises(CompileError, match=r"args\[0\]\[1, 0\]: a Matrix argument must hold Symbols"):
        compile([sp.Matrix([[x, y], [x + 1, z]])], x)
    with pytest.raises(CompileError, match=r"args\[1\]: f\(t\) appears twice"):
        compile([sp.Function("f")(t), sp.Function("f")(t)], t)


def test_implemented_functions_run_their_imp_on_whole_arrays_between_kernels():
    from sympy.utilities.lambdify import implemented_function

    calls = []

    def twice(a):
        calls.append(np.shape(a))
        return 2 * a

    f = implemented_function("f", twice)
    g = implemented_function("g", np.sqrt)
    expr = [f(g(x) + y) * sp.sin(x), g(y) + f(x)]
    ours, theirs = compile([x, y], expr), sp.lambdify([x, y], expr)
    v = np.linspace(0.0, 4.0, 11)
    want_all = theirs(v, 2.5)
    calls.clear()
    for got, want in zip(ours(v, 2.5), want_all):
        np.testing.assert_allclose(got, np.broadcast_to(want, v.shape), rtol=RTOL, atol=0)
    assert calls == [(11,), (11,)]  # f once per nesting depth, on the whole array: f(x), then f(g(x) + y)
    assert compile(x, f(x))(3.0) == 6.0  # one state: the _imp_ gets numbers
    with pytest.raises(CompileError, match="wrt: the implemented function f has no derivative"):
        compile(x, f(x), wrt=[x])
    wrong = implemented_function("wrong", lambda a: np.ones(3))
    with pytest.raises(ValueError, match=r"implemented function wrong: its _imp_ returned shape \(3,\), which "
                                         r"does not broadcast with its arguments' shape \(4,\)"):
        compile(x, wrong(x) + 1)(np.ones(4))
    text = implemented_function("text", lambda a: "no")
    with pytest.raises(ValueError, match="implemented function text: its _imp_ must return real numbers"):
        compile(x, text(x))(1.0)


def test_what_lambdify_also_takes_strings_dicts_arrays_sums_and_numpys_predicates():
    from sympy.codegen.cfunctions import isinf, isnan
    from sympy.codegen.numpy_nodes import maximum
    from sympy.matrices.expressions.dotproduct import DotProduct
    from sympy.vector import CoordSys3D

    assert compile("x, y, z", "z, y, x")(3.0, 2.0, 1.0) == (1.0, 2.0, 3.0)  # strings, sympified as lambdify's
    assert compile(x, {x + 1: x * 2})(3.0) == {4.0: 6.0}  # a dict: its keys computed too
    with pytest.raises(ValueError, match="the result is a dict: its keys must be numbers"):
        compile(x, {x + 1: x})(np.ones(2))
    frame = CoordSys3D("N")
    assert compile([frame.x, frame.y], frame.x * frame.y)(2.0, 3.0) == 6.0  # sympy.vector's coordinates
    column = sp.Matrix([x, y, z])
    assert compile([x, y, z], DotProduct(column, column))(1.0, 2.0, 3.0) == 14.0  # SymPy's scalar
    a = sp.IndexedBase("a")
    assert compile(a, sp.Sum(a[x, y], (x, 0, 1), (y, 0, 1)))(np.array([[1.0, 2.0], [3.0, 4.0]])) == 10.0
    nested = sp.Sum(z, (y, 0, x), (x, 0, 10))  # the inner bound x is the outer Sum's own variable
    assert compile(z, nested)(7.0) == float(nested.doit().subs(z, 7))
    assert compile([x, y], sp.Sum(x, (t, 0, y)))(2.0, 3.0) == 8.0  # symbolic bounds: a loop (tests/test_carried.py)
    for bound in (2.5, sp.oo):  # doit() would give x**3.5 terms, or a closed form valid for |x| < 1
        with pytest.raises(CompileError, match=f"a Sum's bounds must be finite integers, got {bound}"):
            compile(x, sp.Sum(x**t, (t, 0, bound)))
    assert compile(x, sp.Sum(x**t, (t, 0, 3.0)))(0.5) == 1.875
    g = sp.derive_by_array(x**2 * y, (x, y))  # an NDimArray: an array of its shape
    _same(compile([x, y], g)(np.arange(3.0), 2.0), np.moveaxis(np.broadcast_arrays(*sp.lambdify([x, y], list(g))(
        np.arange(3.0), 2.0)), 0, -1))
    v = np.array([1.0, np.nan, np.inf, -np.inf, 0.0])
    flags = compile(x, [isnan(x), isinf(x), sp.Piecewise((7.0, isinf(x)), (3.0, True)), maximum(x)])(v)
    want = sp.lambdify(x, [isnan(x), isinf(x), sp.Piecewise((7.0, isinf(x)), (3.0, True)), maximum(x)])(v)
    for got, w in zip(flags, want):
        np.testing.assert_array_equal(got, w)
