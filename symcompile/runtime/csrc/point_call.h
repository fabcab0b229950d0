/* The one-state call: a compiled function's state through its kernel's symc_point, from Python or
   numpy numbers to the result objects, without Python in between (runtime/point.py says why).  A part
   of the symc_call_arrays extension (call_arrays.c includes it): one build instead of two on a cold
   cache.  Needs <Python.h> and numpy's arrayobject.h and arrayscalars.h, included before it. */
#include <string.h>

typedef int (*point_fn)(const char *scalars, double *out);
enum { ONE_ARRAY = 0, ARRAYS = 1, SCALARS = 2, AS_LIST = 4, STACK = 1024, MAX_DIMS = 32 };  /* AS_LIST: a flag */

/* What a value does to numpy's promotion of a float32 (NEP 50, as function/arguments.py's real_of):
   a Python number is weak, a float32 is one, a small integer, bool or float16 keeps a float32 a float32,
   anything else (float64, int32, int64, …) makes the result float64 */
enum { WEAK = 0, IS_F32 = 1, KEEPS_F32 = 2, TO_F64 = 3 };

static PyObject *new_array(PyObject *shape, int typenum)
{
    npy_intp dims[MAX_DIMS];
    const Py_ssize_t nd = PyTuple_GET_SIZE(shape);
    if (nd > MAX_DIMS) {
        PyErr_SetString(PyExc_ValueError, "point call: more than 32 dimensions");
        return NULL;
    }
    for (Py_ssize_t d = 0; d < nd; ++d)
        dims[d] = (npy_intp)PyLong_AsSsize_t(PyTuple_GET_ITEM(shape, d));
    return PyArray_SimpleNew((int)nd, dims, typenum);
}

static int class_of_descr(PyArray_Descr *d)
{
    const npy_intp size = PyDataType_ELSIZE(d);
    if (d->kind == 'b' || ((d->kind == 'i' || d->kind == 'u') && size <= 2) || (d->kind == 'f' && size == 2))
        return KEEPS_F32;
    return d->kind == 'f' && size == 4 ? IS_F32 : TO_F64;
}

/* One argument of a one-state call as a double, as the general path converts it, and its class above:
   a Python float or int (within the double range) or bool, a numpy real scalar (float64, float32, int,
   bool: what `f(*y)` passes inside scipy.integrate) or a 0-d ndarray of one.  0 for anything else (a
   complex number, a Fraction, a masked array, 10**400): the general path names it. */
static int as_double(PyObject *v, double *out, int *cls)
{
    if (PyFloat_Check(v)) {  /* float, and numpy's float64, a subclass of it */
        *out = PyFloat_AS_DOUBLE(v);
        *cls = PyFloat_CheckExact(v) ? WEAK : TO_F64;
        return 1;
    }
    if (PyArray_CheckExact(v) && PyArray_NDIM((PyArrayObject *)v) == 0
        && PyArray_TYPE((PyArrayObject *)v) == NPY_DOUBLE) {
        *out = *(const double *)PyArray_DATA((PyArrayObject *)v);  /* aligned: numpy allocates 0-d data itself */
        *cls = TO_F64;
        return 1;
    }
    if (PyLong_Check(v) && (PyLong_CheckExact(v) || PyBool_Check(v))) {
        const double d = PyLong_AsDouble(v);
        if (d == -1.0 && PyErr_Occurred()) {  /* beyond the double range */
            PyErr_Clear();
            return 0;
        }
        *out = d;
        *cls = WEAK;
        return 1;
    }
    /* the common numpy scalars by their exact types, read directly (the generic cast below costs
       ~0.2 µs a value, subtype tests ~10 ns) */
    const PyTypeObject *type = Py_TYPE(v);
    if (type == &PyFloatArrType_Type) {  /* float32: exact as a double */
        *out = (double)PyArrayScalar_VAL(v, Float);
        *cls = IS_F32;
        return 1;
    }
    if (type == &PyLongArrType_Type) {  /* int64 on LP64 */
        *out = (double)PyArrayScalar_VAL(v, Long);
        *cls = TO_F64;
        return 1;
    }
    if (type == &PyIntArrType_Type) {  /* int32 */
        *out = (double)PyArrayScalar_VAL(v, Int);
        *cls = TO_F64;
        return 1;
    }
    if (type == &PyBoolArrType_Type) {
        *out = PyArrayScalar_VAL(v, Bool) ? 1.0 : 0.0;
        *cls = KEEPS_F32;
        return 1;
    }
    if (PyArray_IsScalar(v, Number) && !PyArray_IsScalar(v, ComplexFloating)) {
        PyArray_Descr *descr = PyArray_DescrFromScalar(v);
        if (!descr) {
            PyErr_Clear();
            return 0;
        }
        *cls = class_of_descr(descr);
        Py_DECREF(descr);
        PyArray_Descr *as = PyArray_DescrFromType(NPY_DOUBLE);
        const int failed = PyArray_CastScalarToCtype(v, out, as);
        Py_DECREF(as);
        if (failed) {
            PyErr_Clear();
            return 0;
        }
        return 1;
    }
    if (PyArray_CheckExact(v) && PyArray_NDIM((PyArrayObject *)v) == 0
        && strchr("biuf", PyArray_DESCR((PyArrayObject *)v)->kind)) {
        PyObject *scalar = PyArray_ToScalar(PyArray_DATA((PyArrayObject *)v), (PyArrayObject *)v);
        if (!scalar) {
            PyErr_Clear();
            return 0;
        }
        const int ok = as_double(scalar, out, cls);
        Py_DECREF(scalar);
        return ok;
    }
    return 0;
}

