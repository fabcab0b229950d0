/* symc_pixels: one pass over a band of rendered pixels while it is still in cache (runtime/pixels.py says
   why): radiance → 8-bit RGB exactly as images.to_rgb8 converts it, and per-channel sums for a frame's mean.
   Built with numpy's headers and -DSYMC_NUMPY_VERSION="<numpy.__version__>". */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <stdint.h>

#ifndef SYMC_NUMPY_VERSION  /* the numpy whose headers this is built against: a flag, so part of the cache key */
#error "build with -DSYMC_NUMPY_VERSION=\"<numpy.__version__>\""
#endif

#define RGB8_BLOCK 1024  /* pixels converted before their NaNs, if any, are looked for */
#define PAIRWISE_PIXELS 128  /* below this many pixels a sum is plain; above, the halves are summed apart */

/* A C-contiguous ndarray of `type` whose size is a multiple of 3 (RGB pixels); its pixel count, or -1 with
   a ValueError naming `what` */
static npy_intp pixels_of(PyObject *a, int type, int writable, const char *what)
{
    if (!PyArray_Check(a) || PyArray_TYPE((PyArrayObject *)a) != type
            || !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)a) || (writable && !PyArray_ISWRITEABLE((PyArrayObject *)a))
            || PyArray_SIZE((PyArrayObject *)a) % 3 != 0) {
        PyErr_Format(PyExc_ValueError, "%s: must be a %sC-contiguous %s array of RGB pixels", what,
                     writable ? "writable " : "", type == NPY_UINT8 ? "uint8" : "float64");
        return -1;
    }
    return PyArray_SIZE((PyArrayObject *)a) / 3;
}

/* round(255 × clip(v, 0, 1)) to nearest, ties to even: rint in the default rounding mode, as numpy's round
   (-ffp-contract=off: the product is not fused into anything).  Built with -fno-trapping-math, which only lets
   gcc vectorise the selects and the rounding. */
static inline uint8_t level(double v)
{
    double c = v < 0.0 ? 0.0 : v;
    c = c > 1.0 ? 1.0 : c;  /* a NaN passes through; the caller paints its pixel */
    return (uint8_t)(int32_t)__builtin_rint(c * 255.0);
}

/* rgb8(radiance, out): out[p] = 8-bit RGB of radiance[p] for every pixel; a pixel with a NaN channel is
   magenta (255, 0, 255), as images.to_rgb8 paints it */
static PyObject *rgb8(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "rgb8: takes (radiance, out)");
        return NULL;
    }
    const npy_intp n = pixels_of(args[0], NPY_FLOAT64, 0, "radiance");
    if (n < 0)
        return NULL;
    const npy_intp m = pixels_of(args[1], NPY_UINT8, 1, "out");
    if (m < 0)
        return NULL;
    if (m != n) {
        PyErr_Format(PyExc_ValueError, "out: must hold %zd pixels, holds %zd", (Py_ssize_t)n, (Py_ssize_t)m);
        return NULL;
    }
    const double *x = PyArray_DATA((PyArrayObject *)args[0]);
    uint8_t *y = PyArray_DATA((PyArrayObject *)args[1]);
    Py_BEGIN_ALLOW_THREADS
    /* blocks of RGB8_BLOCK pixels: every value converted in one flat (vectorised) loop that also notes a NaN,
       then, only in a block that has one, its NaN pixels painted over */
    for (npy_intp p0 = 0; p0 < n; p0 += RGB8_BLOCK) {
        const npy_intp p1 = p0 + RGB8_BLOCK < n ? p0 + RGB8_BLOCK : n;
        int nan = 0;
        for (npy_intp i = 3 * p0; i < 3 * p1; ++i) {
            const double v = x[i];
            nan |= v != v;
            y[i] = level(v);
        }
        if (nan)
            for (npy_intp p = p0; p < p1; ++p)
                if (x[3 * p] != x[3 * p] || x[3 * p + 1] != x[3 * p + 1] || x[3 * p + 2] != x[3 * p + 2])
                    y[3 * p] = 255, y[3 * p + 1] = 0, y[3 * p + 2] = 255;
    }
    Py_END_ALLOW_THREADS
    Py_RETURN_NONE;
}

/* the channels' sums of n RGB pixels, pairwise (error ~ log2(n) ulps, as numpy's sum): plain sums of
   PAIRWISE_PIXELS-pixel blocks, two pixels at a time in separate accumulators */
static void pairwise3(const double *x, npy_intp n, double s[3])
{
    if (n <= PAIRWISE_PIXELS) {
        double a0 = 0.0, a1 = 0.0, a2 = 0.0, b0 = 0.0, b1 = 0.0, b2 = 0.0;
        npy_intp p = 0;
        for (; p + 1 < n; p += 2) {
            a0 += x[3 * p], a1 += x[3 * p + 1], a2 += x[3 * p + 2];
            b0 += x[3 * p + 3], b1 += x[3 * p + 4], b2 += x[3 * p + 5];
        }
        if (p < n)
            a0 += x[3 * p], a1 += x[3 * p + 1], a2 += x[3 * p + 2];
        s[0] = a0 + b0, s[1] = a1 + b1, s[2] = a2 + b2;
        return;
    }
    const npy_intp half = n / 2 / 8 * 8;
    double left[3], right[3];
    pairwise3(x, half, left);
    pairwise3(x + 3 * half, n - half, right);
    s[0] = left[0] + right[0], s[1] = left[1] + right[1], s[2] = left[2] + right[2];
}

/* channel_sums(radiance): (sum of R, sum of G, sum of B) over every pixel, as floats (NaN if any is NaN) */
static PyObject *channel_sums(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 1) {
        PyErr_SetString(PyExc_TypeError, "channel_sums: takes (radiance,)");
        return NULL;
    }
    const npy_intp n = pixels_of(args[0], NPY_FLOAT64, 0, "radiance");
    if (n < 0)
        return NULL;
    const double *x = PyArray_DATA((PyArrayObject *)args[0]);
    double s[3] = {0.0, 0.0, 0.0};
    Py_BEGIN_ALLOW_THREADS
    if (n > 0)
        pairwise3(x, n, s);
    Py_END_ALLOW_THREADS
    return Py_BuildValue("(ddd)", s[0], s[1], s[2]);
}

static PyMethodDef methods[] = {
    {"rgb8", (PyCFunction)(void (*)(void))rgb8, METH_FASTCALL, "rgb8(radiance, out): 8-bit RGB into out"},
    {"channel_sums", (PyCFunction)(void (*)(void))channel_sums, METH_FASTCALL, "channel_sums(radiance): 3 floats"},
    {NULL, NULL, 0, NULL},
};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "symc_pixels", NULL, -1, methods};

PyMODINIT_FUNC PyInit_symc_pixels(void)
{
    import_array();
    PyObject *m = PyModule_Create(&module);
    if (m && PyModule_AddStringConstant(m, "numpy_version", SYMC_NUMPY_VERSION) < 0)
        Py_CLEAR(m);
    return m;
}
