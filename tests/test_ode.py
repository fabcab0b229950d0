"""`ode_function`: M·ẏ = F solved in C agrees with numpy.linalg.solve, integrates as a numpy rhs does, and
refuses singular or non-finite states and malformed systems by name."""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, Particle, Point, ReferenceFrame, dynamicsymbols
from sympy.physics.mechanics.models import n_link_pendulum_on_cart

import symcompile
from symcompile import CompileError

integrate = pytest.importorskip("scipy.integrate")
T = sp.Symbol("t")


@functools.cache
def pendulum(links: int, inputs: bool = False):
    """sympy's n-link pendulum on a cart (KanesMethod): M, F, the states q, u, the constants, sorted."""
    kane = n_link_pendulum_on_cart(links, cart_force=inputs, joint_torques=False)
    M, F = kane.mass_matrix_full, kane.forcing_full
    states = [*kane.q, *kane.u]
    constants = sorted((M.free_symbols | F.free_symbols) - {T}, key=str)
    return M, F, states, constants


def random_states(states, count, rng):
    """q in [-π, π], u in [-2, 2]: shape (n, count)."""
    half = len(states) // 2
    return np.vstack([rng.uniform(-np.pi, np.pi, (half, count)), rng.uniform(-2, 2, (len(states) - half, count))])


def numpy_rhs(M, F, states, constants):
    """The peer: compile's [M, F] and numpy.linalg.solve (what PyDy's generated function does per call)."""
    f = symcompile.compile([*states, *constants], [M, F])

    def rhs(t, y, p):
        m, b = f(*y, *p)
        return np.linalg.solve(m, b[..., 0] if np.ndim(b) == 3 else b.ravel())

    return rhs


def test_states_agree_with_numpy_solve_on_1000_random_states_of_a_pendulum_on_a_cart():
    M, F, states, constants = pendulum(3)
    rhs = symcompile.ode_function(M, F, states, constants)
    assert rhs.unit_rows == 4  # the kinematic rows q' = u of mass_matrix_full are solved directly
    rng = np.random.default_rng(7)
    Y, p = random_states(states, 1000, rng), rng.uniform(0.5, 1.5, len(constants))
    f = symcompile.compile([*states, *constants], [M, F])
    m, b = f(*Y, *p)  # (1000, n, n), (1000, n, 1)
    reference = np.linalg.solve(m, b)[..., 0].T
    ours = np.stack([rhs(0.0, Y[:, k], p) for k in range(Y.shape[1])], axis=1)
    scale = np.abs(reference).max(axis=0)
    assert np.all(np.abs(ours - reference).max(axis=0) <= 1e-10 * scale)
    assert np.array_equal(rhs(0.0, Y, p), ours)  # vectorized: the same C per column, the same bits


def test_a_lagranges_method_system_with_derivative_speeds():
    q, qd = dynamicsymbols("q"), dynamicsymbols("q", 1)
    m, g, length = sp.symbols("m g l")
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)
    A = N.orientnew("A", "Axis", [q, N.z])
    P = O.locatenew("P", length * A.x)
    P.v2pt_theory(O, N, A)
    L = sum(Particle("Pa", P, m).kinetic_energy(N) for _ in [0]) + m * g * length * sp.cos(q)
    lm = LagrangesMethod(L, [q], frame=N)
    lm.form_lagranges_equations()
    rhs = symcompile.ode_function(lm.mass_matrix_full, lm.forcing_full, [q, qd], [m, g, length])
    y, p = np.array([0.3, -0.7]), np.array([2.0, 9.81, 1.5])
    assert np.allclose(rhs(0.0, y, p), [-0.7, -9.81 / 1.5 * np.sin(0.3)], rtol=1e-14, atol=0)


