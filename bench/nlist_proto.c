/* Prototype: event-driven hard discs with Verlet neighbour lists and a skin, measured side by
 * side with libedmd (cell grid + cell-crossing events) at the same state point (issue 2:
 * "measure which is faster and keep that"). Not part of the library; built by hand:
 *
 *   cmake -S . -B build-nl -DEDMD_BUILD_TESTS=OFF && cmake --build build-nl -j2
 *   gcc -O3 -DNDEBUG -std=c99 -Wall -Wextra -pedantic -Ilibedmd/include -Ilibedmd/src \
 *       bench/nlist_proto.c libedmd/src/queue.c build-nl/libedmd/libedmd.a \
 *       -lgsl -lgslcblas -lm -o /tmp/nlist_proto
 *
 * (queue.c is compiled in for edmd__queue_*; the archive's copy of it is then never pulled in,
 * and the library's own code links against the same source.)
 *
 * Usage: nlist_proto [--n N] [--phi F] [--skins s1,s2,...] [--repeats R] [--equil C]
 *                    [--measure C] [--cap K] [--seed S] [--check]
 *   --skins   skin widths in diameters (default 0.05,0.1,0.2,0.3)
 *   --equil   equilibration in collisions per disc (default 10, as edmd_bench)
 *   --measure measured stretch in collisions per disc (default: 2e6 collisions, >= 5 per disc)
 *   --cap     neighbour-list capacity per disc (default 24, at most 64)
 *   --check   also run the correctness checks (trajectory agreement with libedmd, 1e6+
 *             collisions for energy, list invariants, brute-force overlaps)
 *   --ab P    instead: interleaved timing, P alternating segments (library, then each skin)
 *             of --segment collisions (default 2e5) on one equilibrated system per engine;
 *             prints the median of the per-segment rate ratios (robust on a loaded machine)
 *
 * Method (Donev, Torquato & Stillinger, J. Comput. Phys. 202, 737 (2005), "bounding
 * neighbour" lists): disc i keeps x0_i, its position at its last list build, and the list of
 * discs j with |x0_i - x0_j| < 2r + skin (minimum image). While every disc stays within
 * skin/2 of its x0, two discs not listed together are at least 2r apart, so only listed pairs
 * can collide. One event per disc: the earliest of (collision with a listed neighbour, exit
 * from its skin circle |x(t) - x0| = skin/2). At an exit the disc alone rebuilds its list from
 * a cell grid of the x0 positions (cells >= 2r + skin), moves its x0 in that grid, and adds
 * itself to / removes itself from the lists of the discs it enters / leaves, so that lists stay
 * symmetric. Validity: the library's scheme (one event per disc, partner trajectory version).
 * As in the library's cell crossing, a still-valid pair candidate survives a rebuild and only
 * the newly listed neighbours are scanned. */
#define _POSIX_C_SOURCE 199309L
#include <edmd.h>

#include "bench_util.h"

#include "predict.h" /* edmd__pair_dt: the library's own collision-time root */
#include "queue.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CAP_MAX 64
#define MAX_SKINS 8
#define MAX_REP 9
enum { EV_NONE = 0, EV_PAIR, EV_SKIN };

/* Hot record, one 64-byte line: position at the disc's own time t, velocity, list centre. */
typedef struct disc {
    double x, y, vx, vy, t;
    double x0, y0;
    uint32_t version; /* bumped at every velocity change */
    int32_t nn;       /* neighbours listed */
} disc;

typedef struct event {
    int32_t kind, partner;
    uint32_t partner_version;
    int32_t cand;           /* best pair candidate of the last scan (kept across rebuilds) */
    uint32_t cand_version;
    double cand_time;       /* absolute */
} event;

typedef struct nl {
    size_t n;
    double L, halfL;
    double R;            /* contact distance 2r */
    double rc2;          /* (2r + skin)^2, list criterion on x0 */
    double h, h2;        /* skin / 2 */
    int cap;
    disc *d;
    event *ev;
    int32_t *list;       /* [n * cap] */
    int32_t nc;          /* cells per axis of the x0 grid */
    double wc;
    int32_t *head, *cnext, *ccell;
    edmd__queue q;
    double time;
    uint64_t n_coll, n_skin, n_invalid, n_events, n_scanned, n_added, n_rebuild_cand;
    int failed;
} nl;

/* Process CPU time, not wall-clock time: on a shared, overloaded machine the process is
 * descheduled for a varying part of every run, and that (not the engines) dominated the
 * spread of wall-clock rates. Cache and memory-bandwidth contention still show. */
