/* symc_call_arrays: a kernel call's arrays checked (out=: shape, dtype, layout, overlaps) and their
   pointer tables packed, in C (runtime/call_arrays.py says why; Python writes the error messages); and
   the one-state call (point_call.h, runtime/point.py).
   Built with numpy's headers and -DSYMC_NUMPY_VERSION="<numpy.__version__>". */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <numpy/arrayscalars.h>
#include <stdint.h>
#include <stdlib.h>

#ifndef SYMC_NUMPY_VERSION  /* the numpy whose headers this is built against: a flag, so part of the cache key */
#error "build with -DSYMC_NUMPY_VERSION=\"<numpy.__version__>\""
#endif

#include "point_call.h"

/* pointers(arrays, writable): the arrays' data addresses packed as uintptr_t (None: 0), for a kernel's
   pointer tables; each must be a C-contiguous ndarray (and writable when asked) */
static PyObject *pointers(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 2 || !PyTuple_CheckExact(args[0])) {
        PyErr_SetString(PyExc_TypeError, "pointers: takes (tuple of arrays, writable)");
        return NULL;
    }
    const int writable = PyObject_IsTrue(args[1]);
    const Py_ssize_t n = PyTuple_GET_SIZE(args[0]);
    PyObject *table = PyBytes_FromStringAndSize(NULL, n * (Py_ssize_t)sizeof(uintptr_t));
    if (!table)
        return NULL;
    uintptr_t *at = (uintptr_t *)PyBytes_AS_STRING(table);
    for (Py_ssize_t k = 0; k < n; ++k) {
        PyObject *a = PyTuple_GET_ITEM(args[0], k);
        if (a == Py_None) {
            at[k] = 0;
            continue;
        }
        if (!PyArray_Check(a) || !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)a)
                || (writable && !PyArray_ISWRITEABLE((PyArrayObject *)a))) {
            Py_DECREF(table);
            PyErr_Format(PyExc_ValueError, "pointers: item %zd is not a %sC-contiguous array", k,
                         writable ? "writable " : "");
            return NULL;
        }
        at[k] = (uintptr_t)PyArray_DATA((PyArrayObject *)a);
    }
    return table;
}

/* first_unfit(arrays, shapes, kinds): the index of the first item that is not a writable C-contiguous
   array of its shape and dtype (kinds[k]: 0 float64, 1 bool, 2 uint8, 3 float32), or -1 when all fit */
static PyObject *first_unfit(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3 || !PyTuple_CheckExact(args[0]) || !PyTuple_CheckExact(args[1]) || !PyTuple_CheckExact(args[2])
            || PyTuple_GET_SIZE(args[1]) != PyTuple_GET_SIZE(args[0])
            || PyTuple_GET_SIZE(args[2]) != PyTuple_GET_SIZE(args[0])) {
        PyErr_SetString(PyExc_TypeError, "first_unfit: takes (arrays, shapes, kinds), tuples of one length");
        return NULL;
    }
    const Py_ssize_t n = PyTuple_GET_SIZE(args[0]);
    for (Py_ssize_t k = 0; k < n; ++k) {
        PyObject *a = PyTuple_GET_ITEM(args[0], k), *shape = PyTuple_GET_ITEM(args[1], k);
        const long kind = PyLong_AsLong(PyTuple_GET_ITEM(args[2], k));
        if (kind == -1 && PyErr_Occurred())
            return NULL;
        const int want = kind == 1 ? NPY_BOOL : kind == 2 ? NPY_UBYTE : kind == 3 ? NPY_FLOAT : NPY_DOUBLE;
        if (!PyArray_Check(a))
            return PyLong_FromSsize_t(k);
        PyArrayObject *arr = (PyArrayObject *)a;
        const Py_ssize_t nd = PyTuple_GET_SIZE(shape);
        if (PyArray_TYPE(arr) != want || !PyArray_ISNOTSWAPPED(arr)
                || !PyArray_IS_C_CONTIGUOUS(arr) || !PyArray_ISWRITEABLE(arr) || PyArray_NDIM(arr) != nd)
            return PyLong_FromSsize_t(k);
        for (Py_ssize_t d = 0; d < nd; ++d)
            if (PyArray_DIM(arr, (int)d) != (npy_intp)PyLong_AsSsize_t(PyTuple_GET_ITEM(shape, d)))
                return PyLong_FromSsize_t(k);
    }
    return PyLong_FromSsize_t(-1);
}

typedef struct { uintptr_t low, high; Py_ssize_t index; } span;

