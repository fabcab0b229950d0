/* symc_placement: the Python pool's threads placed off the caller's CPU around a hand-off
   (runtime/placement.py says why); Linux only, elsewhere place() changes nothing. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#ifdef __linux__
#include <sched.h>  /* Python.h has defined _GNU_SOURCE: sched_getcpu, CPU_SET */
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
    {"place", (PyCFunction)(void (*)(void))place, METH_FASTCALL, "place(tids): off the caller's CPU"},
    {"release", (PyCFunction)(void (*)(void))release, METH_FASTCALL, "release(): a placed helper, free"},
    {NULL, NULL, 0, NULL},
};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "symc_placement", NULL, -1, methods};

PyMODINIT_FUNC PyInit_symc_placement(void)
{
    return PyModule_Create(&module);
}
