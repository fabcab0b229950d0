"""`f.export_c(directory, name)`: the files build as strict C99 against libm alone, into a program and a shared
library, and give the Python call's values; what cannot stand alone is refused by name; the text is deterministic.

Bits: the export is the kernel of the one-state call (every input a per-call scalar) printed by the same
scalar printer, so its values are compared with the one-state call (`f(*floats)`: scalar libm) for equality
of bits.  An array call runs the element loop's SIMD code, whose sin, exp, … are libmvec's (within 4 ulp of
libm): it is compared to 1e-15 relative to each output's scale instead.
"""

from __future__ import annotations

import ctypes
import functools
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics.models import n_link_pendulum_on_cart
from sympy.utilities.lambdify import implemented_function

import symcompile
from symcompile import CompileError

CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")
STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror"]
x, y, z = sp.symbols("x y z")

# reads n and n points of N_IN doubles (C99 hex floats, exact), prints the batch function's outputs, one point per
# line, and fails if the one-point function differs from the batch function in any bit
PROGRAM = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "NAME.h"

int main(void)
{
    long n;
    if (scanf("%ld", &n) != 1) return 2;
    double *in = malloc((size_t)(n * MACRO_N_IN + 1) * sizeof(double));
    double *out = malloc((size_t)(n * MACRO_N_OUT + 1) * sizeof(double));
    double one[MACRO_N_OUT + 1];
    for (long k = 0; k < n * MACRO_N_IN; ++k)
        if (scanf("%la", &in[k]) != 1) return 3;
    NAME_batch(n, in, out);
    for (long i = 0; i < n; ++i) {
        NAME(in + i * MACRO_N_IN, one);
        if (memcmp(one, out + i * MACRO_N_OUT, sizeof(double) * MACRO_N_OUT) != 0) return 4;
        for (int k = 0; k < MACRO_N_OUT; ++k) printf(k ? " %a" : "%a", out[i * MACRO_N_OUT + k]);
        printf("\n");
    }
    free(in);
    free(out);
    return 0;
}
"""


def _run(*cmd: str | Path) -> str:
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    assert done.returncode == 0, f"{' '.join(map(str, cmd))}: {done.returncode}\n{done.stderr}"
    return done.stdout


def build_program(folder: Path, name: str) -> Path:
    """The exported .c compiled strictly, linked with a test program and -lm only."""
    (folder / f"{name}_main.c").write_text(PROGRAM.replace("MACRO", name.upper()).replace("NAME", name))
    _run(CC, *STRICT, "-c", folder / f"{name}.c", "-o", folder / f"{name}.o")
    _run(CC, "-std=c99", "-O2", "-c", folder / f"{name}_main.c", "-o", folder / f"{name}_main.o")
    _run(CC, folder / f"{name}_main.o", folder / f"{name}.o", "-o", folder / name, "-lm")
    return folder / name


def run_program(program: Path, points: np.ndarray) -> np.ndarray:
    text = f"{len(points)}\n" + "\n".join(" ".join(float(v).hex() for v in p) for p in points) + "\n"
    done = subprocess.run([str(program)], input=text, capture_output=True, text=True)
    assert done.returncode == 0, f"the program failed ({done.returncode}: 4 is batch ≠ one point)\n{done.stderr}"
    return np.array([[float.fromhex(v) for v in line.split()] for line in done.stdout.splitlines()])


def build_library(folder: Path, name: str) -> ctypes.CDLL:
    lib = folder / f"lib{name}.so"
    _run(CC, *STRICT, "-fPIC", "-shared", folder / f"{name}.c", "-o", lib, "-lm")
    return ctypes.CDLL(str(lib))


def flat_result(result: object) -> np.ndarray:
    """A Python call's result (nested lists, tuples, arrays, numpy scalars) as one row, in order."""
    if isinstance(result, (list, tuple)):
        return np.concatenate([flat_result(r) for r in result]) if result else np.empty(0)
    return np.asarray(result, dtype=float).ravel()


def one_state_rows(f, points: np.ndarray, unflatten=lambda row: [float(v) for v in row]) -> np.ndarray:
    """The one-state call at every point (plain Python floats: scalar libm)."""
    return np.array([flat_result(f(*unflatten(p))) for p in points])