static int by_low(const void *a, const void *b)
{
    const span *x = a, *y = b;
    return x->low < y->low ? -1 : x->low > y->low ? 1 : (x->index > y->index) - (x->index < y->index);
}

static span extent(PyArrayObject *a, Py_ssize_t index)
{
    /* the bytes an array can touch: its first and last element over every stride's sign */
    intptr_t low = (intptr_t)PyArray_DATA(a), high = low;
    for (int d = 0; d < PyArray_NDIM(a); ++d) {
        const intptr_t reach = (intptr_t)PyArray_STRIDE(a, d) * (intptr_t)(PyArray_DIM(a, d) - 1);
        if (reach < 0) low += reach; else high += reach;
    }
    span s = {(uintptr_t)low, (uintptr_t)high + (uintptr_t)PyArray_ITEMSIZE(a), index};
    return s;
}

/* overlaps(outputs, users): None when no two outputs, and no output and user array, share a byte;
   else (m, n) for outputs m < n, or (n, -1) for output n and an argument.  Empty arrays share nothing. */
static PyObject *overlaps(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 2 || !PyTuple_CheckExact(args[0]) || !PyTuple_CheckExact(args[1])) {
        PyErr_SetString(PyExc_TypeError, "overlaps: takes (outputs, users), two tuples of arrays");
        return NULL;
    }
    const Py_ssize_t n = PyTuple_GET_SIZE(args[0]), users = PyTuple_GET_SIZE(args[1]);
    span *spans = PyMem_Malloc((size_t)(n ? n : 1) * sizeof(span));
    if (!spans)
        return PyErr_NoMemory();
    Py_ssize_t used = 0;
    PyObject *result = NULL;
    for (Py_ssize_t k = 0; k < n; ++k) {
        PyObject *a = PyTuple_GET_ITEM(args[0], k);
        if (!PyArray_Check(a)) {
            PyErr_SetString(PyExc_TypeError, "overlaps: outputs must be arrays");
            goto done;
        }
        if (PyArray_SIZE((PyArrayObject *)a))
            spans[used++] = extent((PyArrayObject *)a, k);
    }
    qsort(spans, (size_t)used, sizeof(span), by_low);
    for (Py_ssize_t k = 0; k + 1 < used; ++k) {
        if (spans[k + 1].low < spans[k].high) {
            const Py_ssize_t a = spans[k].index, b = spans[k + 1].index;
            result = Py_BuildValue("(nn)", a < b ? a : b, a < b ? b : a);
            goto done;
        }
    }
    for (Py_ssize_t u = 0; u < users; ++u) {
        PyObject *a = PyTuple_GET_ITEM(args[1], u);
        if (!PyArray_Check(a)) {
            PyErr_SetString(PyExc_TypeError, "overlaps: users must be arrays");
            goto done;
        }
        if (!PyArray_SIZE((PyArrayObject *)a))
            continue;
        const span s = extent((PyArrayObject *)a, -1);
        /* the first output ending after the argument starts; outputs are disjoint and sorted */
        Py_ssize_t lo = 0, hi = used;
        while (lo < hi) {
            const Py_ssize_t mid = (lo + hi) / 2;
            if (spans[mid].high <= s.low) lo = mid + 1; else hi = mid;
        }
        if (lo < used && spans[lo].low < s.high) {
            result = Py_BuildValue("(nn)", spans[lo].index, (Py_ssize_t)-1);
            goto done;
        }
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    PyMem_Free(spans);
    return result;
}

static PyMethodDef methods[] = {
    {"pointers", (PyCFunction)(void (*)(void))pointers, METH_FASTCALL, "pointers(arrays, writable): a table"},
    {"first_unfit", (PyCFunction)(void (*)(void))first_unfit, METH_FASTCALL, "first_unfit(arrays, shapes, kinds)"},
    {"overlaps", (PyCFunction)(void (*)(void))overlaps, METH_FASTCALL, "overlaps(outputs, users)"},
    {"call", (PyCFunction)(void (*)(void))call, METH_FASTCALL, "call(spec, values): one state through symc_point"},
    {NULL, NULL, 0, NULL},
};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "symc_call_arrays", NULL, -1, methods};

PyMODINIT_FUNC PyInit_symc_call_arrays(void)
{
    import_array();
    PyObject *m = PyModule_Create(&module);
    if (m && PyModule_AddStringConstant(m, "numpy_version", SYMC_NUMPY_VERSION) < 0)
        Py_CLEAR(m);
    return m;
}
