/* Small helpers the C benchmark programs share (not part of libedmd). */
#ifndef EDMD_BENCH_UTIL_H
#define EDMD_BENCH_UTIL_H

#include <stdint.h>

/* splitmix64 (Steele, Lea & Flood 2014): fast, and the same sequence on every platform. */
static inline uint64_t next_random(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

/* Uniform in (0, 1), never 0 (so that log() of it is finite). */
static inline double uniform(uint64_t *s)
{
    return ((double)(next_random(s) >> 11) + 0.5) * 0x1p-53;
}

/* qsort comparator for doubles, ascending. */
static inline int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#endif