def test_solve_ivp_rk45_agrees_with_a_numpy_solve_rhs():
    M, F, states, constants = pendulum(2)
    rhs = symcompile.ode_function(M, F, states, constants)
    reference = numpy_rhs(M, F, states, constants)
    rng = np.random.default_rng(3)
    y0, p = random_states(states, 1, rng)[:, 0] * 0.3, rng.uniform(0.5, 1.5, len(constants))
    times = np.linspace(0, 2, 21)
    runs = [integrate.solve_ivp(fun, (0, 2), y0, method="RK45", t_eval=times, args=(p,), rtol=1e-10, atol=1e-10)
            for fun in (rhs, reference)]
    assert all(r.success for r in runs)
    assert np.abs(runs[0].y - runs[1].y).max() <= 1e-7 * np.abs(runs[1].y).max()


def test_implicit_solvers_take_the_vectorized_rhs_and_its_jacobian():
    M, F, states, constants = pendulum(1)
    rhs = symcompile.ode_function(M, F, states, constants, jac=True)
    y0, p = np.array([0.0, 0.4, 0.0, 0.0]), np.array([9.81, 1.0, 1.0, 0.5])
    opts = dict(t_span=(0, 1), y0=y0, args=(p,), rtol=1e-9, atol=1e-9, t_eval=[1.0])
    explicit = integrate.solve_ivp(rhs, method="RK45", **opts)
    seen = {"jac": 0, "columns": 0}

    def jac(t, y, p):
        seen["jac"] += 1
        return rhs.jac(t, y, p)

    def columns(t, y, p):
        seen["columns"] = max(seen["columns"], y.shape[1] if y.ndim == 2 else 0)
        return rhs(t, y, p)

    with_jac = integrate.solve_ivp(rhs, method="Radau", jac=jac, **opts)
    vectorized = integrate.solve_ivp(columns, method="BDF", vectorized=True, **opts)
    assert explicit.success and with_jac.success and vectorized.success
    assert seen["jac"] > 0 and seen["columns"] == len(y0)  # the Jacobian was called; differences took (n, n)
    for run in (with_jac, vectorized):
        assert np.abs(run.y - explicit.y).max() <= 1e-6


def test_the_jacobian_agrees_with_sympys_symbolic_jacobian_of_the_solution():
    M, F, states, constants = pendulum(1)
    rhs = symcompile.ode_function(M, F, states, constants, jac=True)
    ydot = M.LUsolve(F)
    exact = sp.lambdify([*states, *constants], ydot.jacobian(states))
    rng = np.random.default_rng(11)
    for y in random_states(states, 20, rng).T:
        p = rng.uniform(0.5, 1.5, len(constants))
        want = np.asarray(exact(*y, *p), dtype=float)
        assert np.abs(rhs.jac(0.0, y, p) - want).max() <= 1e-8 * np.abs(want).max()


def test_the_jacobian_of_a_larger_model_agrees_with_central_differences():
    M, F, states, constants = pendulum(3)
    rhs = symcompile.ode_function(M, F, states, constants, jac=True)
    rng = np.random.default_rng(5)
    y, p = random_states(states, 1, rng)[:, 0], rng.uniform(0.5, 1.5, len(constants))
    h = 1e-6
    differences = np.stack([(rhs(0, y + h * e, p) - rhs(0, y - h * e, p)) / (2 * h) for e in np.eye(len(y))], 1)
    J = rhs.jac(0.0, y, p)
    assert J.shape == (len(y), len(y))
    assert np.abs(J - differences).max() <= 1e-6 * np.abs(differences).max()
    # the identity rows q' = u: exactly [0 I]
    assert np.array_equal(J[:4], np.hstack([np.zeros((4, 4)), np.eye(4)]))


# --- singular and non-finite states ------------------------------------------------------
x, v = dynamicsymbols("x v")
s = sp.Symbol("s")


def two_states(M, F):
    return symcompile.ode_function(sp.Matrix(M), sp.Matrix(F), [x, v], [s])


