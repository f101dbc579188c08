/* sc_cpu.h -- which build of the hot kernels runs (internal).
 *
 * The kernels (segment integration along rays, brick footprints, store
 * accumulation) are compiled once per instruction set from the same
 * source, each copy exporting one table of function pointers named with
 * its suffix; the dispatch functions pick a table once, from CPUID or the
 * SPLINECAST_CPU environment variable.  A build with SPLINECAST_NATIVE has
 * a single copy, tuned for the build machine. */
#ifndef SC_CPU_H
#define SC_CPU_H

typedef enum sc__cpu {
    SC__CPU_GENERIC = 0, /* baseline x86-64 (SSE2), or any other processor */
    SC__CPU_AVX2 = 1,    /* x86-64-v3: AVX2, FMA, BMI2 */
    SC__CPU_AVX512 = 2,  /* x86-64-v4: AVX-512 F, BW, CD, DQ, VL */
    SC__CPU_COUNT
} sc__cpu;

/* The kernels in use; the same for the whole process. */
sc__cpu sc__cpu_path(void);

/* 1 when CRC32C may use the SSE4.2 instruction: the CPU has it and the
 * generic kernels were not asked for. */
int sc__cpu_crc32_hw(void);

/* The name of the table a kernel source defines:
 * SC__KERNEL_TABLE(sc__raycast) is sc__raycast_avx2 in the AVX2 copy. */
#define SC__KCAT_(a, b) a##b
#define SC__KCAT(a, b) SC__KCAT_(a, b)
#ifdef SC_KERNEL_SUFFIX
#define SC__KERNEL_TABLE(base) SC__KCAT(base, SC_KERNEL_SUFFIX)
#endif

/* The table for this process among a kernel's copies (base_generic, and
 * base_avx2, base_avx512 where they are built). */
#if defined(SC_KERNELS_MULTI)
#define SC__KERNEL_DECLARE(type, base) \
    extern const type base##_generic, base##_avx2, base##_avx512
#define SC__KERNEL_PICK(base) \
    (sc__cpu_path() == SC__CPU_AVX512 ? &base##_avx512 \
     : sc__cpu_path() == SC__CPU_AVX2 ? &base##_avx2 : &base##_generic)
#else
#define SC__KERNEL_DECLARE(type, base) extern const type base##_generic
#define SC__KERNEL_PICK(base) (&base##_generic)
#endif

#endif
