/* layout_bench: compact per-disc records against struct-of-arrays, the neighbour test alone
 * (bench/README.md).
 *
 * The engine keeps what a prediction reads of a neighbour (x, y, vx, vy, t, r) in one 64-byte
 * record per disc (internal.h). The alternative is one array per quantity. Here N discs sit
 * on a jittered square lattice at packing fraction 0.6, numbered row by row (as the engine's
 * spatial renumbering leaves them), and each "event" takes a disc at random, as the event
 * queue does, moves it to the current time, and tests it against its eight lattice
 * neighbours with the engine's cheap rejections before any square root. Both layouts run the
 * same arithmetic on the same random sequence (the results must agree); rounds alternate
 * A B B A, median ns per event. Arrays are allocated as the engine's (huge pages from 4 MiB):
 * at N = 1e5 the records (6.4 MB) would get huge pages and the six arrays (0.8 MB each) not;
 * run with GLIBC_TUNABLES=glibc.malloc.hugetlb=1 to give both the same.
 *
 *   edmd_layout_bench [--n N] [--events E] [--rounds R]
 */
#include "bench_util.h"
#include "hot.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct record {
    double x, y, vx, vy, t, r;
    int32_t pad[4]; /* the engine's cell membership and version */
} record;

typedef struct arrays {
    double *x, *y, *vx, *vy, *t, *r;
} arrays;

/* Time to contact of a pair at offset (dx, dy), relative velocity (dvx, dvy), contact distance
 * R, if before `best`; +inf otherwise (the receding and lower-bound rejections first). */
static inline double contact(double dx, double dy, double dvx, double dvy, double R, double best)
{
    double b = dx * dvx + dy * dvy;
    double c = dx * dx + dy * dy - R * R;
    if (!(b < 0.0) || !(c < best * -2.0 * b))
        return INFINITY;
    double v2 = dvx * dvx + dvy * dvy;
    double disc = b * b - v2 * c;
    if (!(disc > 0.0))
        return INFINITY;
    double t = c / (sqrt(disc) - b);
    return t > 0.0 ? t : 0.0;
}

/* One event on disc i at time now, through accessors X(j), Y(j), ... of either layout. */
#define EVENT_BODY(X, Y, VX, VY, T, R)                                                        \
    do {                                                                                      \
        double dt = now - T(i);                                                               \
        X(i) += VX(i) * dt;                                                                   \
        Y(i) += VY(i) * dt;                                                                   \
        T(i) = now;                                                                           \
        double xi = X(i), yi = Y(i), vxi = VX(i), vyi = VY(i), ri = R(i), best = 1.0;         \
        for (int k = 0; k < 8; ++k) {                                                         \
            size_t j = nb[k];                                                                 \
            double tj = now - T(j);                                                           \
            double t = contact(X(j) + VX(j) * tj - xi, Y(j) + VY(j) * tj - yi, VX(j) - vxi,   \
                               VY(j) - vyi, ri + R(j), best);                                 \
            best = t < best ? t : best;                                                       \
        }                                                                                     \
        sum += best;                                                                          \
        VX(i) = -VX(i); /* a change of course, as a collision makes */                        \
    } while (0)

/* The eight lattice neighbours of site i on an L x L periodic lattice. */
static void neighbours(size_t i, size_t L, size_t nb[8])
{
    size_t x = i % L, y = i / L;
    size_t xs[3] = {x == 0 ? L - 1 : x - 1, x, x + 1 == L ? 0 : x + 1};
    size_t ys[3] = {y == 0 ? L - 1 : y - 1, y, y + 1 == L ? 0 : y + 1};
    size_t m = 0;
    for (int oy = 0; oy < 3; ++oy)
        for (int ox = 0; ox < 3; ++ox)
            if (ox != 1 || oy != 1)
                nb[m++] = ys[oy] * L + xs[ox];
}

#define REC_X(j) rec[j].x
#define REC_Y(j) rec[j].y
#define REC_VX(j) rec[j].vx
#define REC_VY(j) rec[j].vy
#define REC_T(j) rec[j].t
#define REC_R(j) rec[j].r
#define SOA_X(j) a.x[j]
#define SOA_Y(j) a.y[j]
#define SOA_VX(j) a.vx[j]
#define SOA_VY(j) a.vy[j]
#define SOA_T(j) a.t[j]
#define SOA_R(j) a.r[j]

static double now_s(void) { return (double)clock() / CLOCKS_PER_SEC; }

/* Disc radius for packing fraction 0.6 on the unit lattice. */
static double lattice_radius(void) { return sqrt(0.6 / 3.14159265358979323846); }

/* The timed loop of either layout: `events` events on random sites of the L x L lattice, the
 * time per event into *ns and the results summed into `sum` (needs n, events, s, ns, sum). */