def test_a_singular_mass_matrix_names_the_time_and_the_state():
    rhs = two_states([[1, 1], [1, 1 + x]], [v, 1])
    with pytest.raises(ValueError, match=r"at t = 0\.25, y = \[x\(t\)=0\.0, v\(t\)=2\.0\]: M is singular: pivot 2 "):
        rhs(0.25, np.array([0.0, 2.0]), 1.0)  # an exactly zero pivot


def test_singular_is_a_pivot_at_the_rounding_level_of_its_row():
    """The rule: |pivot| <= m·2⁻⁵²·(the largest entry of its row of M).  numpy solves the first matrix
    without complaint and returns huge numbers; here it is singular.  Rows of very different scales
    (each equation in its own units) are not."""
    for scale in (1.0, 1e-30, 1e30):
        rhs = two_states([[1, 1], [scale, scale * (1 + x)]], [v, scale])
        m = np.array([[1, 1], [scale, scale * (1 + 3e-16)]])
        assert np.all(np.isfinite(np.linalg.solve(m, [2.0, scale])))  # numpy: garbage, no error
        with pytest.raises(ValueError, match="M is singular: pivot 2"):
            rhs(0.0, np.array([3e-16, 2.0]), 1.0)  # a pivot of 2.2e-16·scale
        y = np.array([1e-14, 2.0])  # a pivot ~1e-14·scale: not singular, and numpy's answer
        want = np.linalg.solve([[1, 1], [scale, scale * (1 + 1e-14)]], [2.0, scale])
        assert np.allclose(rhs(0.0, y, 1.0), want, rtol=1e-12, atol=0)
    rows = two_states([[1e9, 1e9 * x], [0, 1e-9 * (1 + x)]], [v, 1])  # 18 orders of magnitude between the rows
    assert np.allclose(rows(0.0, np.array([0.0, 3.0]), 1.0), [3e-9, 1e9], rtol=1e-15)


@pytest.mark.parametrize("M, F, y, what", [
    ([[1, 1], [1, sp.log(x)]], [v, 1], [-1.0, 0.0], r"M\[1, 1\] is nan: not finite"),
    ([[1, 1], [1, 2]], [1 / x, v], [0.0, 1.0], r"F\[0\] is inf: not finite"),
    ([[1, 0], [0, 1]], [1 / x, v], [0.0, 1.0], r"F\[0\] is inf \(ẏ\[0\] = F\[0\]/M\[0, 0\]\): not finite"),
    ([[x, 0], [0, 1]], [1e10, v], [1e-300, 1.0], r"ẏ\[0\] is inf: the solve overflowed"),
])
def test_a_non_finite_mass_matrix_forcing_or_solution_raises(M, F, y, what):
    with pytest.raises(ValueError, match=r"at t = 1\.5, y = \[x\(t\)=.*\]: " + what):
        two_states(M, F)(1.5, np.array(y), 1.0)


def test_the_failing_column_of_a_vectorized_call_is_named():
    rhs = two_states([[1, 1], [1, 1 + x]], [v, 1])
    Y = np.array([[0.5, 0.25, 0.0, 1.0], [1.0, 1.0, 7.0, 1.0]])
    with pytest.raises(ValueError, match=r"\(column 2 of y\), y = \[x\(t\)=0\.0, v\(t\)=7\.0\]: M is singular"):
        rhs(0.0, Y, 1.0)


# --- inputs: the time, specified inputs, constants in every form ------------------------------
def test_the_time_and_a_specified_input_are_inputs_of_the_kernel():
    f = dynamicsymbols("f")
    rhs = symcompile.ode_function(sp.Matrix([[1, 0], [0, 2 + sp.cos(x)]]), sp.Matrix([v, sp.sin(T) * s + f]),
                                  [x, v], [s, f])
    got = rhs(0.7, np.array([0.3, 1.0]), 2.0, 0.5)
    assert np.allclose(got, [1.0, (np.sin(0.7) * 2.0 + 0.5) / (2 + np.cos(0.3))], rtol=1e-15, atol=0)