static double now_s(void)
{
    struct timespec ts;
#if defined(CLOCK_PROCESS_CPUTIME_ID)
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
#else
    clock_gettime(CLOCK_MONOTONIC, &ts);
#endif
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(const char *what, const char *msg)
{
    fprintf(stderr, "nlist_proto: %s: %s\n", what, msg);
    exit(1);
}

static inline double min_image(double dx, double L, double halfL)
{
    if (dx > halfL)
        dx -= L;
    else if (dx < -halfL)
        dx += L;
    return dx;
}

static inline void advance(disc *d, double t)
{
    double dt = t - d->t;
    d->x += d->vx * dt;
    d->y += d->vy * dt;
    d->t = t;
}

static void prefetch(nl *s, int32_t i)
{
#if defined(__GNUC__)
    if (i < 0)
        return;
    __builtin_prefetch(&s->d[i]);
    __builtin_prefetch(&s->ev[i]);
    __builtin_prefetch(&s->list[(size_t)i * (size_t)s->cap]);
#else
    (void)s;
    (void)i;
#endif
}

/* ---- x0 cell grid */

static inline int32_t coord(const nl *s, double x)
{
    int32_t c = (int32_t)(x / s->wc);
    if (c < 0)
        return 0;
    return c >= s->nc ? s->nc - 1 : c;
}

static void cell_insert(nl *s, int32_t i, int32_t c)
{
    s->ccell[i] = c;
    s->cnext[i] = s->head[c];
    s->head[c] = i;
}

static void cell_remove(nl *s, int32_t i)
{
    int32_t *p = &s->head[s->ccell[i]];
    while (*p != i)
        p = &s->cnext[*p];
    *p = s->cnext[i];
}

/* Run the statement(s) for every disc j != i with |x0_i - x0_j| < 2r + skin. */
#define FOR_X0_NEIGHBOURS(s, i, j, ...)                                                      \
    do {                                                                                       \
        const disc *di_ = &(s)->d[i];                                                          \
        int32_t c_ = (s)->ccell[i], cx_ = c_ % (s)->nc, cy_ = c_ / (s)->nc;                    \
        for (int32_t oy_ = -1; oy_ <= 1; ++oy_) {                                              \
            int32_t y_ = cy_ + oy_;                                                            \
            y_ = y_ < 0 ? y_ + (s)->nc : (y_ >= (s)->nc ? y_ - (s)->nc : y_);                   \
            for (int32_t ox_ = -1; ox_ <= 1; ++ox_) {                                          \
                int32_t x_ = cx_ + ox_;                                                        \
                x_ = x_ < 0 ? x_ + (s)->nc : (x_ >= (s)->nc ? x_ - (s)->nc : x_);               \
                for (int32_t j = (s)->head[y_ * (s)->nc + x_]; j >= 0; j = (s)->cnext[j]) {    \
                    if (j == (i))                                                              \
                        continue;                                                              \
                    double ddx_ = min_image((s)->d[j].x0 - di_->x0, (s)->L, (s)->halfL);       \
                    double ddy_ = min_image((s)->d[j].y0 - di_->y0, (s)->L, (s)->halfL);       \
                    (s)->n_rebuild_cand++;                                                     \
                    if (ddx_ * ddx_ + ddy_ * ddy_ < (s)->rc2) {                                \
                        __VA_ARGS__                                                            \
                    }                                                                          \
                }                                                                              \
            }                                                                                  \
        }                                                                                      \
    } while (0)

/* ---- prediction */

/* Earliest collision of i (at s->time) with the discs js[0..nj), against *best. */
static void scan_pairs(nl *s, int32_t i, const int32_t *js, int nj, double *best, int32_t *bestj)
{
    const disc *di = &s->d[i];
    s->n_scanned += (uint64_t)nj;
    for (int k = 0; k < nj; ++k) {
        int32_t j = js[k];
        const disc *dj = &s->d[j];
        double tj = di->t - dj->t;
        double dx = min_image(dj->x + dj->vx * tj - di->x, s->L, s->halfL);
        double dy = min_image(dj->y + dj->vy * tj - di->y, s->L, s->halfL);
        double dt = edmd__pair_dt(dx, dy, dj->vx - di->vx, dj->vy - di->vy, s->R, *best);
        if (dt < *best) {
            *best = dt;
            *bestj = j;
        }
    }
}

/* Time until disc i (at s->time) leaves its skin circle. */
static double skin_dt(const nl *s, const disc *d)
{
    double dx = d->x - d->x0, dy = d->y - d->y0;
    double v2 = d->vx * d->vx + d->vy * d->vy;
    if (v2 == 0.0)
        return INFINITY;
    double b = dx * d->vx + dy * d->vy;
    double c = dx * dx + dy * dy - s->h2;
    if (c >= 0.0)
        return 0.0; /* on or past the edge by round-off */
    double q = sqrt(b * b - v2 * c);
    /* larger root of v2 t^2 + 2 b t + c = 0, without cancellation */
    return b <= 0.0 ? (q - b) / v2 : -c / (b + q);
}

/* Schedule i's earliest event; with keep, the old pair candidate (still valid) competes and
 * only js (the new neighbours) are scanned, else the whole list. */
static void predict(nl *s, int32_t i, int keep, const int32_t *js, int nj)
{
    disc *di = &s->d[i];
    event *ev = &s->ev[i];
    double best = INFINITY;
    int32_t bestj = -1;
    if (keep) {
        best = ev->cand_time - s->time;
        bestj = ev->cand;
        scan_pairs(s, i, js, nj, &best, &bestj);
    } else {
        scan_pairs(s, i, s->list + (size_t)i * (size_t)s->cap, di->nn, &best, &bestj);
    }
    double ts = skin_dt(s, di);
    if (bestj >= 0) {
        ev->cand = bestj;
        ev->cand_version = s->d[bestj].version;
        ev->cand_time = s->time + best;
    } else {
        ev->cand = -1;
        ev->cand_time = INFINITY;
    }
    double dt;
    if (bestj >= 0 && best <= ts) {
        ev->kind = EV_PAIR;
        ev->partner = bestj;
        ev->partner_version = s->d[bestj].version;
        dt = best;
    } else {
        ev->kind = ts == INFINITY ? EV_NONE : EV_SKIN;
        ev->partner = -1;
        dt = ts;
    }
    edmd__queue_update(&s->q, i, s->time + dt);
}

/* ---- list maintenance */

static int list_add(nl *s, int32_t j, int32_t i)
{
    disc *dj = &s->d[j];
    if (dj->nn >= s->cap)
        return -1;
    s->list[(size_t)j * (size_t)s->cap + (size_t)dj->nn++] = i;
    return 0;
}

static void list_del(nl *s, int32_t j, int32_t i)
{
    disc *dj = &s->d[j];
    int32_t *l = s->list + (size_t)j * (size_t)s->cap;
    for (int k = 0; k < dj->nn; ++k)
        if (l[k] == i) {
            l[k] = l[--dj->nn];
            return;
        }
    fprintf(stderr, "nlist_proto: list asymmetry: %d not in the list of %d\n", (int)i, (int)j);
    exit(1);
}

static void capacity_failure(const nl *s, int32_t i)
{
    fprintf(stderr,
            "nlist_proto: neighbour list of disc %d (or of a disc entering it) exceeds its "
            "capacity %d at skin %.4g diameters; raise --cap (max %d) or reduce the skin\n",
            (int)i, s->cap, 2.0 * s->h / s->R, CAP_MAX);
    exit(1);
}

/* Disc i (advanced to s->time) has left its skin circle: new centre, new list, update of the
 * neighbours' lists, prediction. */
static void rebuild(nl *s, int32_t i)
{
    disc *di = &s->d[i];
    /* wrap into the box only here, where x0 moves with x */
    if (di->x < 0.0)
        di->x += s->L;
    else if (di->x >= s->L)
        di->x -= s->L;
    if (di->y < 0.0)
        di->y += s->L;
    else if (di->y >= s->L)
        di->y -= s->L;
    di->x0 = di->x;
    di->y0 = di->y;
    int32_t c = coord(s, di->y0) * s->nc + coord(s, di->x0);
    if (c != s->ccell[i]) {
        cell_remove(s, i);
        cell_insert(s, i, c);
    }
    int32_t *li = s->list + (size_t)i * (size_t)s->cap;
    int nold = di->nn, nnew = 0, nadd = 0;
    int32_t old[CAP_MAX], added[CAP_MAX];
    unsigned char kept[CAP_MAX];
    memcpy(old, li, (size_t)nold * sizeof *old);
    memset(kept, 0, (size_t)nold);
    FOR_X0_NEIGHBOURS(s, i, j, {
        if (nnew >= s->cap)
            capacity_failure(s, i);
        li[nnew++] = j;
        int k = 0;
        while (k < nold && old[k] != j)
            ++k;
        if (k < nold) {
            kept[k] = 1;
        } else {
            if (list_add(s, j, i))
                capacity_failure(s, j);
            added[nadd++] = j;
        }
    });
    di->nn = nnew;
    for (int k = 0; k < nold; ++k)
        if (!kept[k])
            list_del(s, old[k], i);
    s->n_added += (uint64_t)nadd;
    event *ev = &s->ev[i];
    int keep = ev->cand >= 0 && s->d[ev->cand].version == ev->cand_version;
    predict(s, i, keep, added, nadd);
}

/* ---- set-up and run */

static void nl_init(nl *s, size_t n, double L, double radius, double skin_diam, int cap,
                    const double *pos, const double *vel)
{
    memset(s, 0, sizeof *s);
    s->n = n;
    s->L = L;
    s->halfL = 0.5 * L;
    s->R = 2.0 * radius;
    double skin = skin_diam * s->R;
    double rc = s->R + skin;
    /* a hair wider than the criterion needs, so that round-off in |x - x0| <= skin/2 can
     * never hide a pair */
    s->rc2 = rc * rc * (1.0 + 1e-10);
    s->h = 0.5 * skin;
    s->h2 = s->h * s->h;
    s->cap = cap;
    s->nc = (int32_t)floor(L / rc);
    if (s->nc < 3)
        die("grid", "box too small for 3 cells of 2r + skin");
    s->wc = L / (double)s->nc;
    s->d = malloc(n * sizeof *s->d);
    s->ev = malloc(n * sizeof *s->ev);
    s->list = malloc(n * (size_t)cap * sizeof *s->list);
    s->head = malloc((size_t)s->nc * (size_t)s->nc * sizeof *s->head);
    s->cnext = malloc(n * sizeof *s->cnext);
    s->ccell = malloc(n * sizeof *s->ccell);
    if (!s->d || !s->ev || !s->list || !s->head || !s->cnext || !s->ccell ||
        edmd__queue_init(&s->q, n))
        die("allocation", "out of memory");
    for (int32_t c = 0; c < s->nc * s->nc; ++c)
        s->head[c] = -1;
    for (size_t i = 0; i < n; ++i) {
        disc *d = &s->d[i];
        d->x = d->x0 = pos[2 * i];
        d->y = d->y0 = pos[2 * i + 1];
        d->vx = vel[2 * i];
        d->vy = vel[2 * i + 1];
        d->t = 0.0;
        d->version = 0;
        d->nn = 0;
        s->ev[i].cand = -1;
        s->ev[i].cand_time = INFINITY;
        s->ev[i].kind = EV_NONE;
        cell_insert(s, (int32_t)i, coord(s, d->y0) * s->nc + coord(s, d->x0));
    }
    for (size_t ii = 0; ii < n; ++ii) {
        int32_t i = (int32_t)ii;
        int32_t *li = s->list + ii * (size_t)cap;
        FOR_X0_NEIGHBOURS(s, i, j, {
            if (s->d[i].nn >= cap)
                capacity_failure(s, i);
            li[s->d[i].nn++] = j;
        });
    }
    for (size_t i = 0; i < n; ++i)
        edmd__queue_insert(&s->q, (int32_t)i, INFINITY);
    for (size_t i = 0; i < n; ++i)
        predict(s, (int32_t)i, 0, NULL, 0);
    edmd__queue_retune(&s->q);
}

static void nl_free(nl *s)
{
    free(s->d);
    free(s->ev);
    free(s->list);
    free(s->head);
    free(s->cnext);
    free(s->ccell);
    edmd__queue_free(&s->q);
}

static void collide(nl *s, int32_t i, int32_t j)
{
    disc *di = &s->d[i], *dj = &s->d[j];
    advance(di, s->time);
    advance(dj, s->time);
    double dx = min_image(dj->x - di->x, s->L, s->halfL);
    double dy = min_image(dj->y - di->y, s->L, s->halfL);
    double dvx = dj->vx - di->vx, dvy = dj->vy - di->vy;
    double n2 = dx * dx + dy * dy, b = dx * dvx + dy * dvy;
    /* the library's rule (collide.c) with unit masses and restitution 1, same operations */
    double f = (1.0 + 1.0) * b / n2;
    double fi = f * (1.0 / 2.0), fj = f * (1.0 / 2.0);
    di->vx += fi * dx;
    di->vy += fi * dy;
    dj->vx += -fj * dx;
    dj->vy += -fj * dy;
    di->version++;
    dj->version++;
    s->n_coll++;
}

/* Run until `coll` more collisions, or (until >= 0) up to time `until` with every disc then
 * advanced to it. */
static void nl_run(nl *s, uint64_t coll, double until)
{
    uint64_t target = s->n_coll + coll;
    for (;;) {
        if (until < 0.0 && s->n_coll >= target)
            break;
        int32_t i = edmd__queue_top(&s->q);
        prefetch(s, edmd__queue_lookahead(&s->q));
        double t = edmd__queue_key(&s->q, i);
        if (until >= 0.0 && t > until) {
            s->time = until;
            for (size_t k = 0; k < s->n; ++k)
                advance(&s->d[k], until);
            break;
        }
        if (t == INFINITY)
            die("run", "no events left");
        s->time = t;
        s->n_events++;
        event *ev = &s->ev[i];
        if (ev->kind == EV_PAIR) {
            int32_t j = ev->partner;
            if (s->d[j].version != ev->partner_version) {
                s->n_invalid++;
                advance(&s->d[i], t);
                predict(s, i, 0, NULL, 0);
                continue;
            }
            collide(s, i, j);
            predict(s, i, 0, NULL, 0);
            predict(s, j, 0, NULL, 0);
        } else {
            s->n_skin++;
            advance(&s->d[i], t);
            rebuild(s, i);
        }
    }
}

static double nl_energy(const nl *s)
{
    double e = 0.0;
    for (size_t i = 0; i < s->n; ++i)
        e += 0.5 * (s->d[i].vx * s->d[i].vx + s->d[i].vy * s->d[i].vy);
    return e;
}

/* Positions at the current time, wrapped into [0, L). */
static void nl_positions(const nl *s, double *out)
{
    for (size_t i = 0; i < s->n; ++i) {
        const disc *d = &s->d[i];
        double dt = s->time - d->t;
        double p[2] = {d->x + d->vx * dt, d->y + d->vy * dt};
        for (int a = 0; a < 2; ++a) {
            p[a] = fmod(p[a], s->L);
            if (p[a] < 0.0)
                p[a] += s->L;
            out[2 * i + a] = p[a];
        }
    }
}

/* Largest overlap among the discs at pos, relative to 2r, by a brute-force cell search
 * (cells >= 2r, every pair of a 3 x 3 block, independent of the lists). */
static double max_overlap(size_t n, const double *pos, double L, double R)
{
    int32_t nc = (int32_t)floor(L / R);
    double w = L / (double)nc;
    int32_t *head = malloc((size_t)nc * (size_t)nc * sizeof *head);
    int32_t *next = malloc(n * sizeof *next);
    if (!head || !next)
        die("allocation", "out of memory");
    for (int32_t c = 0; c < nc * nc; ++c)
        head[c] = -1;
    for (size_t i = 0; i < n; ++i) {
        int32_t cx = (int32_t)(pos[2 * i] / w), cy = (int32_t)(pos[2 * i + 1] / w);
        cx = cx >= nc ? nc - 1 : cx;
        cy = cy >= nc ? nc - 1 : cy;
        next[i] = head[cy * nc + cx];
        head[cy * nc + cx] = (int32_t)i;
    }
    double worst = 0.0;
    for (int32_t cy = 0; cy < nc; ++cy)
        for (int32_t cx = 0; cx < nc; ++cx)
            for (int32_t i = head[cy * nc + cx]; i >= 0; i = next[i])
                for (int32_t oy = -1; oy <= 1; ++oy)
                    for (int32_t ox = -1; ox <= 1; ++ox) {
                        int32_t x = (cx + ox + nc) % nc, y = (cy + oy + nc) % nc;
                        for (int32_t j = head[y * nc + x]; j >= 0; j = next[j]) {
                            if (j <= i)
                                continue;
                            double dx = min_image(pos[2 * j] - pos[2 * i], L, 0.5 * L);
                            double dy = min_image(pos[2 * j + 1] - pos[2 * i + 1], L, 0.5 * L);
                            double d = sqrt(dx * dx + dy * dy);
                            if (d < R && (R - d) / R > worst)
                                worst = (R - d) / R;
                        }
                    }
    free(head);
    free(next);
    return worst;
}

/* The list invariants, by brute force: symmetric lists, every pair with |x0_i - x0_j| < 2r +
 * skin listed, every disc inside its skin circle. Returns the number of violations. */
static long check_lists(nl *s)
{
    long bad = 0;
    double rc2 = s->rc2 / (1.0 + 1e-10);
    for (size_t ii = 0; ii < s->n; ++ii) {
        int32_t i = (int32_t)ii;
        const disc *di = &s->d[i];
        const int32_t *li = s->list + ii * (size_t)s->cap;
        for (int k = 0; k < di->nn; ++k) {
            const disc *dj = &s->d[li[k]];
            const int32_t *lj = s->list + (size_t)li[k] * (size_t)s->cap;
            int found = 0;
            for (int m = 0; m < dj->nn; ++m)
                found |= lj[m] == i;
            bad += !found;
        }
        double dt = s->time - di->t;
        double ex = di->x + di->vx * dt - di->x0, ey = di->y + di->vy * dt - di->y0;
        bad += ex * ex + ey * ey > s->h2 * (1.0 + 1e-9);
        /* completeness over all cells (O(N) per disc would be O(N^2): use the grid, whose own
         * correctness is checked by x0 being in its cell) */
        bad += s->ccell[i] != coord(s, di->y0) * s->nc + coord(s, di->x0);
        FOR_X0_NEIGHBOURS(s, i, j, {
            double ddx = min_image(s->d[j].x0 - di->x0, s->L, s->halfL);
            double ddy = min_image(s->d[j].y0 - di->y0, s->L, s->halfL);
            if (ddx * ddx + ddy * ddy < rc2) {
                int found = 0;
                for (int m = 0; m < di->nn; ++m)
                    found |= li[m] == j;
                bad += !found;
            }
        });
    }
    return bad;
}

/* ---- initial conditions, the library side */

typedef struct sort_key {
    int64_t cell;
    size_t i;
} sort_key;

static int cmp_key(const void *a, const void *b)
{
    const sort_key *x = a, *y = b;
    if (x->cell != y->cell)
        return x->cell < y->cell ? -1 : 1;
    return x->i < y->i ? -1 : x->i > y->i;
}

static void initial(size_t n, double phi, uint64_t seed, double *L, double *radius, double *pos,
                    double *vel)
{
    char msg[512];
    *L = sqrt((double)n);
    double region[4] = {0.0, *L, 0.0, *L};
    unsigned periodic = EDMD_PERIODIC_X | EDMD_PERIODIC_Y;
    *radius = sqrt(phi * *L * *L / ((double)n * 3.14159265358979323846));
    int status = phi > 0.5 ? edmd_place_lattice(n, *radius, region, periodic, pos, msg, sizeof msg)
                           : edmd_place_random(n, NULL, *radius, region, periodic, seed, pos, msg,
                                               sizeof msg);
    if (status)
        die("placement", msg);
    if (edmd_velocities_maxwell(n, 1.0, NULL, 1.0, seed + 1, vel, msg, sizeof msg))
        die("velocities", msg);
    /* Number the discs in cell order (rows of cells of one diameter) once, for both engines:
     * random placement gives a random order, which would cost the prototype cache misses
     * that the library's periodic reordering (N >= 8192) avoids. */
    int32_t nc = (int32_t)floor(*L / (2.0 * *radius));
    double w = *L / (double)nc;
    sort_key *key = malloc(n * sizeof *key);
    double *tmp = malloc(4 * n * sizeof *tmp);
    if (!key || !tmp)
        die("allocation", "out of memory");
    for (size_t i = 0; i < n; ++i) {
        int32_t cx = (int32_t)(pos[2 * i] / w), cy = (int32_t)(pos[2 * i + 1] / w);
        cx = cx >= nc ? nc - 1 : cx;
        cy = cy >= nc ? nc - 1 : cy;
        key[i].cell = (int64_t)cy * nc + cx;
        key[i].i = i;
    }
    qsort(key, n, sizeof *key, cmp_key);
    memcpy(tmp, pos, 2 * n * sizeof *tmp);
    memcpy(tmp + 2 * n, vel, 2 * n * sizeof *tmp);
    for (size_t k = 0; k < n; ++k)
        for (int a = 0; a < 2; ++a) {
            pos[2 * k + a] = tmp[2 * key[k].i + a];
            vel[2 * k + a] = tmp[2 * n + 2 * key[k].i + a];
        }
    free(key);
    free(tmp);
}

static edmd_sim *lib_create(size_t n, double L, double radius, const double *pos,
                            const double *vel)
{
    char msg[512];
    edmd_def def = edmd_default_def();
    def.n = n;
    def.positions = pos;
    def.velocities = vel;
    def.radius = radius;
    def.box[0] = def.box[1] = L;
    def.periodic = EDMD_PERIODIC_X | EDMD_PERIODIC_Y;
    edmd_sim *sim;
    if (edmd_create(&def, &sim, msg, sizeof msg))
        die("create", msg);
    return sim;
}

static void lib_run_mean(edmd_sim *sim, double mean)
{
    edmd_stop stop = edmd_default_stop();
    stop.use_mean_collisions = 1;
    stop.mean_collisions = mean;
    if (edmd_run(sim, &stop, NULL))
        die("edmd_run", edmd_last_error(sim));
}

typedef struct result {
    double rate, mft, drift, overlap, list_len, skin_per_coll, invalid_per_coll,
        scanned_per_coll, rebuild_cand;
} result;

static result measure_lib(size_t n, double phi, uint64_t seed, double equil, double meas)
{
    double L, radius;
    double *pos = malloc(2 * n * sizeof *pos), *vel = malloc(2 * n * sizeof *vel);
    if (!pos || !vel)
        die("allocation", "out of memory");
    initial(n, phi, seed, &L, &radius, pos, vel);
    edmd_sim *sim = lib_create(n, L, radius, pos, vel);
    lib_run_mean(sim, equil);
    edmd_stats a, b;
    edmd_get_stats(sim, &a);
    double t0 = now_s();
    lib_run_mean(sim, equil + meas);
    double sec = now_s() - t0;
    edmd_get_stats(sim, &b);
    result r;
    memset(&r, 0, sizeof r);
    double coll = (double)(b.n_collisions - a.n_collisions);
    r.rate = coll / sec;
    r.mft = (b.time - a.time) * (double)n / (2.0 * coll);
    r.drift = (b.kinetic_energy - b.initial_kinetic_energy) / b.initial_kinetic_energy;
    edmd_get_positions(sim, pos);
    r.overlap = max_overlap(n, pos, L, 2.0 * radius);
    r.invalid_per_coll = (double)(b.n_invalid - a.n_invalid) / coll;
    r.skin_per_coll = (double)(b.n_cell_crossings - a.n_cell_crossings) / coll;
    edmd_free(sim);
    free(pos);
    free(vel);
    return r;
}

static result measure_nl(size_t n, double phi, uint64_t seed, double skin, int cap, double equil,
                         double meas, long *list_bad)
{
    double L, radius;
    double *pos = malloc(2 * n * sizeof *pos), *vel = malloc(2 * n * sizeof *vel);
    if (!pos || !vel)
        die("allocation", "out of memory");
    initial(n, phi, seed, &L, &radius, pos, vel);
    nl s;
    nl_init(&s, n, L, radius, skin, cap, pos, vel);
    double e0 = nl_energy(&s);
    nl_run(&s, (uint64_t)(equil * (double)n / 2.0), -1.0);
    uint64_t c0 = s.n_coll, sk0 = s.n_skin, in0 = s.n_invalid, sc0 = s.n_scanned,
             rc0 = s.n_rebuild_cand;
    double tm0 = s.time;
    double t0 = now_s();
    nl_run(&s, (uint64_t)(meas * (double)n / 2.0), -1.0);
    double sec = now_s() - t0;
    result r;
    double coll = (double)(s.n_coll - c0);
    r.rate = coll / sec;
    r.mft = (s.time - tm0) * (double)n / (2.0 * coll);
    r.drift = (nl_energy(&s) - e0) / e0;
    long tot = 0;
    for (size_t i = 0; i < n; ++i)
        tot += s.d[i].nn;
    r.list_len = (double)tot / (double)n;
    r.skin_per_coll = (double)(s.n_skin - sk0) / coll;
    r.invalid_per_coll = (double)(s.n_invalid - in0) / coll;
    r.scanned_per_coll = (double)(s.n_scanned - sc0) / coll;
    r.rebuild_cand = (double)(s.n_rebuild_cand - rc0) / (double)(s.n_skin - sk0);
    nl_positions(&s, pos);
    r.overlap = max_overlap(n, pos, L, s.R);
    if (list_bad)
        *list_bad = check_lists(&s);
    nl_free(&s);
    free(pos);
    free(vel);
    return r;
}

/* ---- checks */

/* Same initial state in both engines, run to the same time: collision counts must agree
 * exactly and positions to round-off amplified by the chaos of a few collisions per disc. */
static int check_trajectories(size_t n, double phi, double skin, int cap, double mean)
{
    double L, radius;
    double *pos = malloc(2 * n * sizeof *pos), *vel = malloc(2 * n * sizeof *vel);
    double *p_lib = malloc(2 * n * sizeof *p_lib), *p_nl = malloc(2 * n * sizeof *p_nl);
    if (!pos || !vel || !p_lib || !p_nl)
        die("allocation", "out of memory");
    initial(n, phi, 7, &L, &radius, pos, vel);
    edmd_sim *sim = lib_create(n, L, radius, pos, vel), *probe;
    if (edmd_clone(sim, &probe))
        die("clone", "failed");
    lib_run_mean(probe, mean);
    double T = 0.999 * edmd_time(probe);
    edmd_free(probe);
    edmd_stop stop = edmd_default_stop();
    stop.use_until = 1;
    stop.until = T;
    if (edmd_run(sim, &stop, NULL))
        die("edmd_run", edmd_last_error(sim));
    edmd_stats st;
    edmd_get_stats(sim, &st);
    edmd_get_positions(sim, p_lib);
    nl s;
    nl_init(&s, n, L, radius, skin, cap, pos, vel);
    nl_run(&s, 0, T);
    nl_positions(&s, p_nl);
    double worst = 0.0;
    for (size_t k = 0; k < 2 * n; ++k) {
        double d = fabs(min_image(p_nl[k] - p_lib[k], L, 0.5 * L));
        worst = d > worst ? d : worst;
    }
    printf("trajectory check N=%zu phi=%.2f skin=%.2f: t=%.6g, %.2f collisions per disc, "
           "collisions lib %llu nlist %llu, max |dx| %.3e diameters\n",
           n, phi, skin, T, 2.0 * (double)st.n_collisions / (double)n,
           (unsigned long long)st.n_collisions, (unsigned long long)s.n_coll,
           worst / (2.0 * radius));
    int ok = st.n_collisions == s.n_coll && worst < 1e-6 * radius;
    edmd_free(sim);
    nl_free(&s);
    free(pos);
    free(vel);
    free(p_lib);
    free(p_nl);
    return ok;
}

static double median(double *v, int k);

/* Interleaved A/B timing for a loaded machine: one equilibrated system per engine, then
 * `pairs` alternating segments of `seg` collisions each (library, then each skin), and the
 * median over pairs of the per-pair rate ratio. */
#define MAX_PAIRS 64
static void ab(size_t n, double phi, const double *skins, int nskin, int cap, double equil,
               int pairs, double seg, uint64_t seed)
{
    double L, radius;
    double *pos = malloc(2 * n * sizeof *pos), *vel = malloc(2 * n * sizeof *vel);
    if (!pos || !vel)
        die("allocation", "out of memory");
    initial(n, phi, seed, &L, &radius, pos, vel);
    edmd_sim *sim = lib_create(n, L, radius, pos, vel);
    lib_run_mean(sim, equil);
    static nl s[MAX_SKINS];
    for (int k = 0; k < nskin; ++k) {
        nl_init(&s[k], n, L, radius, skins[k], cap, pos, vel);
        nl_run(&s[k], (uint64_t)(equil * (double)n / 2.0), -1.0);
    }
    static double rl[MAX_PAIRS], rn[MAX_SKINS][MAX_PAIRS], q[MAX_SKINS][MAX_PAIRS];
    edmd_stop stop = edmd_default_stop();
    stop.use_collisions = 1;
    stop.collisions = (uint64_t)seg;
    for (int p = 0; p < pairs; ++p) {
        double t0 = now_s();
        if (edmd_run(sim, &stop, NULL))
            die("edmd_run", edmd_last_error(sim));
        rl[p] = seg / (now_s() - t0);
        for (int k = 0; k < nskin; ++k) {
            t0 = now_s();
            nl_run(&s[k], (uint64_t)seg, -1.0);
            rn[k][p] = seg / (now_s() - t0);
            q[k][p] = rn[k][p] / rl[p];
        }
    }
    edmd_stats st;
    edmd_get_stats(sim, &st);
    printf("A/B N=%zu phi=%.2f: %d pairs of %.0f collisions; library median %.3f M coll/s\n", n,
           phi, pairs, seg, median(rl, pairs) / 1e6);
    for (int k = 0; k < nskin; ++k) {
        double e = nl_energy(&s[k]);
        double e0 = st.initial_kinetic_energy;
        double mr = median(rn[k], pairs), mq = median(q[k], pairs); /* sorts q[k] */
        printf("  skin %.2f: median %.3f M coll/s, median ratio %.3f (min %.3f max %.3f), "
               "energy vs library's initial %.1e\n",
               skins[k], mr / 1e6, mq, q[k][0], q[k][pairs - 1], (e - e0) / e0);
        nl_free(&s[k]);
    }
    edmd_free(sim);
    free(pos);
    free(vel);
}

static double median(double *v, int k)
{
    qsort(v, (size_t)k, sizeof *v, cmp_double);
    return k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
}

int main(int argc, char **argv)
{
    size_t n = 10000;
    double phi = 0.6, equil = 10.0, meas = -1.0;
    double skins[MAX_SKINS] = {0.05, 0.1, 0.2, 0.3};
    int nskin = 4, reps = 3, cap = 24, check = 0, pairs = 0;
    double seg = 2e5;
    uint64_t seed = 1;
    for (int k = 1; k < argc; ++k) {
        if (!strcmp(argv[k], "--n") && k + 1 < argc)
            n = (size_t)strtod(argv[++k], NULL);
        else if (!strcmp(argv[k], "--phi") && k + 1 < argc)
            phi = atof(argv[++k]);
        else if (!strcmp(argv[k], "--equil") && k + 1 < argc)
            equil = atof(argv[++k]);
        else if (!strcmp(argv[k], "--measure") && k + 1 < argc)
            meas = atof(argv[++k]);
        else if (!strcmp(argv[k], "--repeats") && k + 1 < argc)
            reps = atoi(argv[++k]);
        else if (!strcmp(argv[k], "--cap") && k + 1 < argc)
            cap = atoi(argv[++k]);
        else if (!strcmp(argv[k], "--seed") && k + 1 < argc)
            seed = strtoull(argv[++k], NULL, 10);
        else if (!strcmp(argv[k], "--ab") && k + 1 < argc)
            pairs = atoi(argv[++k]);
        else if (!strcmp(argv[k], "--segment") && k + 1 < argc)
            seg = atof(argv[++k]);
        else if (!strcmp(argv[k], "--check"))
            check = 1;
        else if (!strcmp(argv[k], "--skins") && k + 1 < argc) {
            char *p = argv[++k];
            nskin = 0;
            while (*p && nskin < MAX_SKINS) {
                skins[nskin++] = strtod(p, &p);
                if (*p == ',')
                    ++p;
            }
        } else {
            fprintf(stderr, "usage: %s [--n N] [--phi F] [--skins a,b,..] [--repeats R] "
                            "[--equil C] [--measure C] [--cap K] [--seed S] [--check] "
                            "[--ab PAIRS] [--segment COLL]\n",
                    argv[0]);
            return 2;
        }
    }
    if (cap < 1 || cap > CAP_MAX || reps < 1 || reps > MAX_REP || nskin < 1)
        die("arguments", "cap in 1..64, repeats in 1..9, at least one skin");
    if (meas < 0.0)
        meas = 4e6 / (double)n > 5.0 ? 4e6 / (double)n : 5.0;

    if (pairs > 0) {
        if (pairs > MAX_PAIRS)
            die("arguments", "at most 64 pairs");
        ab(n, phi, skins, nskin, cap, equil, pairs, seg, seed);
        return 0;
    }
    if (check) {
        int ok = 1;
        for (int k = 0; k < nskin; ++k)
            ok &= check_trajectories(n, phi, skins[k], cap, 2.0);
        printf("trajectory agreement: %s\n", ok ? "PASS" : "FAIL");
        if (!ok)
            return 1;
    }

    double lib_rate[MAX_REP], lib_mft[MAX_REP], nl_rate[MAX_SKINS][MAX_REP],
        ratio[MAX_SKINS][MAX_REP], nl_mft[MAX_SKINS][MAX_REP];
    result last[MAX_SKINS];
    result lib_last;
    double worst_drift = 0.0, worst_overlap = 0.0, lib_worst_drift = 0.0,
           lib_worst_overlap = 0.0;
    long bad_total = 0;
    for (int r = 0; r < reps; ++r) {
        uint64_t sd = seed + 100u * (uint64_t)r;
        result a = measure_lib(n, phi, sd, equil, meas);
        lib_last = a;
        printf("rep %d lib      : %.3f M coll/s, mft %.6g, drift %.1e, overlap %.1e, "
               "crossings/coll %.3f, invalid/coll %.3f\n",
               r, a.rate / 1e6, a.mft, a.drift, a.overlap, a.skin_per_coll,
               a.invalid_per_coll);
        fflush(stdout);
        result nlr[MAX_SKINS];
        for (int k = 0; k < nskin; ++k) {
            long bad = 0;
            result b = measure_nl(n, phi, sd, skins[k], cap, equil, meas, check ? &bad : NULL);
            nlr[k] = b;
            nl_rate[k][r] = b.rate;
            nl_mft[k][r] = b.mft;
            last[k] = b;
            bad_total += bad;
            worst_drift = fabs(b.drift) > worst_drift ? fabs(b.drift) : worst_drift;
            worst_overlap = b.overlap > worst_overlap ? b.overlap : worst_overlap;
            printf("rep %d skin %.2f: %.3f M coll/s, mft %.6g, drift %.1e, overlap "
                   "%.1e, list %.2f, skin exits/coll %.3f, invalid/coll %.3f, pairs "
                   "tested/coll %.2f, rebuild candidates %.1f%s\n",
                   r, skins[k], b.rate / 1e6, b.mft, b.drift, b.overlap,
                   b.list_len, b.skin_per_coll, b.invalid_per_coll, b.scanned_per_coll,
                   b.rebuild_cand, check ? (bad ? ", LIST INVARIANTS BROKEN" : ", lists ok") : "");
            fflush(stdout);
        }
        /* the library once more after the prototype runs: the ratio is taken against the
         * geometric mean of the two, so that a drift of the machine's load cancels */
        result a2 = measure_lib(n, phi, sd + 1000u, equil, meas);
        printf("rep %d lib again: %.3f M coll/s, mft %.6g, drift %.1e, overlap %.1e\n", r,
               a2.rate / 1e6, a2.mft, a2.drift, a2.overlap);
        fflush(stdout);
        double lr = sqrt(a.rate * a2.rate);
        lib_rate[r] = lr;
        lib_mft[r] = 0.5 * (a.mft + a2.mft);
        lib_worst_drift = fmax(lib_worst_drift, fmax(fabs(a.drift), fabs(a2.drift)));
        lib_worst_overlap = fmax(lib_worst_overlap, fmax(a.overlap, a2.overlap));
        for (int k = 0; k < nskin; ++k)
            ratio[k][r] = nlr[k].rate / lr;
    }
    (void)lib_last;
    double lm = median(lib_rate, reps), lmft = median(lib_mft, reps);
    printf("\nSUMMARY N=%zu phi=%.2f, %d repeats, %.0f collisions measured each\n", n, phi, reps,
           meas * (double)n / 2.0);
    printf("| engine | M coll/s (median) | ratio to lib (median of same-run) | mean free time "
           "(median) | list | skin exits/coll |\n");
    printf("| library | %.3f | 1 | %.6g | - | - |\n", lm / 1e6, lmft);
    for (int k = 0; k < nskin; ++k) {
        double nm = median(nl_rate[k], reps), rm = median(ratio[k], reps),
               mm = median(nl_mft[k], reps);
        printf("| nlist skin %.2f | %.3f | %.3f | %.6g (%+.2f %%) | %.2f | %.3f |\n", skins[k],
               nm / 1e6, rm, mm, 100.0 * (mm / lmft - 1.0), last[k].list_len,
               last[k].skin_per_coll);
    }
    printf("nlist: worst |energy drift| %.2e, worst overlap %.2e%s; library: %.2e, %.2e\n",
           worst_drift, worst_overlap,
           check ? (bad_total ? ", LIST INVARIANTS BROKEN" : ", list invariants ok") : "",
           lib_worst_drift, lib_worst_overlap);
    return 0;
}
