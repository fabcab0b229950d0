"""The one-state call in C: Python floats in, numpy arrays out, around a kernel's `symc_point`.

An ODE integrator calls a compiled right-hand side once per state with plain
floats.  In Python, checking and packing 44 floats, a cffi call and wrapping
two result arrays took ~7 µs around a kernel of 0.85 µs (the 10-link
pendulum); this extension does the same work in ~1 µs.  It is hand-written
(not generated), compiled once per machine into the kernel cache by
`jit/build.py::build_extension`, and knows nothing of sympy: a compiled
function hands it a *spec* — the address of its kernel's `symc_point`, the
argument count, the output layout — and the call's tuple of values.  A value
that is not exactly a Python float makes it return NotImplemented, and the
caller takes the general path (which checks, broadcasts and names errors).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from symcompile.jit.build import Library, build_extension

ONE_ARRAY, ARRAYS, SCALARS = 0, 1, 2  # the result: one array; a tuple of arrays; a tuple of numpy scalars

SOURCE = r"""
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <numpy/arrayscalars.h>
#include <string.h>

/* numpy NUMPY_VERSION: the headers this was built against (part of the cache key) */

typedef int (*point_fn)(const char *scalars, double *out);
enum { ONE_ARRAY = 0, ARRAYS = 1, SCALARS = 2, STACK = 1024, MAX_DIMS = 32 };

static PyObject *new_array(PyObject *shape)
{
    npy_intp dims[MAX_DIMS];
    const Py_ssize_t nd = PyTuple_GET_SIZE(shape);
    if (nd > MAX_DIMS) {
        PyErr_SetString(PyExc_ValueError, "point call: more than 32 dimensions");
        return NULL;
    }
    for (Py_ssize_t d = 0; d < nd; ++d)
        dims[d] = (npy_intp)PyLong_AsSsize_t(PyTuple_GET_ITEM(shape, d));
    return PyArray_SimpleNew((int)nd, dims, NPY_DOUBLE);
}

/* call(spec, values), spec = (address of symc_point, number of values, values out, layout, shapes) */
static PyObject *call(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 2 || !PyTuple_CheckExact(args[0]) || !PyTuple_CheckExact(args[1])) {
        PyErr_SetString(PyExc_TypeError, "point call: takes (spec, values), two tuples");
        return NULL;
    }
    PyObject *spec = args[0], *values = args[1];
    const point_fn fn = (point_fn)PyLong_AsVoidPtr(PyTuple_GET_ITEM(spec, 0));
    const Py_ssize_t n = PyLong_AsSsize_t(PyTuple_GET_ITEM(spec, 1));
    const Py_ssize_t total = PyLong_AsSsize_t(PyTuple_GET_ITEM(spec, 2));
    const long layout = PyLong_AsLong(PyTuple_GET_ITEM(spec, 3));
    PyObject *shapes = PyTuple_GET_ITEM(spec, 4);
    if (PyErr_Occurred())
        return NULL;
    if (PyTuple_GET_SIZE(values) != n)
        Py_RETURN_NOTIMPLEMENTED;
    double in_stack[STACK], out_stack[STACK];
    double *in = n <= STACK ? in_stack : PyMem_Malloc((size_t)n * sizeof(double));
    double *out = layout == ONE_ARRAY || total <= STACK ? out_stack : PyMem_Malloc((size_t)total * sizeof(double));
    PyObject *result = NULL;
    if (!in || !out) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t k = 0; k < n; ++k) {
        PyObject *v = PyTuple_GET_ITEM(values, k);
        if (!PyFloat_CheckExact(v)) {
            Py_INCREF(Py_NotImplemented);
            result = Py_NotImplemented;
            goto done;
        }
        in[k] = PyFloat_AS_DOUBLE(v);
    }
    if (layout == ONE_ARRAY) {
        result = new_array(PyTuple_GET_ITEM(shapes, 0));
        if (result && fn((const char *)in, (double *)PyArray_DATA((PyArrayObject *)result))) {
            Py_CLEAR(result);
            PyErr_SetString(PyExc_MemoryError, "the kernel could not allocate its scratch memory");
        }
        goto done;
    }
    if (fn((const char *)in, out)) {
        PyErr_SetString(PyExc_MemoryError, "the kernel could not allocate its scratch memory");
        goto done;
    }
    if (layout == SCALARS) {
        result = PyTuple_New(total);
        for (Py_ssize_t k = 0; result && k < total; ++k) {
            PyObject *s = PyArrayScalar_New(Double);
            if (!s) {
                Py_CLEAR(result);
                break;
            }
            PyArrayScalar_ASSIGN(s, Double, out[k]);
            PyTuple_SET_ITEM(result, k, s);
        }
        goto done;
    }
    const Py_ssize_t parts = PyTuple_GET_SIZE(shapes);
    result = PyTuple_New(parts);
    Py_ssize_t at = 0;
    for (Py_ssize_t k = 0; result && k < parts; ++k) {
        PyObject *a = new_array(PyTuple_GET_ITEM(shapes, k));
        if (!a) {
            Py_CLEAR(result);
            break;
        }
        const npy_intp size = PyArray_SIZE((PyArrayObject *)a);
        memcpy(PyArray_DATA((PyArrayObject *)a), out + at, (size_t)size * sizeof(double));
        at += size;
        PyTuple_SET_ITEM(result, k, a);
    }
done:
    if (in != in_stack)
        PyMem_Free(in);
    if (out != out_stack)
        PyMem_Free(out);
    return result;
}

static PyMethodDef methods[] = {
    {"call", (PyCFunction)(void (*)(void))call, METH_FASTCALL, "call(spec, values): one state through symc_point"},
    {NULL, NULL, 0, NULL},
};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "point_call", NULL, -1, methods};

PyMODINIT_FUNC PyInit_point_call(void)
{
    import_array();
    return PyModule_Create(&module);
}
"""


@functools.cache
def point_call() -> Any:
    """The built extension's `call(spec, values)`."""
    source = SOURCE.replace("NUMPY_VERSION", np.__version__)
    return build_extension("point_call", source, (f"-I{np.get_include()}",)).call


def spec(library: Library, n_args: int, shapes: list[tuple[int, ...]], layout: int) -> tuple:
    """What `call` needs to know of one compiled function: its kernel's address and the result's layout.

    The library stays loaded for the life of the process (`jit/build.py` never
    unloads one), so the address stays valid.
    """
    if layout not in (ONE_ARRAY, ARRAYS, SCALARS) or layout == ONE_ARRAY and len(shapes) != 1:
        raise ValueError(f"layout: {layout} does not describe {len(shapes)} outputs")
    address = int(library.ffi.cast("uintptr_t", library.ffi.addressof(library.lib, "symc_point")))
    total = sum(int(np.prod(s, dtype=np.int64)) for s in shapes)
    return address, n_args, total, layout, tuple(tuple(int(d) for d in s) for s in shapes)