def test_symbol_states_with_the_time_named_by_time():
    a, b, tau = sp.symbols("a b tau")
    M, F = sp.Matrix([[1, 0], [0, 1 + a**2]]), sp.Matrix([b, sp.cos(tau)])
    with pytest.raises(CompileError, match=r"F: the free symbol tau is neither .* pass time="):
        symcompile.ode_function(M, F, [a, b])
    rhs = symcompile.ode_function(M, F, [a, b], time=tau)
    assert np.allclose(rhs(2.0, [0.5, 3.0]), [3.0, np.cos(2.0) / 1.25], rtol=1e-15, atol=0)


def test_constants_are_taken_as_numbers_one_sequence_or_a_mapping():
    M, F, states, constants = pendulum(1)
    rhs = symcompile.ode_function(M, F, states, constants)
    y, p = np.array([0.1, 0.2, 0.3, 0.4]), np.array([9.81, 1.0, 1.0, 0.5])
    want = rhs(0.0, y, p)
    for got in (rhs(0.0, y, *p), rhs(0.0, y, list(p)), rhs(0.0, y, tuple(map(float, p))),
                rhs(0, y.tolist(), dict(zip(constants, p))), rhs(np.float32(0), y, p), rhs(0.0, y[::-1][::-1], p),
                rhs(0.0, np.vstack([y, y])[0], p), rhs(0.0, y, np.vstack([p, p])[:, 0:4][0])):
        assert np.array_equal(got, want)
    y32 = y.astype(np.float32)  # other dtypes: as their float64 values
    assert np.array_equal(rhs(0.0, y32, p.astype(np.float32)), rhs(0.0, y32.astype(float), p.astype(np.float32) * 1.0))
    assert np.array_equal(rhs(0.0, np.array([0, 0, 0, 0]), [10, 1, 1, 1]), rhs(0.0, np.zeros(4), [10.0, 1, 1, 1]))


def test_an_ode_function_pickles_as_its_system():
    import pickle

    rhs = symcompile.ode_function(sp.Matrix([[1, 0], [0, 2 + sp.cos(x)]]), sp.Matrix([v, -s * sp.sin(x)]), [x, v],
                                  [s], jac=True)
    again = pickle.loads(pickle.dumps(rhs))
    y = np.array([0.3, 0.1])
    assert np.array_equal(again(0.0, y, 2.0), rhs(0.0, y, 2.0)) and np.array_equal(again.jac(0, y, 2.0),
                                                                                     rhs.jac(0, y, 2.0))


def test_a_general_mass_matrix_without_unit_rows_and_a_permuted_unit_row():
    rng = np.random.default_rng(2)
    dense = sp.Matrix([[2 + sp.cos(x), x * v / 3, 1], [sp.sin(v), 3 + x**2, v], [1, x, 4]])
    permuted = sp.Matrix([[sp.Float(0.0), 2, 0], [1, x, v], [x, 1, 5]])  # a Float zero is a zero too
    w = dynamicsymbols("w")
    for M in (dense, permuted):
        rhs = symcompile.ode_function(M, sp.Matrix([v * w, x + s, sp.exp(-x * w)]), [x, v, w], [s])
        assert rhs.unit_rows == (M is permuted)
        f = symcompile.compile([x, v, w, s], [M, sp.Matrix([v * w, x + s, sp.exp(-x * w)])])
        for y in rng.uniform(-1, 1, (50, 3)):
            m, b = f(*y, 0.5)
            want = np.linalg.solve(m, b).ravel()
            assert np.abs(rhs(0.0, y, 0.5) - want).max() <= 1e-13 * np.abs(want).max()


