/* symc_ode: the right-hand side of M(y) ẏ = F(y) in one C call (runtime/ode.py says why and how).

   A *plan* (a capsule made once per ode_function) holds the address of a compiled kernel's symc_point,
   which writes, for one state, G (the derivatives the unit rows of M give directly), A (the rest of M,
   m × m) and b (the rest of F, what the unit rows contribute moved over), then — when the kernel was
   compiled with wrt= the states — their derivatives.  rhs() evaluates it, factors A by LU with partial
   pivoting and solves; jac() also solves for the Jacobian of ẏ.  A non-finite value, or a pivot that
   the rule below calls singular, is reported to Python as a tuple (what, column, index, value), which
   names the time and the state in its error.  Built with numpy's headers and
   -DSYMC_NUMPY_VERSION="<numpy.__version__>". */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <float.h>
#include <math.h>
#include <string.h>

#ifndef SYMC_NUMPY_VERSION  /* the numpy whose headers this is built against: a flag, so part of the cache key */
#error "build with -DSYMC_NUMPY_VERSION=\"<numpy.__version__>\""
#endif

typedef int (*point_fn)(const char *scalars, double *out);

/* what a failure names (runtime/ode.py's FAILURES, in this order) */
enum { OK = 0, NONFINITE_G = 1, NONFINITE_A = 2, NONFINITE_B = 3, SINGULAR = 4, NONFINITE_YDOT = 5,
       NONFINITE_JAC = 6, NO_SCRATCH = 7 };
enum { STACK_DOUBLES = 4096 };

typedef struct {
    point_fn fn;
    int has_t, n, nc;  /* the time as the kernel's first input; the states; the constants after them */
    int nk, m;         /* G's length (unit rows), A's size */
    int derivatives;   /* the kernel also writes dG, dA, db (wrt the n states, in order) */
    int *known;        /* nk: the state whose derivative G[i] is */
    int *rest;         /* m: the state of A's column c (and of the solution's entry c) */
} plan_t;

typedef struct {
    int what, index;
    double value;
} failure_t;

static const char CAPSULE[] = "symc_ode.plan";

static void plan_free(PyObject *capsule)
{
    plan_t *p = PyCapsule_GetPointer(capsule, CAPSULE);
    if (p) {
        PyMem_Free(p->known);
        PyMem_Free(p->rest);
        PyMem_Free(p);
    }
}

static int read_indices(PyObject *seq, int count, int n, int **out)
{
    PyObject *fast = PySequence_Fast(seq, "plan: the indices must be a sequence");
    if (!fast)
        return -1;
    if (PySequence_Fast_GET_SIZE(fast) != count) {
        Py_DECREF(fast);
        PyErr_SetString(PyExc_ValueError, "plan: the indices do not match their count");
        return -1;
    }
    *out = PyMem_Malloc(sizeof(int) * (size_t)(count ? count : 1));
    if (!*out) {
        Py_DECREF(fast);
        PyErr_NoMemory();
        return -1;
    }
    for (int i = 0; i < count; ++i) {
        const long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(fast, i));
        if (v < 0 || v >= n) {
            Py_DECREF(fast);
            if (!PyErr_Occurred())
                PyErr_SetString(PyExc_ValueError, "plan: a state index out of range");
            return -1;
        }
        (*out)[i] = (int)v;
    }
    Py_DECREF(fast);
    return 0;
}

/* plan(address, has_t, n, nc, known, rest, derivatives) */
static PyObject *plan(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *address, *known, *rest;
    int has_t, n, nc, derivatives;
    if (!PyArg_ParseTuple(args, "OpiiOOp", &address, &has_t, &n, &nc, &known, &rest, &derivatives))
        return NULL;
    plan_t *p = PyMem_Calloc(1, sizeof(plan_t));
    if (!p)
        return PyErr_NoMemory();
    p->fn = (point_fn)PyLong_AsVoidPtr(address);
    p->has_t = has_t;
    p->n = n;
    p->nc = nc;
    p->derivatives = derivatives;
    p->nk = (int)PySequence_Size(known);
    p->m = (int)PySequence_Size(rest);
    if (PyErr_Occurred() || !p->fn || n < 1 || nc < 0 || p->nk + p->m != n
        || read_indices(known, p->nk, n, &p->known) || read_indices(rest, p->m, n, &p->rest)) {
        if (!PyErr_Occurred())
            PyErr_SetString(PyExc_ValueError, "plan: inconsistent sizes");
        PyMem_Free(p->known);
        PyMem_Free(p->rest);
        PyMem_Free(p);
        return NULL;
    }
    PyObject *capsule = PyCapsule_New(p, CAPSULE, plan_free);
    if (!capsule) {
        PyMem_Free(p->known);
        PyMem_Free(p->rest);
        PyMem_Free(p);
    }
    return capsule;
}