def assert_same_bits(a: np.ndarray, b: np.ndarray) -> None:
    assert a.shape == b.shape
    assert np.array_equal(a.view(np.int64), b.view(np.int64)), np.argwhere(a.view(np.int64) != b.view(np.int64))[:5]


def assert_close_per_output(a: np.ndarray, b: np.ndarray, rel: float = 1e-15) -> float:
    """|a − b| ≤ rel · each output's scale (its largest |value| over the points); the largest ratio."""
    scale = np.maximum(np.nanmax(np.abs(b), axis=0), np.finfo(float).tiny)
    err = np.nanmax(np.abs(a - b), axis=0) / scale
    assert np.all(np.isnan(a) == np.isnan(b))
    assert np.all(err <= rel), (err.max(), np.argmax(err))
    return float(err.max())


MIXED = [sp.sin(x) * y + sp.pi / 2 + sp.Abs(z) ** 3 / 7, sp.Matrix([[x * y, sp.exp(x) / sp.pi],
         [sp.Piecewise((sp.log(y), y > 0), (sp.floor(x), True)), sp.Max(x, y) + sp.sqrt(2) / 2]]),
         sp.atan2(y, x) + x ** -3 + sp.loggamma(z + 4), x > y]


@functools.cache
def mixed():
    return symcompile.compile([x, [y, z]], MIXED)


def test_the_program_gives_the_one_state_calls_bits_and_a_truth_value_as_one_or_zero(tmp_path):
    f = mixed()
    paths = f.export_c(tmp_path, "mixed")
    assert paths == (tmp_path / "mixed.h", tmp_path / "mixed.c")
    rng = np.random.default_rng(0)
    points = rng.uniform(-3, 3, (303, 3))  # 75 blocks of 4 points, then 3 by the one-point function
    points[:3] = [[0.0, 0.0, 0.0], [np.nan, 1.0, 2.0], [np.inf, -np.inf, 1.0]]
    got = run_program(build_program(tmp_path, "mixed"), points)
    expected = one_state_rows(f, points, lambda p: [float(p[0]), [float(p[1]), float(p[2])]])
    assert_same_bits(got, expected)
    assert set(got[:, -1]) == {0.0, 1.0}  # x > y as a double
    # the array call's SIMD loop (libmvec) agrees to 1e-15 of each output's scale
    arrays = flat_result(f(points[3:, 0], [points[3:, 1], points[3:, 2]]))
    by_output = np.concatenate([a.reshape(len(points) - 3, -1) for a in _split(arrays, f, len(points) - 3)], axis=1)
    assert_close_per_output(got[3:], by_output)


def _split(flat: np.ndarray, f, n: int) -> list[np.ndarray]:
    """A flattened array call's result back into its outputs (each n × its size)."""
    sizes = [int(np.prod(s)) for s, _ in f._output_shapes(())]
    parts, at = [], 0
    for size in sizes:
        parts.append(flat[at:at + n * size].reshape(n, size))
        at += n * size
    return parts


def test_the_shared_library_through_ctypes_gives_the_one_state_calls_bits(tmp_path):
    f = symcompile.compile([x, y], [sp.sin(x) * sp.cos(y) + x ** 9, sp.Matrix([[x / 3, sp.tanh(y)]])])
    f.export_c(tmp_path, "pair")
    lib = build_library(tmp_path, "pair")
    points = np.random.default_rng(1).uniform(-2, 2, (1001, 2))
    out = np.empty((1001, 3))
    as_doubles = ctypes.POINTER(ctypes.c_double)
    lib.pair_batch.argtypes = [ctypes.c_int64, as_doubles, as_doubles]
    lib.pair.argtypes = [as_doubles, as_doubles]
    lib.pair_batch(1001, points.ctypes.data_as(as_doubles), out.ctypes.data_as(as_doubles))
    assert_same_bits(out, one_state_rows(f, points))
    one = np.empty(3)
    lib.pair(points[7].ctypes.data_as(as_doubles), one.ctypes.data_as(as_doubles))
    assert_same_bits(one, out[7])