/* call(spec, values), spec = (address of symc_point, number of values, values out, layout, shapes,
   address of the float32 kernel's symc_point or 0, the arguments the expressions read as bytes 0/1 or
   None (then a float32 among the values returns NotImplemented));
   layout | AS_LIST packs ARRAYS or SCALARS in a list (lambdify's container for a list).  Where numpy's
   promotion of the read arguments is float32 the float32 kernel runs and the results are float32 (or,
   before that kernel is built, NotImplemented: the caller builds it) */
static PyObject *call(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 2 || !PyTuple_CheckExact(args[0]) || !PyTuple_CheckExact(args[1])
        || PyTuple_GET_SIZE(args[0]) != 7) {
        PyErr_SetString(PyExc_TypeError, "point call: takes (spec, values), two tuples, spec of 7 entries");
        return NULL;
    }
    PyObject *spec = args[0], *values = args[1];
    const point_fn fn64 = (point_fn)PyLong_AsVoidPtr(PyTuple_GET_ITEM(spec, 0));
    const Py_ssize_t n = PyLong_AsSsize_t(PyTuple_GET_ITEM(spec, 1));
    const Py_ssize_t total = PyLong_AsSsize_t(PyTuple_GET_ITEM(spec, 2));
    const long flags = PyLong_AsLong(PyTuple_GET_ITEM(spec, 3));
    const long layout = flags & ~AS_LIST;
    const int as_list = (flags & AS_LIST) != 0;
    PyObject *shapes = PyTuple_GET_ITEM(spec, 4);
    const point_fn fn32 = (point_fn)PyLong_AsVoidPtr(PyTuple_GET_ITEM(spec, 5));
    PyObject *read = PyTuple_GET_ITEM(spec, 6);
    if (PyErr_Occurred())
        return NULL;
    if (read != Py_None && (!PyBytes_CheckExact(read) || PyBytes_GET_SIZE(read) != n)) {
        PyErr_SetString(PyExc_TypeError, "point call: spec[6] must be None or bytes, one per argument");
        return NULL;
    }
    if (PyTuple_GET_SIZE(values) != n)
        Py_RETURN_NOTIMPLEMENTED;
    const char *is_read = read == Py_None ? NULL : PyBytes_AS_STRING(read);
    double in_stack[STACK], out_stack[STACK];
    double *in = n <= STACK ? in_stack : PyMem_Malloc((size_t)n * sizeof(double));
    double *out = layout == ONE_ARRAY || total <= STACK ? out_stack : PyMem_Malloc((size_t)total * sizeof(double));
    PyObject *result = NULL;
    if (!in || !out) {
        PyErr_NoMemory();
        goto done;
    }
    int f32 = 0, f64 = 0, seen32 = 0;
    for (Py_ssize_t k = 0; k < n; ++k) {
        PyObject *v = PyTuple_GET_ITEM(values, k);
        int cls = WEAK;
        if (PyFloat_CheckExact(v))  /* the common case first: no type tests */
            in[k] = PyFloat_AS_DOUBLE(v);
        else if (!as_double(v, &in[k], &cls)) {
            Py_INCREF(Py_NotImplemented);
            result = Py_NotImplemented;
            goto done;
        }
        seen32 |= cls == IS_F32;
        if (is_read && is_read[k]) {
            f32 |= cls == IS_F32;
            f64 |= cls == TO_F64;
        }
    }
    const int single = f32 && !f64;
    if ((seen32 && !is_read) || (single && !fn32)) {  /* the caller finds what is read, builds the kernel */
        Py_INCREF(Py_NotImplemented);
        result = Py_NotImplemented;
        goto done;
    }
    const int typenum = single ? NPY_FLOAT : NPY_DOUBLE;
    int failed = 0;
    double *target = out;
    if (layout == ONE_ARRAY) {
        result = new_array(PyTuple_GET_ITEM(shapes, 0), typenum);
        if (!result)
            goto done;
        if (!single)
            target = (double *)PyArray_DATA((PyArrayObject *)result);  /* written in place */
        else if (total > STACK && !(target = PyMem_Malloc((size_t)total * sizeof(double)))) {
            PyErr_NoMemory();
            Py_CLEAR(result);
            goto done;
        }
    }
    const point_fn fn = single ? fn32 : fn64;
    Py_BEGIN_ALLOW_THREADS  /* as cffi's calls: a long kernel does not hold up other threads */
    failed = fn((const char *)in, target);
    Py_END_ALLOW_THREADS
    if (!failed && layout == ONE_ARRAY && single) {
        float *to = (float *)PyArray_DATA((PyArrayObject *)result);
        for (Py_ssize_t k = 0; k < total; ++k)
            to[k] = (float)target[k];  /* the float kernel's values, widened by its symc_point: exact */
    }
    if (target != out && target != (double *)(result ? PyArray_DATA((PyArrayObject *)result) : NULL))
        PyMem_Free(target);
    if (failed) {
        Py_CLEAR(result);
        if (failed == 1) {
            PyErr_SetString(PyExc_MemoryError, "the kernel could not allocate its scratch memory");
        } else {  /* a loop's bounds (emit/abi.py): the general path names the loop in its ValueError */
            Py_INCREF(Py_NotImplemented);
            result = Py_NotImplemented;
        }
        goto done;
    }
    if (layout == ONE_ARRAY) {
        if (PyTuple_GET_SIZE(PyTuple_GET_ITEM(shapes, 0)) == 0)
            result = PyArray_Return((PyArrayObject *)result);  /* a 0-d result as a numpy scalar, as numpy's */
        goto done;
    }
    if (layout == SCALARS) {
        result = as_list ? PyList_New(total) : PyTuple_New(total);
        for (Py_ssize_t k = 0; result && k < total; ++k) {
            PyObject *s = single ? PyArrayScalar_New(Float) : PyArrayScalar_New(Double);
            if (!s) {
                Py_CLEAR(result);
                break;
            }
            if (single)
                PyArrayScalar_ASSIGN(s, Float, (float)out[k]);
            else
                PyArrayScalar_ASSIGN(s, Double, out[k]);
            if (as_list)
                PyList_SET_ITEM(result, k, s);
            else
                PyTuple_SET_ITEM(result, k, s);
        }
        goto done;
    }
    const Py_ssize_t parts = PyTuple_GET_SIZE(shapes);
    result = as_list ? PyList_New(parts) : PyTuple_New(parts);
    Py_ssize_t at = 0;
    for (Py_ssize_t k = 0; result && k < parts; ++k) {
        PyObject *a = new_array(PyTuple_GET_ITEM(shapes, k), typenum);
        if (!a) {
            Py_CLEAR(result);
            break;
        }
        const npy_intp size = PyArray_SIZE((PyArrayObject *)a);
        if (single) {
            float *to = (float *)PyArray_DATA((PyArrayObject *)a);
            for (npy_intp j = 0; j < size; ++j)
                to[j] = (float)out[at + j];
        } else {
            memcpy(PyArray_DATA((PyArrayObject *)a), out + at, (size_t)size * sizeof(double));
        }
        at += size;
        if (PyTuple_GET_SIZE(PyTuple_GET_ITEM(shapes, k)) == 0)
            a = PyArray_Return((PyArrayObject *)a);  /* a scalar output: a numpy scalar */
        if (!a) {
            Py_CLEAR(result);
            break;
        }
        if (as_list)
            PyList_SET_ITEM(result, k, a);
        else
            PyTuple_SET_ITEM(result, k, a);
    }
done:
    if (in != in_stack)
        PyMem_Free(in);
    if (out != out_stack)
        PyMem_Free(out);
    return result;
}
