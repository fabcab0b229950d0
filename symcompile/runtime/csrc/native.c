
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <numpy/arrayscalars.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef __linux__
#include <sched.h>  /* Python.h has defined _GNU_SOURCE: sched_getcpu, CPU_SET */
#endif

#ifndef SYMC_NUMPY_VERSION  /* the numpy whose headers this is built against: a flag, so part of the cache key */
#error "build with -DSYMC_NUMPY_VERSION=\"<numpy.__version__>\""
#endif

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
    int failed = 0;
    double *target = out;
    if (layout == ONE_ARRAY) {
        result = new_array(PyTuple_GET_ITEM(shapes, 0));
        if (!result)
            goto done;
        target = (double *)PyArray_DATA((PyArrayObject *)result);  /* written in place */
    }
    Py_BEGIN_ALLOW_THREADS  /* as cffi's calls: a long kernel does not hold up other threads */
    failed = fn((const char *)in, target);
    Py_END_ALLOW_THREADS
    if (failed) {
        Py_CLEAR(result);
        PyErr_SetString(PyExc_MemoryError, "the kernel could not allocate its scratch memory");
        goto done;
    }
    if (layout == ONE_ARRAY) {
        if (PyTuple_GET_SIZE(PyTuple_GET_ITEM(shapes, 0)) == 0)
            result = PyArray_Return((PyArrayObject *)result);  /* a 0-d result as a numpy scalar, as numpy's */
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
        if (PyTuple_GET_SIZE(PyTuple_GET_ITEM(shapes, k)) == 0)
            a = PyArray_Return((PyArrayObject *)a);  /* a scalar output: a numpy scalar */
        if (!a) {
            Py_CLEAR(result);
            break;
        }
        PyTuple_SET_ITEM(result, k, a);
    }
done:
    if (in != in_stack)
        PyMem_Free(in);
    if (out != out_stack)
        PyMem_Free(out);
    return result;
}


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
   array of its shape and dtype (kinds[k]: 0 float64, 1 bool, 2 uint8), or -1 when all fit */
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
        const int want = kind == 1 ? NPY_BOOL : kind == 2 ? NPY_UBYTE : NPY_DOUBLE;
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

#ifdef __linux__
static cpu_set_t placed_from;  /* the CPUs the last placing caller may run on */
#include "off_caller_cpu.h"
#endif

/* place(tids): the threads tids (helpers about to be handed work) may run on every CPU the calling
   thread may, except the one it runs on now (off_caller_cpu); returns that CPU, or -1 when nothing was
   changed (one CPU allowed, or not Linux).  A thread that cannot be placed (gone, not permitted) is
   skipped.  Once running, a helper calls release(): the restriction is for its wake-up only. */
static PyObject *place(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 1 || !PyTuple_CheckExact(args[0])) {
        PyErr_SetString(PyExc_TypeError, "place: takes (tuple of native thread ids)");
        return NULL;
    }
#ifdef __linux__
    cpu_set_t elsewhere;
    const int cpu = off_caller_cpu(&placed_from, &elsewhere);
    if (cpu < 0)
        return PyLong_FromLong(-1);
    for (Py_ssize_t k = 0; k < PyTuple_GET_SIZE(args[0]); ++k) {
        const long tid = PyLong_AsLong(PyTuple_GET_ITEM(args[0], k));
        if (tid == -1 && PyErr_Occurred())
            return NULL;
        (void)sched_setaffinity((pid_t)tid, sizeof elsewhere, &elsewhere);
    }
    return PyLong_FromLong(cpu);
#else
    return PyLong_FromLong(-1);
#endif
}

/* release(): the calling (placed) thread may run on every CPU its placing caller may, again */
static PyObject *release(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self; (void)args; (void)nargs;
#ifdef __linux__
    if (CPU_COUNT(&placed_from) > 0)
        (void)sched_setaffinity(0, sizeof placed_from, &placed_from);
#endif
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"call", (PyCFunction)(void (*)(void))call, METH_FASTCALL, "call(spec, values): one state through symc_point"},
    {"pointers", (PyCFunction)(void (*)(void))pointers, METH_FASTCALL, "pointers(arrays, writable): a table"},
    {"first_unfit", (PyCFunction)(void (*)(void))first_unfit, METH_FASTCALL, "first_unfit(arrays, shapes, kinds)"},
    {"overlaps", (PyCFunction)(void (*)(void))overlaps, METH_FASTCALL, "overlaps(outputs, users)"},
    {"place", (PyCFunction)(void (*)(void))place, METH_FASTCALL, "place(tids): off the caller's CPU"},
    {"release", (PyCFunction)(void (*)(void))release, METH_FASTCALL, "release(): a placed helper, free"},
    {NULL, NULL, 0, NULL},
};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "symc_native", NULL, -1, methods};

PyMODINIT_FUNC PyInit_symc_native(void)
{
    import_array();
    return PyModule_Create(&module);
}