def test_derivatives_and_hessians_follow_the_values_in_the_calls_order(tmp_path):
    f = symcompile.compile([x, y, z], [x ** 2 * sp.sin(y) * z, sp.Matrix([[sp.exp(x * y), sp.atan(z / y)]])],
                           wrt=[x, y], order=2)
    f.export_c(tmp_path, "hess")
    header = (tmp_path / "hess.h").read_text()
    assert "#define HESS_N_OUT 21" in header  # 3 values, 3 × 2 jacobians, 3 × 2 × 2 Hessians
    assert "Hessian of output 1, shape (1, 2, 2, 2)" in header and "wrt = (x, y)" in header
    points = np.random.default_rng(2).uniform(0.5, 2, (202, 3))
    got = run_program(build_program(tmp_path, "hess"), points)
    assert_same_bits(got, one_state_rows(f, points))
    values, jac, hess = f(*points.T)
    assert np.allclose(got[:, 3:5], jac[0])
    assert np.allclose(got[:, 9:13], hess[0].reshape(202, 4))


@functools.cache
def pendulum3():
    kane = n_link_pendulum_on_cart(3, cart_force=False, joint_torques=False)
    M, F = kane.mass_matrix_full, kane.forcing_full
    states = [*kane.q, *kane.u]
    constants = sorted((M.free_symbols | F.free_symbols) - {sp.Symbol("t")}, key=str)
    return symcompile.compile([states, constants], [M, F]), len(states), len(constants)


def test_a_three_link_pendulums_mass_matrix_and_forcing(tmp_path):
    f, n_states, n_constants = pendulum3()
    f.export_c(tmp_path, "pendulum")
    header = (tmp_path / "pendulum.h").read_text()
    assert f"#define PENDULUM_N_IN {n_states + n_constants}" in header
    assert f"#define PENDULUM_N_OUT {n_states * n_states + n_states}" in header
    # the dynamicsymbols as the call takes them
    assert "args[0]: a sequence of 8 (q0(t), q1(t), q2(t), q3(t), u0(t), u1(t), u2(t), u3(t)): in[0..7]" in header
    rng = np.random.default_rng(3)
    points = np.hstack([rng.uniform(-np.pi, np.pi, (200, n_states)), rng.uniform(0.5, 1.5, (200, n_constants))])
    got = run_program(build_program(tmp_path, "pendulum"), points)
    assert_same_bits(got, one_state_rows(f, points, lambda p: [list(p[:n_states]), list(p[n_states:])]))
    M, F = f(list(points[:, :n_states].T), list(points[:, n_states:].T))
    assert_close_per_output(got, np.hstack([M.reshape(200, -1), F.reshape(200, -1)]))


FLAVOURS = [["-O2"], ["-O2", "-fno-tree-vectorize"], ["-O2", "-march=native", "-ffp-contract=off"]]


@pytest.mark.parametrize("flags", FLAVOURS, ids=" ".join)
def test_the_batch_function_gives_the_one_point_bits_in_every_build(tmp_path, flags):
    """Blocks of 4 points in vector loops and the n % 4 tail: the one-point function's bits, any n, any flags."""
    f, n_states, n_constants = pendulum3()
    f.export_c(tmp_path, "pendulum")
    program = tmp_path / "pendulum"
    (tmp_path / "main.c").write_text(PROGRAM.replace("MACRO", "PENDULUM").replace("NAME", "pendulum"))
    _run(CC, "-std=c99", *flags, "-Wall", "-Wextra", "-pedantic", "-Werror", tmp_path / "pendulum.c",
         tmp_path / "main.c", "-o", program, "-lm")
    rng = np.random.default_rng(4)
    points = np.hstack([rng.uniform(-np.pi, np.pi, (11, n_states)), rng.uniform(0.5, 1.5, (11, n_constants))])
    expected = one_state_rows(f, points, lambda p: [list(p[:n_states]), list(p[n_states:])])
    for n in (0, 1, 3, 4, 5, 8, 11):  # the program fails (4) where the batch function differs from the one-point
        got = run_program(program, points[:n])
        if n:
            assert_same_bits(got, expected[:n])


