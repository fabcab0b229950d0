/* Where a helper about to be woken may run (Linux only; include after <sched.h>).  Woken by a thread
   whose CPU the scheduler thinks busier than an idle one, a helper is put on the waker's CPU and
   preempts it: after the caller slept, a two-thread 256x256 render ran on one CPU for most of its
   4 ms.  Used by pool.c. */
#ifndef SYMC_OFF_CALLER_CPU_H
#define SYMC_OFF_CALLER_CPU_H

/* the CPUs the calling thread may use (*from) and the same without the one it runs on (*elsewhere);
   returns that CPU, or -1 (both untouched) when there is no other to place a helper on */
static int off_caller_cpu(cpu_set_t *from, cpu_set_t *elsewhere)
{
    cpu_set_t allowed;
    const int cpu = sched_getcpu();
    if (cpu < 0 || cpu >= CPU_SETSIZE || sched_getaffinity(0, sizeof allowed, &allowed) != 0
            || CPU_COUNT(&allowed) < 2 || !CPU_ISSET(cpu, &allowed))
        return -1;
    *from = *elsewhere = allowed;
    CPU_CLR(cpu, elsewhere);
    return cpu;
}

#endif