static int first_nonfinite(const double *v, int count)
{
    for (int i = 0; i < count; ++i)
        if (!isfinite(v[i]))
            return i;
    return -1;
}

/* LU of the m × m matrix a (row-major, in place) with partial pivoting: perm[k] is the row of the
   original matrix that became row k.  The rule: the pivot of step k is singular when
   |u_kk| <= m * DBL_EPSILON * (max |entry| of that row of the original A) — an exactly zero pivot, a
   zero row, or a pivot at the rounding level of its own equation (each row of M is one equation,
   in its own units: a row rule is blind to how rows are scaled against each other).  Returns the
   step that failed, else -1; *pivot is its value. */
static int lu(double *a, int *perm, double *scale, int m, double *pivot)
{
    for (int i = 0; i < m; ++i) {
        double s = 0;
        for (int j = 0; j < m; ++j)
            s = fmax(s, fabs(a[i * m + j]));
        scale[i] = s;
        perm[i] = i;
    }
    const double rule = (double)m * DBL_EPSILON;
    for (int k = 0; k < m; ++k) {
        int p = k;
        double best = fabs(a[k * m + k]);
        for (int i = k + 1; i < m; ++i)
            if (fabs(a[i * m + k]) > best) {
                best = fabs(a[i * m + k]);
                p = i;
            }
        if (p != k) {
            for (int j = 0; j < m; ++j) {
                const double t = a[k * m + j];
                a[k * m + j] = a[p * m + j];
                a[p * m + j] = t;
            }
            const int ti = perm[k];
            perm[k] = perm[p];
            perm[p] = ti;
            const double ts = scale[k];
            scale[k] = scale[p];
            scale[p] = ts;
        }
        const double u = a[k * m + k];
        if (!(fabs(u) > rule * scale[k])) {
            *pivot = u;
            return k;
        }
        for (int i = k + 1; i < m; ++i) {
            const double l = a[i * m + k] / u;
            a[i * m + k] = l;
            if (l != 0)
                for (int j = k + 1; j < m; ++j)
                    a[i * m + j] -= l * a[k * m + j];
        }
    }
    return -1;
}

/* x = A⁻¹ r from the factors; r is read through perm, x may not alias r */
static void lu_solve(const double *a, const int *perm, int m, const double *r, double *x)
{
    for (int i = 0; i < m; ++i) {
        double s = r[perm[i]];
        for (int j = 0; j < i; ++j)
            s -= a[i * m + j] * x[j];
        x[i] = s;
    }
    for (int i = m - 1; i >= 0; --i) {
        double s = x[i];
        for (int j = i + 1; j < m; ++j)
            s -= a[i * m + j] * x[j];
        x[i] = s / a[i * m + i];
    }
}

/* doubles of scratch one state needs: the kernel's outputs, A's factors, x, r, a column, the row
   scales, the permutation (m ints in the room of m doubles) and ẏ for jac() */
static size_t scratch_doubles(const plan_t *p)
{
    const size_t n = (size_t)p->n, m = (size_t)p->m, values = (size_t)p->nk + m * m + m;
    return values * (p->derivatives ? 1 + n : 1) + m * m + 5 * m + n;
}

/* One state: in holds [t] y c; ydot[i * stride] receives ẏ_i (NULL: the scratch's own, for jac());
   jac (n × n, row-major) when not NULL. */