def test_gcc_vectorises_the_blocks_arithmetic_at_plain_O2(tmp_path):
    """The point of the block: at -O2 with no -march, GCC (12 and later) turns its arithmetic loops into SSE2."""
    version = _run(CC, "--version")
    if "Free Software Foundation" not in version or int(_run(CC, "-dumpversion").split(".")[0]) < 12:
        pytest.skip("GCC 12 or later (-O2 vectorises with the very-cheap cost model)")
    pendulum3()[0].export_c(tmp_path, "pendulum")
    report = subprocess.run([CC, "-std=c99", "-O2", "-fopt-info-vec-optimized", "-c", str(tmp_path / "pendulum.c"),
                             "-o", str(tmp_path / "pendulum.o")], capture_output=True, text=True, check=True).stderr
    text = (tmp_path / "pendulum.c").read_text().splitlines()
    loops = [n + 1 for n, line in enumerate(text) if "arithmetic, a loop -O2 vectorises" in line]
    vectorised = {int(m) for m in re.findall(r"pendulum\.c:(\d+):\d+: optimized: loop vectorized", report)}
    assert loops and all(n + 1 in vectorised for n in loops), (loops, sorted(vectorised))


def test_no_python_cffi_or_runtime_symbol_is_referenced(tmp_path):
    f = mixed()
    f.export_c(tmp_path, "mixed")
    text = (tmp_path / "mixed.c").read_text() + (tmp_path / "mixed.h").read_text()
    assert not re.search(r"\bc?_?Py[A-Z_]", text)  # CPython's API (PyObject, _Py…)
    for marker in ("Python.h", "cffi", "ffi_", "symc_run", "symc_info", "symc_point", "symc_scipy", "symc_sp_",
                   "__attribute__", "vector_size", "__builtin"):
        assert marker not in text, marker
    _run(CC, *STRICT, "-c", tmp_path / "mixed.c", "-o", tmp_path / "mixed.o")
    undefined = set(_run("nm", "-u", tmp_path / "mixed.o").split()) - {"U"}
    libm = _run(CC, "-print-file-name=libm.so.6").strip()
    if not os.path.isabs(libm):
        pytest.skip("libm.so.6 not found")
    exported = {s.split("@")[0] for s in _run("nm", "-D", "--defined-only", libm).split()[2::3]}
    assert undefined and undefined <= exported, undefined - exported
    defined = {line.split()[-1] for line in _run("nm", "--defined-only", "-g", tmp_path / "mixed.o").splitlines()}
    assert defined == {"mixed", "mixed_batch"}


def test_refused_what_cannot_stand_alone(tmp_path):
    with pytest.raises(CompileError, match="complex values .* real numbers"):
        symcompile.compile([x, y], x + sp.I * y).export_c(tmp_path, "c")
    pytest.importorskip("scipy.special")
    with pytest.raises(CompileError, match=r"scipy\.special\.jv \(from besselj\).*libm only"):
        symcompile.compile([x, y], sp.besselj(y, x) + 1).export_c(tmp_path, "b")
    with pytest.raises(CompileError, match=r"scipy\.special\.psi \(from the derivatives \(wrt=\)\)"):
        symcompile.compile([x], sp.gamma(x), wrt=[x]).export_c(tmp_path, "g")
    twice = implemented_function("twice", lambda v: 2 * v)
    with pytest.raises(CompileError, match="implemented_function twice.*Python"):
        symcompile.compile([x], twice(x) + 1).export_c(tmp_path, "i")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name, rule", [("1f", "C identifier"), ("f-g", "C identifier"), ("", "C identifier"),
                                        ("int", "keyword"), ("__f", "reserves"), ("_F", "reserves"),
                                        ("symc_f", "prefix"), ("sin", "calls")])
def test_a_name_must_be_a_c_identifier_the_file_may_define(tmp_path, name, rule):
    with pytest.raises(ValueError, match=f"name: .*{rule}"):
        symcompile.compile([x], sp.sin(x)).export_c(tmp_path, name)
    assert list(tmp_path.iterdir()) == []


def test_the_directory_must_exist(tmp_path):
    with pytest.raises(ValueError, match="directory: .*not an existing directory"):
        symcompile.compile([x], x + 1).export_c(tmp_path / "missing", "f")
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="directory: "):
        symcompile.compile([x], x + 1).export_c(tmp_path / "file", "f")


def test_no_arguments_and_constant_outputs_build_without_warnings(tmp_path):
    f = symcompile.compile([], [sp.Integer(5), sp.pi / 2])
    f.export_c(tmp_path, "konst")
    got = run_program(build_program(tmp_path, "konst"), np.empty((2, 0)))
    assert_same_bits(got, np.array([[5.0, np.pi / 2]] * 2))


SCRIPT = """
import sys, sympy as sp, symcompile
x, y, z = sp.symbols("x y z")
exec(sys.argv[2])
symcompile.compile([x, [y, z]], MIXED).export_c(sys.argv[1], "mixed")
"""


