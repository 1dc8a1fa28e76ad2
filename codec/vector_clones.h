// FAPX_AVX2_CLONES before a function builds it twice, for AVX2 and for plain x86-64, and
// the loader picks the processor's (GCC's target_clones, an ifunc). Not under clang or the
// sanitizers, which build the plain version only. Both versions must compute the same
// values: no FMA in code built this way (the sums must round as the scalar ones do).
//
// FAPX_LANE_KERNELS is 1 where the frame layer's AVX2 and AVX-512 kernels
// (codec/frame_syntax.cpp) are built, under the same conditions; FAPX_TARGET_AVX2 and
// FAPX_TARGET_AVX512 build one function for that instruction set (the caller checks the
// processor first). AVX-512 here means F, DQ, VL and BW, which bring FMA: the kernels are
// integer work, and the one binary64 product (levels_to_fapu) has no sum to contract with.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define FAPX_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#define FAPX_LANE_KERNELS 1
#define FAPX_TARGET_AVX2 __attribute__((target("avx2")))
#define FAPX_TARGET_AVX512 __attribute__((target("avx2,avx512f,avx512dq,avx512vl,avx512bw")))
#include <immintrin.h>
#else
#define FAPX_AVX2_CLONES
#define FAPX_LANE_KERNELS 0
#endif
