// FAPX_AVX2_CLONES before a function builds it twice, for AVX2 and for plain x86-64, and
// the loader picks the processor's (GCC's target_clones, an ifunc). Not under clang or the
// sanitizers, which build the plain version only. Both versions must compute the same
// values: no FMA in code built this way (the sums must round as the scalar ones do).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define FAPX_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define FAPX_AVX2_CLONES
#endif