def test_the_same_function_gives_byte_identical_files_in_another_process(tmp_path):
    (tmp_path / "here").mkdir()
    (tmp_path / "there").mkdir()
    mixed().export_c(tmp_path / "here", "mixed")
    mixed().export_c(tmp_path / "here", "mixed")  # rewritten in place: the temporary files are gone
    assert sorted(p.name for p in (tmp_path / "here").iterdir()) == ["mixed.c", "mixed.h"]
    source = Path(__file__).read_text()
    mixed_text = source[source.index("MIXED = "):source.index("\n\n\n@functools.cache\ndef mixed")]
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path / "there"), mixed_text], check=True, env=env)
    for name in ("mixed.h", "mixed.c"):
        assert (tmp_path / "here" / name).read_bytes() == (tmp_path / "there" / name).read_bytes()


def test_carried_functions_are_exported_and_scipy_inside_a_loop_is_refused(tmp_path):
    """A user's C function and a Sum's loop are in the exported C; a summand calling scipy is refused."""
    from symcompile import c_function, compile

    x, n, k = sp.symbols("x n k")
    sq = c_function("sq", "static inline double sq(double x) { return x * x; }")
    f = compile([x, n], [sp.Sum(x**k / (k + 1), (k, 0, n)), sq(x)])
    f.export_c(tmp_path, "carried")
    lib = tmp_path / "libcarried.so"
    subprocess.run(["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", "-shared", "-fPIC",
                    str(tmp_path / "carried.c"), "-o", str(lib), "-lm"], check=True)
    c = ctypes.CDLL(str(lib))
    i, o = (ctypes.c_double * 2)(0.5, 6.0), (ctypes.c_double * 2)()
    c.carried(i, o)
    assert list(o) == [float(v) for v in f(0.5, 6.0)]
    with pytest.raises(CompileError, match="scipy.special's loops .* inside a Sum's loop"):
        compile([x, n], sp.Sum(x**k / sp.factorial(k), (k, 0, n))).export_c(tmp_path, "series")


def test_a_float32_export_gives_the_float32_one_state_calls_bits(tmp_path):
    """`dtype=np.float32`: float in, float out, the float32 kernel's statements (sinf, float literals), so
    the bits of the one-state call on numpy float32 numbers (issue 25 item 2's float32 variant)."""
    f = symcompile.compile([x, y, z], [sp.sin(x) * y + sp.pi / 2 + sp.Abs(z) ** 3 / 7, sp.Matrix(
        [[x * y, sp.exp(x) / sp.pi], [sp.Piecewise((sp.log(y), y > 0), (sp.floor(x), True)), sp.loggamma(z + 4)]]),
        sp.atan2(y, x) + x ** -3, x > y])
    h, c = f.export_c(tmp_path, "single", dtype=np.float32)
    assert "const float *in, float *out" in h.read_text() and "sinf(" in c.read_text()
    assert "double" not in c.read_text().replace("double in", "")  # no double arithmetic anywhere
    lib = build_library(tmp_path, "single")
    points = np.random.default_rng(3).uniform(-2, 2, (203, 3)).astype(np.float32)
    as_floats = ctypes.POINTER(ctypes.c_float)
    lib.single_batch.argtypes = [ctypes.c_int64, as_floats, as_floats]
    lib.single.argtypes = [as_floats, as_floats]
    out = np.empty((203, 7), np.float32)  # 1 + 4 + 1 + 1 values per point
    lib.single_batch(203, points.ctypes.data_as(as_floats), out.ctypes.data_as(as_floats))
    want = np.array([np.concatenate([np.asarray(r, np.float32).ravel() for r in f(*p)]) for p in points])
    assert all(np.asarray(r).dtype in (np.float32, np.bool_) for r in f(*points[0]))  # the float32 call
    assert np.array_equal(out.view(np.int32), want.view(np.int32))
    one = np.empty(7, np.float32)
    lib.single(points[7].ctypes.data_as(as_floats), one.ctypes.data_as(as_floats))
    assert np.array_equal(one.view(np.int32), out[7].view(np.int32))
    with pytest.raises(ValueError, match="dtype: must be None, numpy.float64 or numpy.float32"):
        f.export_c(tmp_path, "half", dtype=np.float16)
