/* symc_pool: kernel calls on several threads handed off in C (runtime/pool.py says why).
   Built by jit/build.py::build_extension with -DSYMC_MAX_HELPERS=<n>: the most helper threads a call
   may ask for, a number runtime/pool.py also checks against (the flag is part of the cache key). */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <limits.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdint.h>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "off_caller_cpu.h"

typedef int (*run_fn)(const double *sc, const double *const *arrays, const int64_t *strides,
                      int64_t n_rows, int64_t n_cols, int64_t r0, int64_t r1, int64_t c0, int64_t c1,
                      void *const *outputs, int64_t tile_rows, int64_t tile_cols, int64_t *next);
#ifndef SYMC_MAX_HELPERS
#error "build with -DSYMC_MAX_HELPERS=<n> (runtime/pool.py)"
#endif
enum { MAX_HELPERS = SYMC_MAX_HELPERS, SPINS = 20000 };

typedef struct {
    run_fn fn;
    const double *sc;
    const double *const *arrays;
    const int64_t *strides;
    int64_t n_rows, n_cols, r0, r1, c0, c1;
    void *const *outputs;
    int64_t tile_rows, tile_cols;
    int64_t next;  /* the shared tile counter */
    int64_t woken;  /* ns (CLOCK_MONOTONIC) when the helpers were woken: their arrival is timed from it */
} job_t;

static pthread_mutex_t hand_off = PTHREAD_MUTEX_INITIALIZER;  /* one job at a time */
static _Atomic int callers;               /* hand-offs running or waiting for the mutex */
static int started;                       /* helper threads alive in this process */
static _Atomic pid_t tids[MAX_HELPERS];   /* their kernel thread ids (0 until running) */
static _Atomic uint32_t bell[MAX_HELPERS];  /* futex words: one more for every job a helper is woken for */
static uint32_t born[MAX_HELPERS];        /* its bell when it was started */
static int placed_off[MAX_HELPERS];       /* the caller's CPU it was last placed off (-1: not placed) */
static cpu_set_t placed_within;           /* the caller's CPUs then */
static job_t job;
static _Atomic int slots;                 /* helpers that may still join the job */
static _Atomic uint32_t finished;         /* futex word: helpers that joined and are done */
static _Atomic int failed;                /* the first nonzero status a helper returned */
static _Atomic int64_t arrived;          /* ns from the wake-up to the first helper's start; -1: none */
static _Atomic int64_t helper_ns;        /* the joined helpers' time in the kernel, summed */

static inline void spin_hint(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    __asm__ __volatile__("yield");
#endif
}

static int64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static long futex(_Atomic uint32_t *word, int op, uint32_t value)
{
    return syscall(SYS_futex, (uint32_t *)word, op, value, NULL, NULL, 0);
}

static void *helper(void *arg)
{
    const int id = (int)(intptr_t)arg;
    uint32_t seen = born[id];
    atomic_store(&tids[id], (pid_t)syscall(SYS_gettid));
    for (;;) {
        while (atomic_load(&bell[id]) == seen)
            futex(&bell[id], FUTEX_WAIT_PRIVATE, seen);
        seen = atomic_load(&bell[id]);
        int free_slots = atomic_load(&slots);
        while (free_slots > 0 && !atomic_compare_exchange_weak(&slots, &free_slots, free_slots - 1)) {}
        if (free_slots <= 0)
            continue;  /* withdrawn: the caller finished without us */
        const int64_t start = now_ns();
        int64_t unset = -1;  /* the first helper to start sets it */
        atomic_compare_exchange_strong(&arrived, &unset, start - job.woken);
        const int status = job.fn(job.sc, job.arrays, job.strides, job.n_rows, job.n_cols, job.r0, job.r1,
                                  job.c0, job.c1, job.outputs, job.tile_rows, job.tile_cols, &job.next);
        atomic_fetch_add(&helper_ns, now_ns() - start);
        if (status) {
            int none = 0;
            atomic_compare_exchange_strong(&failed, &none, status);
        }
        atomic_fetch_add(&finished, 1);
        futex(&finished, FUTEX_WAKE_PRIVATE, 1);
    }
    return NULL;
}

