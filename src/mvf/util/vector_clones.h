// MVF_VECTOR_CLONES before a function with vectorisable loops compiles it twice, for AVX2 and for
// any x86-64, and picks one when the program loads (GCC's and clang's target_clones): the build
// itself targets any x86-64, so without it those loops get SSE2's four lanes on every machine.
// AVX2 alone, not FMA: both versions do the same operations in the same order (contraction into
// fused multiply-adds would round differently), so results do not depend on the machine. Empty
// on other architectures.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MVF_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MVF_VECTOR_CLONES
#endif