# --- refusals ------------------------------------------------------------------------------
@pytest.mark.parametrize("args, match", [
    ((sp.Matrix([[1, 0, 0], [0, 1, 0]]), sp.Matrix([v, 1]), [x, v], [s]), r"M: must be square; got shape \(2, 3\)"),
    ((sp.eye(3), sp.Matrix([v, 1, 2]), [x, v], [s]), r"M: must be 2×2, one row and column per state"),
    ((sp.eye(2), sp.Matrix([v, 1, 2]), [x, v], [s]), r"F: must be a column of 2 entries, one per state; got shape"),
    ((sp.eye(2), sp.Matrix([[v, 1]]), [x, v], [s]), r"F: must be a column of 2 entries.*\(1, 2\)"),
    ((sp.eye(2), sp.Matrix([v, 1]), [x**2, v], [s]), r"states\[0\]: must be a dynamicsymbol such as q\(t\)"),
    ((sp.eye(2), sp.Matrix([v, 1]), [x, x], [s]), r"states\[1\]: x\(t\) appears twice"),
    ((sp.eye(2), sp.Matrix([v, 1]), [x, v], [x]), r"constants\[0\]: x\(t\) appears twice \(also as states\[0\]\)"),
    ((sp.eye(2), sp.Matrix([v, 1]), [x, v], [2]), r"constants\[0\]: must be a Symbol"),
    ((sp.eye(2), sp.Matrix([v, s]), [x, v], []), r"F: the free symbol s is neither a state, a constant nor the time"),
    ((sp.eye(2), sp.Matrix([v, x.diff(T)]), [x, v], [s]), r"F: Derivative\(x\(t\), t\) is neither a state"),
    ((sp.eye(2), sp.Matrix([v, dynamicsymbols("g")]), [x, v], [s]), r"F: g\(t\) is neither a state nor a constant"),
    ((sp.eye(2), sp.Matrix([v, 1]), "xv", [s]), r"states: must be a sequence"),
    (("M", sp.Matrix([v, 1]), [x, v], [s]), r"M: must be a square sympy Matrix"),
    ((sp.eye(2), sp.Matrix([v, 1]), [x, sp.Function("h")(T, s)], [s]), r"states\[1\]: must be a dynamicsymbol"),
])
def test_a_malformed_system_is_a_compile_error_naming_the_parameter(args, match):
    with pytest.raises(CompileError, match=match):
        symcompile.ode_function(*args)


def test_a_bad_call_is_a_value_error_naming_the_parameter():
    rhs = symcompile.ode_function(sp.eye(2), sp.Matrix([v, s * x]), [x, v], [s], jac=True)
    y = np.array([1.0, 2.0])
    bad = [
        ((0.0, np.ones(3), 1.0), r"y: must have shape \(2,\) or \(2, k\), one row per state \(x\(t\), v\(t\)\); "
                                 r"got shape \(3,\)"),
        ((0.0, np.ones((2, 2, 2)), 1.0), r"y: must have shape .*got shape \(2, 2, 2\)"),
        ((0.0, y + 1j, 1.0), r"y: must be real numbers"),
        ((0.0, y, 1.0, 2.0), r"constants: takes 1 values \(s\), as 1 numbers.*got 2 values"),
        ((0.0, y), r"constants: takes 1 values .*got 0 values"),
        ((0.0, y, {sp.Symbol("r"): 1.0}), r"constants: a mapping must give exactly the constants \(s\); missing s; "
                                          r"not constants: r"),
        ((np.zeros(2), y, 1.0), r"t: must be one real number \(the time\), got shape \(2,\)"),
        (("now", y, 1.0), r"t: must be real numbers"),
    ]
    for args, match in bad:
        with pytest.raises(ValueError, match=match):
            rhs(*args)
    with pytest.raises(ValueError, match=r"y: must have shape \(2,\), one row per state"):
        rhs.jac(0.0, np.ones((2, 3)), 1.0)
    with pytest.raises(ValueError, match="jac: must be True or False"):
        symcompile.ode_function(sp.eye(2), sp.Matrix([v, 1]), [x, v], [], jac="yes")
    assert symcompile.ode_function(sp.eye(2), sp.Matrix([v, 1]), [x, v]).jac is None  # solve_ivp differences