static void before_fork(void) { pthread_mutex_lock(&hand_off); }
static void after_fork_in_parent(void) { pthread_mutex_unlock(&hand_off); }
static void after_fork_in_child(void)
{
    /* the helpers are the parent's: none of them exists here */
    started = 0;
    for (int k = 0; k < MAX_HELPERS; ++k) {
        atomic_store(&tids[k], 0);
        placed_off[k] = -1;
    }
    atomic_store(&slots, 0);
    atomic_store(&callers, 0);
    pthread_mutex_unlock(&hand_off);
}

/* helpers up to n (fewer if the system refuses threads); with hand_off held */
static int grow(int n)
{
    while (started < n) {
        pthread_t thread;
        pthread_attr_t attr;
        pthread_attr_init(&attr);
        pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
        born[started] = atomic_load(&bell[started]);
        placed_off[started] = -1;
        const int err = pthread_create(&thread, &attr, helper, (void *)(intptr_t)started);
        pthread_attr_destroy(&attr);
        if (err)
            break;
        while (!atomic_load(&tids[started]))  /* placing thread id 0 would place the caller */
            sched_yield();
        ++started;
    }
    return started < n ? started : n;
}

/* the helpers 0..n-1 may run on every CPU the caller may except the one it is on (off_caller_cpu).
   They stay placed: a helper is placed again only when the caller runs on another CPU, or may use
   other CPUs, than when it was last placed (one sched_setaffinity each, ~1 µs but up to ms when the
   helper must be moved off a busy CPU) */
static void place(int n)
{
    cpu_set_t within, elsewhere;
    const int cpu = off_caller_cpu(&within, &elsewhere);
    if (cpu < 0) {  /* no other CPU: the helpers may run wherever the caller may */
        if (sched_getaffinity(0, sizeof within, &within) != 0)
            return;
        elsewhere = within;
    }
    if (!CPU_EQUAL(&within, &placed_within)) {
        placed_within = within;
        for (int k = 0; k < started; ++k)
            placed_off[k] = -1;
    }
    for (int k = 0; k < n; ++k)
        if (placed_off[k] != cpu || cpu < 0) {
            (void)sched_setaffinity(atomic_load(&tids[k]), sizeof elsewhere, &elsewhere);
            placed_off[k] = cpu;
        }
}

/* run(fn, sc, arrays, strides, n_rows, n_cols, r0, r1, c0, c1, outputs, tile_rows, tile_cols, helpers):
   addresses as ints.  Returns (status, hand_off, caller, arrival, helpers, wait): the kernel's status
   (0: done) or a helper's first nonzero one, then ns: placing and waking the helpers, the caller's own
   time in the kernel, from the wake-up to the first helper's start (-1: no helper joined), the joined
   helpers' time in the kernel summed, and the caller's wait for them (runtime/sharing.py learns from
   these when helpers pay) */
