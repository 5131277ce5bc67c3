/* memlat: the memory this engine waits on, measured. Random cyclic walks over a buffer of
 * MB megabytes in 64-byte lines (allocated like the engine's big arrays, libedmd/src/hot.c),
 * `chains` walks interleaved: one chain gives the latency of a miss, many the number of
 * misses the core can have in flight (what the prefetch pipeline of prefetch.c lives on).
 *
 *   edmd_memlat [MB] [chains...]      default: 256 MB, chains 1 2 4 8 16 32
 */
#include "bench_util.h"
#include "hot.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define LINE 8 /* uint64_t per 64-byte line */

int main(int argc, char **argv)
{
    size_t mb = argc > 1 ? (size_t)atol(argv[1]) : 256;
    size_t lines = mb * ((size_t)1 << 20) / 64;
    uint64_t *a = edmd__alloc_hot(lines * 64);
    size_t *order = malloc(lines * sizeof *order);
    if (!a || !order || lines < 64) {
        fprintf(stderr, "memlat: cannot allocate %zu MB\n", mb);
        return 1;
    }
    /* one random cycle through every line (Sattolo's algorithm) */
    uint64_t seed = 1;
    for (size_t i = 0; i < lines; ++i)
        order[i] = i;
    for (size_t i = lines - 1; i > 0; --i) {
        size_t j = (size_t)(next_random(&seed) % i);
        size_t t = order[i];
        order[i] = order[j];
        order[j] = t;
    }
    for (size_t i = 0; i < lines; ++i)
        a[order[i] * LINE] = order[(i + 1) % lines] * LINE;
    static const int fallback[] = {1, 2, 4, 8, 16, 32};
    int nchains = argc > 2 ? argc - 2 : 6;
    printf("%zu MB, %zu lines\n", mb, lines);
    for (int c = 0; c < nchains; ++c) {
        int k = argc > 2 ? atoi(argv[c + 2]) : fallback[c];
        if (k < 1 || k > 64)
            continue;
        uint64_t at[64];
        for (int m = 0; m < k; ++m)
            at[m] = order[(size_t)m * (lines / (size_t)k)] * LINE;
        size_t steps = 20000000 / (size_t)k;
        clock_t t0 = clock();
        for (size_t s = 0; s < steps; ++s)
            for (int m = 0; m < k; ++m)
                at[m] = a[at[m]];
        double sec = (double)(clock() - t0) / CLOCKS_PER_SEC;
        uint64_t sink = 0;
        for (int m = 0; m < k; ++m)
            sink += at[m];
        printf("  %2d chains: %6.1f ns per line, %6.1f ns per step of a chain%s\n", k,
               sec * 1e9 / ((double)steps * k), sec * 1e9 / (double)steps, sink == 1 ? " " : "");
    }
    free(order);
    free(a);
    return 0;
}