#define TIMED_EVENTS(X, Y, VX, VY, T, R)                                                      \
    do {                                                                                      \
        size_t L = (size_t)sqrt((double)n), nsite = L * L;                                    \
        double now = 0.0, t0 = now_s();                                                       \
        for (uint64_t e = 0; e < events; ++e) {                                               \
            size_t i = (size_t)(next_random(&s) % nsite), nb[8];                              \
            now += 1e-6;                                                                      \
            neighbours(i, L, nb);                                                             \
            EVENT_BODY(X, Y, VX, VY, T, R);                                                   \
        }                                                                                     \
        *ns = (now_s() - t0) * 1e9 / (double)events;                                          \
    } while (0)

/* Lattice with spacing 1 (wrap ignored in the positions: the test only needs the arithmetic
 * and the memory traffic of a real one), radius for packing fraction 0.6. */
static void initial(size_t n, uint64_t *s, double *x, double *y, double *vx, double *vy)
{
    size_t L = (size_t)sqrt((double)n);
    for (size_t i = 0; i < n; ++i) {
        x[i] = (double)(i % L) + 0.05 * (uniform(s) - 0.5);
        y[i] = (double)(i / L) + 0.05 * (uniform(s) - 0.5);
        vx[i] = uniform(s) - 0.5;
        vy[i] = uniform(s) - 0.5;
    }
}

static double run_records(size_t n, uint64_t events, double *ns)
{
    record *rec = edmd__alloc_hot(n * sizeof *rec);
    double *tmp = malloc(4 * n * sizeof *tmp);
    if (!rec || !tmp)
        exit(1);
    uint64_t s = 7;
    initial(n, &s, tmp, tmp + n, tmp + 2 * n, tmp + 3 * n);
    const double radius = lattice_radius();
    for (size_t i = 0; i < n; ++i) {
        record r = {tmp[i], tmp[n + i], tmp[2 * n + i], tmp[3 * n + i], 0.0, radius, {0, 0, 0, 0}};
        rec[i] = r;
    }
    free(tmp);
    double sum = 0.0;
    TIMED_EVENTS(REC_X, REC_Y, REC_VX, REC_VY, REC_T, REC_R);
    free(rec);
    return sum;
}

static double run_arrays(size_t n, uint64_t events, double *ns)
{
    arrays a;
    double **field[6] = {&a.x, &a.y, &a.vx, &a.vy, &a.t, &a.r};
    for (int f = 0; f < 6; ++f)
        if (!(*field[f] = edmd__alloc_hot(n * sizeof(double))))
            exit(1);
    uint64_t s = 7;
    initial(n, &s, a.x, a.y, a.vx, a.vy);
    const double radius = lattice_radius();
    for (size_t i = 0; i < n; ++i) {
        a.t[i] = 0.0;
        a.r[i] = radius;
    }
    double sum = 0.0;
    TIMED_EVENTS(SOA_X, SOA_Y, SOA_VX, SOA_VY, SOA_T, SOA_R);
    for (int f = 0; f < 6; ++f)
        free(*field[f]);
    return sum;
}

int main(int argc, char **argv)
{
    size_t n = 10000;
    uint64_t events = 4000000;
    int rounds = 6;
    for (int k = 1; k + 1 < argc; k += 2) {
        if (!strcmp(argv[k], "--n"))
            n = (size_t)atof(argv[k + 1]);
        else if (!strcmp(argv[k], "--events"))
            events = (uint64_t)atof(argv[k + 1]);
        else if (!strcmp(argv[k], "--rounds"))
            rounds = atoi(argv[k + 1]);
        else {
            fprintf(stderr, "usage: edmd_layout_bench [--n N] [--events E] [--rounds R]\n");
            return 2;
        }
    }
    if (n < 16 || rounds < 1 || rounds > 64) {
        fprintf(stderr, "layout_bench: need N >= 16 and 1..64 rounds\n");
        return 2;
    }
    double a[64], b[64], ratio[64], sa = 0.0, sb = 0.0;
    for (int r = 0; r < rounds; ++r) {
        int a_first = (r % 4 == 0 || r % 4 == 3); /* A B B A ... */
        for (int pass = 0; pass < 2; ++pass) {
            if ((pass == 0) == a_first)
                sa = run_records(n, events, &a[r]);
            else
                sb = run_arrays(n, events, &b[r]);
        }
        ratio[r] = b[r] / a[r];
    }
    qsort(a, (size_t)rounds, sizeof *a, cmp_double);
    qsort(b, (size_t)rounds, sizeof *b, cmp_double);
    qsort(ratio, (size_t)rounds, sizeof *ratio, cmp_double);
    printf("N=%zu events=%llu rounds=%d: 64-byte records %.1f ns/event, struct of arrays %.1f "
           "ns/event, records speed-up %.3fx (median of per-round ratios; range %.3f..%.3f), "
           "same results: %s\n",
           n, (unsigned long long)events, rounds, a[rounds / 2], b[rounds / 2], ratio[rounds / 2],
           ratio[0], ratio[rounds - 1], sa == sb ? "yes" : "NO");
    return sa == sb ? 0 : 1;
}