static PyObject *run(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 14) {
        PyErr_SetString(PyExc_TypeError, "run: takes 14 integers");
        return NULL;
    }
    int64_t v[14];
    for (int k = 0; k < 14; ++k) {
        v[k] = (int64_t)PyLong_AsLongLong(args[k]);
        if (v[k] == -1 && PyErr_Occurred())
            return NULL;
    }
    if (v[13] < 0 || v[13] > MAX_HELPERS) {
        PyErr_Format(PyExc_ValueError, "run: helpers must lie in [0, %d]", MAX_HELPERS);
        return NULL;
    }
    const run_fn fn = (run_fn)(uintptr_t)v[0];
    int status, helper_status;
    int64_t t_entered, t_woken, t_done, t_all, arrival, helpers_total;
    Py_BEGIN_ALLOW_THREADS
    atomic_fetch_add(&callers, 1);
    pthread_mutex_lock(&hand_off);
    const int n = grow((int)v[13]);
    t_entered = now_ns();  /* after starting any new helper: that happens once, a hand-off every call */
    job = (job_t){fn, (const double *)(uintptr_t)v[1], (const double *const *)(uintptr_t)v[2],
                  (const int64_t *)(uintptr_t)v[3], v[4], v[5], v[6], v[7], v[8], v[9],
                  (void *const *)(uintptr_t)v[10], v[11], v[12], 0, 0};
    atomic_store(&finished, 0);
    atomic_store(&failed, 0);
    atomic_store(&arrived, -1);
    atomic_store(&helper_ns, 0);
    if (n > 0) {
        place(n);
        job.woken = now_ns();
        atomic_store(&slots, n);  /* after the job: a helper that takes a slot reads a whole job */
        for (int k = 0; k < n; ++k) {  /* only the helpers this job asks for */
            atomic_fetch_add(&bell[k], 1);
            futex(&bell[k], FUTEX_WAKE_PRIVATE, 1);
        }
    }
    t_woken = now_ns();
    status = fn(job.sc, job.arrays, job.strides, job.n_rows, job.n_cols, job.r0, job.r1, job.c0, job.c1,
                job.outputs, job.tile_rows, job.tile_cols, &job.next);
    t_done = now_ns();
    const uint32_t joined = (uint32_t)(n - atomic_exchange(&slots, 0));
    for (int spin = 0; atomic_load(&finished) < joined && spin < SPINS; ++spin)
        spin_hint();
    for (uint32_t done; (done = atomic_load(&finished)) < joined;)
        futex(&finished, FUTEX_WAIT_PRIVATE, done);
    t_all = now_ns();
    helper_status = atomic_load(&failed);
    arrival = joined ? atomic_load(&arrived) : -1;
    helpers_total = atomic_load(&helper_ns);
    pthread_mutex_unlock(&hand_off);
    atomic_fetch_sub(&callers, 1);
    Py_END_ALLOW_THREADS
    return Py_BuildValue("(iLLLLL)", status ? status : helper_status, (long long)(t_woken - t_entered),
                         (long long)(t_done - t_woken), (long long)arrival, (long long)helpers_total,
                         (long long)(t_all - t_done));
}

/* busy(): whether a hand-off runs (or waits to run) now: a caller that finds it so runs alone instead of
   waiting for the pool (a supersampled frame's bands hold it for the whole frame) */
static PyObject *busy(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self; (void)args; (void)nargs;
    return PyBool_FromLong(atomic_load(&callers) > 0);
}

/* helper_ids(): the kernel thread ids of the helpers alive in this process */
static PyObject *helper_ids(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self; (void)args; (void)nargs;
    int n;
    Py_BEGIN_ALLOW_THREADS
    pthread_mutex_lock(&hand_off);
    n = started;
    pthread_mutex_unlock(&hand_off);
    Py_END_ALLOW_THREADS
    PyObject *ids = PyTuple_New(n);
    for (int k = 0; ids && k < n; ++k)
        PyTuple_SET_ITEM(ids, k, PyLong_FromLong((long)atomic_load(&tids[k])));
    return ids;
}

static PyMethodDef methods[] = {
    {"run", (PyCFunction)(void (*)(void))run, METH_FASTCALL, "run(fn, ..., helpers): one kernel call on threads"},
    {"helper_ids", (PyCFunction)(void (*)(void))helper_ids, METH_FASTCALL, "helper_ids(): their thread ids"},
    {"busy", (PyCFunction)(void (*)(void))busy, METH_FASTCALL, "busy(): whether a hand-off runs or waits now"},
    {NULL, NULL, 0, NULL},
};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "symc_pool", NULL, -1, methods};

PyMODINIT_FUNC PyInit_symc_pool(void)
{
    static int registered;
    if (!registered && pthread_atfork(before_fork, after_fork_in_parent, after_fork_in_child) == 0)
        registered = 1;
    return PyModule_Create(&module);
}
