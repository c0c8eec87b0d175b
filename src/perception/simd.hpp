#pragma once
// Function multi-versioning for the perception kernels: compiled for the x86-64 baseline, x86-64-v3
// (AVX2 + FMA) and x86-64-v4 (AVX-512); the loader picks the best the CPU has, so one binary stays
// portable. Other compilers/architectures: the baseline only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(POLYGMAP_NO_CLONES)
#define POLYGMAP_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define POLYGMAP_KERNEL_CLONES
#endif
#if defined(__GNUC__)
#define POLYGMAP_INLINE inline __attribute__((always_inline))
#define POLYGMAP_NOINLINE __attribute__((noinline))
#else
#define POLYGMAP_INLINE inline
#define POLYGMAP_NOINLINE
#endif
