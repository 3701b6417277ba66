#pragma once

// BURROW_ROW_KERNEL marks a function that runs branch-free loops over whole rows or windows
// (the terrain processes' row kernels, the distance transform). With GCC on x86-64 it is
// compiled twice, for the x86-64 baseline and for x86-64-v3 (AVX2: twice the vector width),
// and the dynamic loader picks the copy the CPU runs (an ifunc, resolved once), so one release
// binary still runs on every x86-64 machine while the common AVX2 machines get the wide loops.
// Elsewhere (clang, other architectures) it is nothing.
//
// Both copies give the same bits: the kernels use integer, comparison, min/max, sqrt and
// single-operation arithmetic only, and the project builds with -ffp-contract=off, so the
// x86-64-v3 copy does not fuse a multiply and an add into an FMA (which rounds once, not twice).
//
// A clone is called through the ifunc and never inlined: put it on a function called once per
// row or per window, not per cell.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__ELF__) && \
    !defined(BURROW_NO_ROW_KERNEL_CLONES)
#define BURROW_ROW_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define BURROW_ROW_KERNEL
#endif