static failure_t one_state(const plan_t *p, const double *in, double *work, double *ydot, Py_ssize_t stride,
                           double *jac)
{
    const int n = p->n, m = p->m, nk = p->nk;
    const int values = nk + m * m + m;
    double *out = work, *lu_a = out + (size_t)values * (p->derivatives ? 1 + n : 1);
    double *x = lu_a + (size_t)m * m, *r = x + m, *column = r + m, *scale = column + m;
    int *perm = (int *)(scale + m);
    if (!ydot) {
        ydot = scale + 2 * m;
        stride = 1;
    }
    if (p->fn((const char *)in, out) == 1)  /* a loop's bad bounds leave NaN: named below as non-finite */
        return (failure_t){NO_SCRATCH, 0, 0};
    const double *g = out, *a = g + nk, *b = a + (size_t)m * m;
    int bad;
    if ((bad = first_nonfinite(g, nk)) >= 0)
        return (failure_t){NONFINITE_G, bad, g[bad]};
    if ((bad = first_nonfinite(a, m * m)) >= 0)
        return (failure_t){NONFINITE_A, bad, a[bad]};
    if ((bad = first_nonfinite(b, m)) >= 0)
        return (failure_t){NONFINITE_B, bad, b[bad]};
    memcpy(lu_a, a, sizeof(double) * (size_t)m * m);
    double pivot = 0;
    if ((bad = lu(lu_a, perm, scale, m, &pivot)) >= 0)
        return (failure_t){SINGULAR, bad, pivot};
    lu_solve(lu_a, perm, m, b, x);
    if ((bad = first_nonfinite(x, m)) >= 0)
        return (failure_t){NONFINITE_YDOT, p->rest[bad], x[bad]};
    for (int i = 0; i < nk; ++i)
        ydot[p->known[i] * stride] = g[i];
    for (int c = 0; c < m; ++c)
        ydot[p->rest[c] * stride] = x[c];
    if (!jac)
        return (failure_t){OK, 0, 0};
    /* ∂ẏ/∂y_s: G's rows directly; the rest A⁻¹(∂b/∂y_s − (∂A/∂y_s) x), with A's factors */
    const double *dg = out + values, *da = dg + (size_t)nk * n, *db = da + (size_t)m * m * n;
    for (int i = 0; i < nk; ++i)
        memcpy(jac + (size_t)p->known[i] * n, dg + (size_t)i * n, sizeof(double) * (size_t)n);
    for (int s = 0; s < n; ++s) {
        for (int c = 0; c < m; ++c) {
            double v = db[(size_t)c * n + s];
            for (int d = 0; d < m; ++d)
                v -= da[((size_t)c * m + d) * n + s] * x[d];
            r[c] = v;
        }
        lu_solve(lu_a, perm, m, r, column);
        for (int c = 0; c < m; ++c)
            jac[(size_t)p->rest[c] * n + s] = column[c];
    }
    if ((bad = first_nonfinite(jac, n * n)) >= 0)
        return (failure_t){NONFINITE_JAC, bad, jac[bad]};
    return (failure_t){OK, 0, 0};
}

/* t as a double: a Python float (numpy's float64 is one) or int; 0 for anything else (Python checks it) */
static int read_time(PyObject *t, double *out)
{
    if (PyFloat_Check(t)) {
        *out = PyFloat_AS_DOUBLE(t);
        return 1;
    }
    if (PyLong_CheckExact(t)) {
        *out = PyLong_AsDouble(t);
        if (*out == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            return 0;
        }
        return 1;
    }
    return 0;
}

/* the constants into c: nc Python floats, or one float64 C-contiguous vector of nc; 0 for anything else */
static int read_constants(PyObject *consts, int nc, double *c)
{
    const Py_ssize_t given = PyTuple_GET_SIZE(consts);
    if (given == 1 && PyArray_CheckExact(PyTuple_GET_ITEM(consts, 0))) {
        PyArrayObject *v = (PyArrayObject *)PyTuple_GET_ITEM(consts, 0);
        if (PyArray_TYPE(v) != NPY_DOUBLE || PyArray_NDIM(v) != 1 || PyArray_DIM(v, 0) != nc
            || !PyArray_IS_C_CONTIGUOUS(v) || !PyArray_ISALIGNED(v))
            return 0;
        memcpy(c, PyArray_DATA(v), sizeof(double) * (size_t)nc);
        return 1;
    }
    if (given != nc)
        return 0;
    for (int k = 0; k < nc; ++k) {
        PyObject *v = PyTuple_GET_ITEM(consts, k);
        if (!PyFloat_Check(v))
            return 0;
        c[k] = PyFloat_AS_DOUBLE(v);
    }
    return 1;
}

/* y: a float64, aligned, C-contiguous array of shape (n,) or (n, k); else NULL */
static PyArrayObject *read_states(PyObject *y, int n, int matrix_ok)
{
    if (!PyArray_CheckExact(y))
        return NULL;
    PyArrayObject *a = (PyArrayObject *)y;
    const int nd = PyArray_NDIM(a);
    if (PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_IS_C_CONTIGUOUS(a) || !PyArray_ISALIGNED(a)
        || !(nd == 1 || (nd == 2 && matrix_ok)) || PyArray_DIM(a, 0) != n)
        return NULL;
    return a;
}

