// FLOWARREST_IVDEP, before a loop: its iterations touch distinct elements of distinct arrays
// (the per-sphere passes of the integrators), so the compiler may vectorise it without checking
// at run time whether the arrays overlap.
#pragma once

#if defined(__clang__)
#define FLOWARREST_IVDEP _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define FLOWARREST_IVDEP _Pragma("GCC ivdep")
#else
#define FLOWARREST_IVDEP
#endif
