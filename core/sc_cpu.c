/* sc_cpu.c -- choosing the kernels' instruction set, once a process.
 *
 * Automatic: the widest set the CPU and the operating system support (the
 * compiler's CPUID test checks XGETBV's saved state too).  SPLINECAST_CPU
 * = generic | avx2 | avx512 forces one, so that every path can be tested
 * on one machine; a set the CPU lacks, or an unknown name, is refused:
 * the generic kernels run and sc_cpu_status() says why. */
#include "sc_cpu.h"
#include "sc_internal.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const SC__CPU_NAMES[SC__CPU_COUNT] = {"generic", "avx2", "avx512"};

static pthread_once_t sc__cpu_once = PTHREAD_ONCE_INIT;
static sc__cpu sc__cpu_chosen = SC__CPU_GENERIC;
static char sc__cpu_error[160];
static int sc__cpu_crc = 0;

/* The widest set this build has kernels for and this CPU can run. */
static sc__cpu sc__cpu_best(void)
{
#if defined(SC_KERNELS_MULTI) && defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
        __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx2") &&
        __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2"))
        return SC__CPU_AVX512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
        __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2"))
        return SC__CPU_AVX2;
#endif
    return SC__CPU_GENERIC;
}

static void sc__cpu_choose(void)
{
    sc__cpu best = sc__cpu_best();
    sc__cpu_chosen = best;
    const char *want = getenv("SPLINECAST_CPU");
#if defined(__GNUC__) && defined(__x86_64__)
    __builtin_cpu_init();
    sc__cpu_crc = __builtin_cpu_supports("sse4.2") && !(want && strcmp(want, "generic") == 0);
#endif
    if (!want || !*want)
        return;
    int found = -1;
    for (int i = 0; i < SC__CPU_COUNT; i++)
        if (strcmp(want, SC__CPU_NAMES[i]) == 0)
            found = i;
#ifdef SC_KERNELS_NATIVE
    (void)found;
    snprintf(sc__cpu_error, sizeof sc__cpu_error,
             "SPLINECAST_CPU=%.40s: this build has one set of kernels, tuned for the "
             "machine that built it (SPLINECAST_NATIVE)", want);
    return;
#else
    if (found < 0) {
        snprintf(sc__cpu_error, sizeof sc__cpu_error,
                 "SPLINECAST_CPU=%.40s: unknown; use generic, avx2 or avx512", want);
        sc__cpu_chosen = SC__CPU_GENERIC;
    } else if ((sc__cpu)found > best) {
        snprintf(sc__cpu_error, sizeof sc__cpu_error,
                 "SPLINECAST_CPU=%s: this %s lacks it (the widest it runs is %s)", want,
#ifdef SC_KERNELS_MULTI
                 "CPU",
#else
                 "build (compiled for one instruction set)",
#endif
                 SC__CPU_NAMES[best]);
        sc__cpu_chosen = SC__CPU_GENERIC;
    } else {
        sc__cpu_chosen = (sc__cpu)found;
    }
#endif
}

sc__cpu sc__cpu_path(void)
{
    pthread_once(&sc__cpu_once, sc__cpu_choose);
    return sc__cpu_chosen;
}

int sc__cpu_crc32_hw(void)
{
    sc__cpu_path();
    return sc__cpu_crc;
}

const char *sc_cpu_path(void)
{
#ifdef SC_KERNELS_NATIVE
    return "native";
#else
    return SC__CPU_NAMES[sc__cpu_path()];
#endif
}

sc_status sc_cpu_status(const char **message)
{
    sc__cpu_path();
    if (message)
        *message = sc__cpu_error[0] ? sc__cpu_error : "";
    return sc__cpu_error[0] ? SC_INVALID_ARGUMENT : SC_OK;
}