static PyObject *failed(failure_t f, Py_ssize_t column)
{
    return Py_BuildValue("(inid)", f.what, column, f.index, f.value);
}

/* the call of rhs() and jac(): (plan, t, y, constants tuple) */
static PyObject *evaluate(PyObject *const *args, Py_ssize_t nargs, int want_jac)
{
    if (nargs != 4 || !PyTuple_CheckExact(args[3])) {
        PyErr_SetString(PyExc_TypeError, "symc_ode: takes (plan, t, y, constants), the constants a tuple");
        return NULL;
    }
    if (args[0] == Py_None)  /* no plan yet: the caller builds it and calls again */
        Py_RETURN_NOTIMPLEMENTED;
    const plan_t *p = PyCapsule_GetPointer(args[0], CAPSULE);
    if (!p)
        return NULL;
    if (want_jac && !p->derivatives) {
        PyErr_SetString(PyExc_ValueError, "symc_ode: this plan's kernel has no derivatives");
        return NULL;
    }
    double t;
    PyArrayObject *y = read_states(args[2], p->n, !want_jac);
    if (!y || !read_time(args[1], &t))
        Py_RETURN_NOTIMPLEMENTED;
    const int n = p->n, n_in = p->has_t + p->n + p->nc;
    const size_t need = (size_t)n_in + scratch_doubles(p);
    double stack[STACK_DOUBLES];
    double *in = need <= STACK_DOUBLES ? stack : PyMem_Malloc(sizeof(double) * need);
    if (!in)
        return PyErr_NoMemory();
    PyObject *result = NULL;
    if (!read_constants(args[3], p->nc, in + p->has_t + n)) {
        Py_INCREF(Py_NotImplemented);
        result = Py_NotImplemented;
        goto done;
    }
    if (p->has_t)
        in[0] = t;
    double *work = in + n_in;
    const int columns_given = PyArray_NDIM(y) == 2;
    const npy_intp k = columns_given ? PyArray_DIM(y, 1) : 1;
    npy_intp dims[2] = {n, want_jac ? n : k};
    PyObject *out = PyArray_SimpleNew(want_jac || columns_given ? 2 : 1, dims, NPY_DOUBLE);
    if (!out)
        goto done;
    double *ydot = PyArray_DATA((PyArrayObject *)out);
    const double *ys = PyArray_DATA(y);
    failure_t f = {OK, 0, 0};
    npy_intp column = 0;
    Py_BEGIN_ALLOW_THREADS
    if (want_jac) {
        memcpy(in + p->has_t, ys, sizeof(double) * (size_t)n);
        f = one_state(p, in, work, NULL, 1, ydot);
    } else {
        for (column = 0; column < k; ++column) {
            for (int i = 0; i < n; ++i)
                in[p->has_t + i] = ys[(size_t)i * k + column];
            f = one_state(p, in, work, ydot + column, k, NULL);
            if (f.what != OK)
                break;
        }
    }
    Py_END_ALLOW_THREADS
    if (f.what == NO_SCRATCH) {
        Py_DECREF(out);
        PyErr_SetString(PyExc_MemoryError, "the kernel could not allocate its scratch memory");
    } else if (f.what != OK) {
        Py_DECREF(out);
        result = failed(f, column);
    } else {
        result = out;
    }
done:
    if (in != stack)
        PyMem_Free(in);
    return result;
}

static PyObject *rhs(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return evaluate(args, nargs, 0);
}

static PyObject *jac(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return evaluate(args, nargs, 1);
}

static PyMethodDef methods[] = {
    {"plan", plan, METH_VARARGS, "plan(address, has_t, n, nc, known, rest, derivatives): a capsule"},
    {"rhs", (PyCFunction)(void (*)(void))rhs, METH_FASTCALL, "rhs(plan, t, y, constants): ẏ, or a failure"},
    {"jac", (PyCFunction)(void (*)(void))jac, METH_FASTCALL, "jac(plan, t, y, constants): ∂ẏ/∂y, or a failure"},
    {NULL, NULL, 0, NULL},
};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "symc_ode", NULL, -1, methods};

PyMODINIT_FUNC PyInit_symc_ode(void)
{
    import_array();
    PyObject *m = PyModule_Create(&module);
    if (m && PyModule_AddStringConstant(m, "numpy_version", SYMC_NUMPY_VERSION) < 0)
        Py_CLEAR(m);
    return m;
}
