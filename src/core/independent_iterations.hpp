// FLOWARREST_IVDEP, before a loop: its iterations touch distinct elements of distinct arrays
// (the per-sphere passes of the integrators), so the compiler may vectorise it without checking
// at run time whether the arrays overlap.
//
// Clang takes four spheres per vector: with eight (AVX-512's width, its default there) the
// stress-controlled drift's shuffles of the three-number vectors cost more than they save once
// the spheres come from memory (N = 10^5: the integrate phase 4.8-5.0 against 3.5-3.6 ns per
// particle-step; N = 10^4, in the caches: 3.0 against 3.1; docs/performance.md).
#pragma once

#if defined(__clang__)
#define FLOWARREST_IVDEP _Pragma("clang loop vectorize(assume_safety) vectorize_width(4)")
#elif defined(__GNUC__)
#define FLOWARREST_IVDEP _Pragma("GCC ivdep")
#else
#define FLOWARREST_IVDEP
#endif
