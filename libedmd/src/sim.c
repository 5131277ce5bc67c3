/* Handle lifecycle, validation of input, state access, error messages. */
#include "internal.h"
#include "hot.h"
#include "predict.h"
#include "reorder.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Input discs may overlap each other or a wall by this fraction of the contact distance
 * (round-off of a state the engine wrote out is some 1e-16; this leaves a wide margin). */
#define INPUT_TOLERANCE 1e-9

/* Largest N: indices are int32_t, and every per-disc array must be addressable. */
#define MAX_DISCS ((size_t)INT32_MAX - 1)

static const char *const status_text[] = {
    "success",
    "invalid argument",
    "out of memory",
    "no discs (N = 0)",
    "a value is NaN or infinite",
    "a radius is not positive",
    "a mass is not positive",
    "a restitution or tangential factor is outside [0, 1]",
    "the TC-model time t_c is negative",
    "the box is not larger than a disc, or a side is not positive",
    "a periodic box is too small for the cell grid",
    "a disc lies outside the box or crosses a wall",
    "two discs overlap",
    "the packing fraction cannot be reached",
    "no stop criterion given",
    "contradictory or impossible stop criterion",
    "inelastic collapse; set a TC-model time t_c > 0",
    "buffer too small",
    "snapshot corrupted or truncated",
    "snapshot of an incompatible version",
    "interrupted",
    "input/output error",
    "no progress: the discs are jammed (many events, no time)",
    "a length, speed, mass or energy is outside the safe range of double precision",
};

const char *edmd_version(void) { return "0.1.0"; }

const char *edmd_strerror(int code)
{
    if (code < 0 || (size_t)code >= sizeof status_text / sizeof status_text[0])
        return "unknown status code";
    return status_text[code];
}

int edmd__fail(edmd_sim *sim, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(sim->err, sizeof sim->err, fmt, ap);
    va_end(ap);
    return code;
}

int edmd__message(char *msg, size_t msg_size, int code, const char *fmt, ...)
{
    if (msg && msg_size) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, msg_size, fmt, ap);
        va_end(ap);
    }
    return code;
}

const char *edmd_last_error(const edmd_sim *sim) { return sim ? sim->err : "NULL handle"; }

edmd_def edmd_default_def(void)
{
    edmd_def d;
    memset(&d, 0, sizeof d);
    d.radius = 0.0;
    d.mass = 1.0;
    d.box[0] = d.box[1] = 1.0;
    d.periodic = 0;
    d.restitution = 1.0;
    d.wall_restitution = 1.0;
    d.wall_tangential = 1.0;
    d.tc = 0.0;
    return d;
}

edmd_stop edmd_default_stop(void)
{
    edmd_stop s;
    memset(&s, 0, sizeof s);
    return s;
}

/* The allocation of one row of the per-disc table (internal.h) of `bytes` bytes. */
#define ALLOC_PLAIN(name, bytes) sim->name = malloc(bytes);
#define ALLOC_HOT(name, bytes) sim->name = edmd__alloc_hot(bytes);
/* 64-byte alignment by hand (C99 has no aligned_alloc): one record, one cache line. */
#define ALLOC_LINE(name, bytes)                                                             \
    sim->name##_block = edmd__alloc_hot((bytes) + 63);                                      \
    if (sim->name##_block)                                                                  \
        sim->name = (void *)((char *)sim->name##_block +                                    \
                             ((64 - (uintptr_t)sim->name##_block % 64) % 64));
#define ALLOC_ARRAY(name, type, k, alloc, snap)                                             \
    ALLOC_##alloc(name, (k) * n * sizeof *sim->name) ok = ok && sim->name;

edmd_sim *edmd__alloc_sim(size_t n)
{
    edmd_sim *sim = calloc(1, sizeof *sim);
    if (!sim)
        return NULL;
    sim->n = n;
    sim->queue.root = -1;
    int ok = 1;
    EDMD__PER_DISC(ALLOC_ARRAY, EDMD__SKIP_FIELD)
    if (!ok) {
        edmd_free(sim);
        return NULL;
    }
    return sim;
}

#define FREE_PLAIN(name) free(sim->name);
#define FREE_HOT(name) free(sim->name);
#define FREE_LINE(name) free(sim->name##_block);
#define FREE_ARRAY(name, type, k, alloc, snap) FREE_##alloc(name)

void edmd_free(edmd_sim *sim)
{
    if (!sim)
        return;
    EDMD__PER_DISC(FREE_ARRAY, EDMD__SKIP_FIELD)
    edmd__queue_free(&sim->queue);
    edmd__grid_free(&sim->grid);
    free(sim);
}

static int check_unit_interval(double v, const char *what, char *msg, size_t msg_size)
{
    if (!isfinite(v))
        return edmd__message(msg, msg_size, EDMD_ENONFINITE, "%s = %g is not finite", what, v);
    if (v < 0.0 || v > 1.0)
        return edmd__message(msg, msg_size, EDMD_ERESTITUTION, "%s = %.17g is outside [0, 1]", what,
                        v);
    return EDMD_OK;
}

int edmd__check_params(double restitution, double wall_restitution, double wall_tangential,
                       double tc, char *msg, size_t msg_size)
{
    int s;
    if ((s = check_unit_interval(restitution, "restitution", msg, msg_size)) != EDMD_OK ||
        (s = check_unit_interval(wall_restitution, "wall restitution", msg, msg_size)) != EDMD_OK ||
        (s = check_unit_interval(wall_tangential, "wall tangential factor", msg, msg_size)) !=
            EDMD_OK)
        return s;
    if (!isfinite(tc))
        return edmd__message(msg, msg_size, EDMD_ENONFINITE, "t_c = %g is not finite", tc);
    if (tc < 0.0)
        return edmd__message(msg, msg_size, EDMD_ETC, "t_c = %.17g is negative; it must be >= 0", tc);
    return EDMD_OK;
}

int edmd__check_box(const double box[2], unsigned periodic, char *msg, size_t msg_size)
{
    if (periodic & ~(unsigned)(EDMD_PERIODIC_X | EDMD_PERIODIC_Y))
        return edmd__message(msg, msg_size, EDMD_EINVAL, "periodic mask %u has unknown bits",
                        periodic);
    for (int a = 0; a < 2; ++a) {
        if (!isfinite(box[a]))
            return edmd__message(msg, msg_size, EDMD_ENONFINITE, "box side L%c = %g is not finite",
                            a ? 'y' : 'x', box[a]);
        if (!(box[a] > 0.0))
            return edmd__message(msg, msg_size, EDMD_EBOX, "box side L%c = %.17g is not positive",
                            a ? 'y' : 'x', box[a]);
    }
    return EDMD_OK;
}

int edmd__check_disc(const double box[2], unsigned periodic, size_t i, edmd__disc *d, double m,
                     int64_t image[2], char *msg, size_t msg_size)
{
    static const char axis_name[2] = {'x', 'y'};
    static const char *const wall_name[4] = {"left", "right", "bottom", "top"};
    double pos[2] = {d->x, d->y}, vel[2] = {d->vx, d->vy};
    for (int a = 0; a < 2; ++a) {
        if (!isfinite(pos[a]))
            return edmd__message(msg, msg_size, EDMD_ENONFINITE, "disc %zu: position %c = %g is not finite",
                            i, axis_name[a], pos[a]);
        if (!isfinite(vel[a]))
            return edmd__message(msg, msg_size, EDMD_ENONFINITE, "disc %zu: velocity %c = %g is not finite",
                            i, axis_name[a], vel[a]);
    }
    if (!isfinite(d->r))
        return edmd__message(msg, msg_size, EDMD_ENONFINITE, "disc %zu: radius = %g is not finite", i, d->r);
    if (!(d->r > 0.0))
        return edmd__message(msg, msg_size, EDMD_ERADIUS, "disc %zu: radius = %.17g is not positive", i,
                        d->r);
    if (!isfinite(m))
        return edmd__message(msg, msg_size, EDMD_ENONFINITE, "disc %zu: mass = %g is not finite", i, m);
    if (!(m > 0.0))
        return edmd__message(msg, msg_size, EDMD_EMASS, "disc %zu: mass = %.17g is not positive", i, m);
    for (int a = 0; a < 2; ++a) {
        double L = box[a];
        if (periodic & (1u << a)) {
            if (!(2.0 * d->r < L))
                return edmd__message(msg, msg_size, EDMD_EBOX,
                                "disc %zu: diameter %.17g is not smaller than the periodic box "
                                "side L%c = %.17g",
                                i, 2.0 * d->r, axis_name[a], L);
            double x = pos[a];
            if (x < 0.0 || x >= L) {
                double k = floor(x / L);
                x -= L * k;
                if (x >= L) { /* x was a hair below a multiple of L */
                    x = 0.0;
                    k += 1.0;
                } else if (x < 0.0) {
                    x = 0.0;
                }
                if (!(fabs(k) < 9.0e18))
                    return edmd__message(msg, msg_size, EDMD_EOUTSIDE,
                                    "disc %zu: centre %c = %.17g is %.3g periodic boxes away "
                                    "from the box (the image count would overflow)",
                                    i, axis_name[a], pos[a], k);
                image[a] += (int64_t)k;
            }
            pos[a] = x;
            continue;
        }
        if (image[a] != 0)
            return edmd__message(msg, msg_size, EDMD_EINVAL,
                            "disc %zu: image count %c = %lld on an axis with walls (must be 0)",
                            i, axis_name[a], (long long)image[a]);
        if (!(2.0 * d->r < L))
            return edmd__message(msg, msg_size, EDMD_EBOX,
                            "disc %zu: diameter %.17g does not fit between the walls: box side "
                            "L%c = %.17g",
                            i, 2.0 * d->r, axis_name[a], L);
        double slack = INPUT_TOLERANCE * 2.0 * d->r;
        if (pos[a] < 0.0 || pos[a] > L)
            return edmd__message(msg, msg_size, EDMD_EOUTSIDE,
                            "disc %zu: centre %c = %.17g lies outside the box [0, %.17g]", i,
                            axis_name[a], pos[a], L);
        if (pos[a] - d->r < -slack || pos[a] + d->r > L + slack)
            return edmd__message(msg, msg_size, EDMD_EOUTSIDE,
                            "disc %zu: centre %c = %.17g with radius %.17g crosses the %s wall "
                            "(the centre must lie in [r, L%c - r] = [%.17g, %.17g])",
                            i, axis_name[a], pos[a], d->r,
                            wall_name[2 * a + (pos[a] + d->r > L + slack)], axis_name[a], d->r,
                            L - d->r);
    }
    d->x = pos[0];
    d->y = pos[1];
    return EDMD_OK;
}

/* The safe range (edmd.h, edmd_create): the pair test squares lengths times speeds and the
 * energy squares speeds, so these bounds keep every such product a normal double with a
 * wide margin, where floating point is exact up to scale and a run at any scale inside them
 * is the unit-scale run, rescaled. */
#define RANGE_MIN 1e-100
#define RANGE_MAX 1e100
#define RANGE_ENERGY_LOG10 250.0

int edmd__check_range(const edmd_sim *sim, char *msg, size_t msg_size)
{
    static const char axis_name[2] = {'x', 'y'};
    for (int a = 0; a < 2; ++a)
        if (!(sim->box[a] >= RANGE_MIN && sim->box[a] <= RANGE_MAX))
            return edmd__message(msg, msg_size, EDMD_ERANGE,
                                 "box side L%c = %.17g is outside the safe range [%g, %g] of "
                                 "lengths; choose units nearer the size of the system",
                                 axis_name[a], sim->box[a], RANGE_MIN, RANGE_MAX);
    double length = sim->box[0] > sim->box[1] ? sim->box[0] : sim->box[1];
    double r_min = INFINITY, v_max = 0.0;
    size_t i_r = 0, i_v = 0;
    for (size_t i = 0; i < sim->n; ++i) {
        const edmd__disc *d = &sim->disc[i];
        double m = sim->tally[i].mass, v = fabs(d->vx) > fabs(d->vy) ? fabs(d->vx) : fabs(d->vy);
        if (!(d->r >= RANGE_MIN && d->r <= RANGE_MAX))
            return edmd__message(msg, msg_size, EDMD_ERANGE,
                                 "disc %d: radius %.17g is outside the safe range [%g, %g] of "
                                 "lengths; choose units nearer the size of the discs",
                                 (int)sim->id[i], d->r, RANGE_MIN, RANGE_MAX);
        if (!(m >= RANGE_MIN && m <= RANGE_MAX))
            return edmd__message(msg, msg_size, EDMD_ERANGE,
                                 "disc %d: mass %.17g is outside the safe range [%g, %g] of "
                                 "masses; choose a mass unit nearer the discs' masses",
                                 (int)sim->id[i], m, RANGE_MIN, RANGE_MAX);
        if (d->r < r_min) {
            r_min = d->r;
            i_r = i;
        }
        if (v > v_max) {
            v_max = v;
            i_v = i;
        }
    }
    if (v_max == 0.0)
        return EDMD_OK; /* at rest: no products of speeds */
    if (!(v_max * length <= RANGE_MAX))
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "disc %d: speed %.17g times the box side %.17g is %.3g, above the "
                             "safe %g (the collision test squares length x speed); choose a time "
                             "unit nearer the time the discs take to cross the box",
                             (int)sim->id[i_v], v_max, length, v_max * length, RANGE_MAX);
    if (!(v_max * r_min >= RANGE_MIN))
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "the largest speed %.17g (disc %d) times the smallest radius %.17g "
                             "(disc %d) is %.3g, below the safe %g (the collision test squares "
                             "length x speed); choose a time unit nearer the time a disc takes "
                             "to move its radius",
                             v_max, (int)sim->id[i_v], r_min, (int)sim->id[i_r], v_max * r_min,
                             RANGE_MIN);
    /* the energy in units of v_max^2, which cannot overflow, then its decimal exponent */
    double scaled = 0.0;
    for (size_t i = 0; i < sim->n; ++i) {
        double ux = sim->disc[i].vx / v_max, uy = sim->disc[i].vy / v_max;
        scaled += 0.5 * sim->tally[i].mass * (ux * ux + uy * uy);
    }
    double exponent = log10(scaled) + 2.0 * log10(v_max);
    if (!(fabs(exponent) <= RANGE_ENERGY_LOG10))
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "the kinetic energy, about 1e%.0f, is outside the safe range "
                             "[1e-%.0f, 1e%.0f]; choose units of mass, length or time nearer the "
                             "system's",
                             exponent, RANGE_ENERGY_LOG10, RANGE_ENERGY_LOG10);
    return EDMD_OK;
}

/* Put every disc into the cell of its centre. */
static void fill_grid(edmd_sim *sim)
{
    edmd__grid *g = &sim->grid;
    for (size_t i = 0; i < sim->n; ++i) {
        const edmd__disc *d = &sim->disc[i];
        edmd__grid_insert(g, (int32_t)i, edmd__grid_coord(d->x, g->wx, g->nx),
                          edmd__grid_coord(d->y, g->wy, g->ny));
    }
}

int edmd_create(const edmd_def *def, edmd_sim **out, char *msg, size_t msg_size)
{
    char local[EDMD__MSG];
    if (msg && msg_size)
        msg[0] = '\0';
    if (!msg || !msg_size) {
        msg = local;
        msg_size = sizeof local;
    }
    if (!out)
        return edmd__message(msg, msg_size, EDMD_EINVAL, "edmd_create: output pointer is NULL");
    *out = NULL;
    if (!def)
        return edmd__message(msg, msg_size, EDMD_EINVAL, "edmd_create: definition is NULL");
    size_t n = def->n;
    if (n == 0)
        return edmd__message(msg, msg_size, EDMD_ENODISCS, "edmd_create: N = 0; at least one disc is needed");
    if (n > MAX_DISCS)
        return edmd__message(msg, msg_size, EDMD_ENOMEM, "edmd_create: N = %zu exceeds the largest "
                        "supported number of discs, %zu", n, MAX_DISCS);
    if (!def->positions)
        return edmd__message(msg, msg_size, EDMD_EINVAL, "edmd_create: positions is NULL");
    int status = edmd__check_box(def->box, def->periodic, msg, msg_size);
    if (status != EDMD_OK)
        return status;
    status = edmd__check_params(def->restitution, def->wall_restitution, def->wall_tangential,
                                def->tc, msg, msg_size);
    if (status != EDMD_OK)
        return status;

    edmd_sim *sim = edmd__alloc_sim(n);
    double *radii = malloc(n * sizeof *radii);
    if (!sim || !radii) {
        edmd_free(sim);
        free(radii);
        return edmd__message(msg, msg_size, EDMD_ENOMEM, "edmd_create: out of memory for N = %zu discs", n);
    }
    sim->box[0] = def->box[0];
    sim->box[1] = def->box[1];
    sim->periodic = def->periodic;
    sim->restitution = def->restitution;
    sim->wall_restitution = def->wall_restitution;
    sim->wall_tangential = def->wall_tangential;
    sim->tc = def->tc;
    sim->time = 0.0;
    sim->origin = 0.0;

    edmd__sum energy = {0.0, 0.0};
    for (size_t i = 0; i < n; ++i) {
        edmd__disc *d = &sim->disc[i];
        d->x = def->positions[2 * i];
        d->y = def->positions[2 * i + 1];
        d->vx = def->velocities ? def->velocities[2 * i] : 0.0;
        d->vy = def->velocities ? def->velocities[2 * i + 1] : 0.0;
        d->t = 0.0;
        d->r = def->radii ? def->radii[i] : def->radius;
        radii[i] = d->r;
        sim->tally[i].mass = def->masses ? def->masses[i] : def->mass;
        sim->species[i] = def->species ? def->species[i] : 0;
        sim->id[i] = (int32_t)i;
        sim->image[2 * i] = def->images ? def->images[2 * i] : 0;
        sim->image[2 * i + 1] = def->images ? def->images[2 * i + 1] : 0;
        status = edmd__check_disc(def->box, def->periodic, i, d, sim->tally[i].mass,
                                  &sim->image[2 * i], msg, msg_size);
        if (status != EDMD_OK)
            goto fail;
        d->version = 0;
        /* no event yet; reordering before the first predictions remaps these indices */
        memset(&sim->event[i], 0, sizeof sim->event[i]);
        sim->event[i].pair_partner = -1;
        sim->tally[i].n_coll = sim->n_wall[i] = 0;
        sim->tally[i].t_last = -INFINITY;
        sim->tally[i].tiny_streak = 0;
        edmd__sum_add(&energy, 0.5 * sim->tally[i].mass * (d->vx * d->vx + d->vy * d->vy));
    }
    sim->ledger.initial_kinetic_energy = edmd__sum_value(&energy);
    status = edmd__check_range(sim, msg, msg_size);
    if (status != EDMD_OK)
        goto fail;

    int g = edmd__grid_init(&sim->grid, n, radii, sim->box, sim->periodic, &sim->disc[0].cell,
                            sizeof *sim->disc, msg, msg_size);
    if (g == -2) {
        status = EDMD_EGRID;
        goto fail;
    }
    if (g != 0 || edmd__queue_init(&sim->queue, n) != 0) {
        status = edmd__message(msg, msg_size, EDMD_ENOMEM, "edmd_create: out of memory for N = %zu discs", n);
        goto fail;
    }
    fill_grid(sim);
    for (size_t i = 0; i < n; ++i) {
        double dist;
        int32_t j = edmd__find_overlap(sim, (int32_t)i, INPUT_TOLERANCE, &dist);
        if (j >= 0) {
            double R = sim->disc[i].r + sim->disc[j].r;
            status = edmd__message(msg, msg_size, EDMD_EOVERLAP,
                              "discs %zu and %d overlap: centre distance %.17g < r_%zu + r_%d = "
                              "%.17g (overlap %.3g of the contact distance)",
                              i, (int)j, dist, i, (int)j, R, (R - dist) / R);
            goto fail;
        }
    }
    for (size_t i = 0; i < n; ++i)
        edmd__queue_insert(&sim->queue, (int32_t)i, INFINITY);
    /* Overlaps are reported above in the caller's numbering; from here on it is spatial. */
    if (n >= EDMD__REORDER_MIN_N)
        edmd__reorder(sim);
    sim->next_reorder = (uint64_t)n * EDMD__REORDER_EVERY;
    edmd__set_recheck(sim);
    for (size_t i = 0; i < n; ++i)
        edmd__predict(sim, (int32_t)i);
    edmd__set_prefetch(sim);
    edmd__queue_retune(&sim->queue);
    free(radii);
    *out = sim;
    return EDMD_OK;
fail:
    free(radii);
    edmd_free(sim);
    return status;
}

int edmd_clone(const edmd_sim *src, edmd_sim **out)
{
    if (!out)
        return EDMD_EINVAL;
    *out = NULL;
    if (!src)
        return EDMD_EINVAL;
    size_t n = src->n;
    edmd_sim *sim = edmd__alloc_sim(n);
    if (!sim)
        return EDMD_ENOMEM;
    edmd_sim keep = *sim;
    *sim = *src; /* scalars, parameters, ledger */
#define KEEP_PLAIN(name)
#define KEEP_HOT(name)
#define KEEP_LINE(name) sim->name##_block = keep.name##_block;
#define COPY_ARRAY(name, type, k, alloc, snap)                                              \
    KEEP_##alloc(name) sim->name = keep.name;                                               \
    memcpy(sim->name, src->name, (k) * n * sizeof *src->name);
    EDMD__PER_DISC(COPY_ARRAY, EDMD__SKIP_FIELD)
    memset(&sim->queue, 0, sizeof sim->queue);
    memset(&sim->grid, 0, sizeof sim->grid);
    if (edmd__queue_copy(&sim->queue, &src->queue) != 0 ||
        edmd__grid_copy(&sim->grid, &src->grid, &sim->disc[0].cell) != 0) {
        edmd_free(sim);
        return EDMD_ENOMEM;
    }
    sim->interrupt = 0;
    *out = sim;
    return EDMD_OK;
}

/* Advance every disc to time t (no event lies before t). */
void edmd__sync_all(edmd_sim *sim, double t)
{
    for (size_t i = 0; i < sim->n; ++i)
        edmd__advance(&sim->disc[i], t);
    sim->time = t;
}

size_t edmd_count(const edmd_sim *sim) { return sim ? sim->n : 0; }

double edmd_time(const edmd_sim *sim) { return sim ? edmd__now(sim) : NAN; }

/* Below this many discs the pipeline and the deferred inserts cost more than they save: the
 * hot data (~175 bytes per disc) sits in the caches and the TLB reach (bench/README.md, the
 * on/off sweep of the pipeline). */
#ifndef PREFETCH_MIN_N
#define PREFETCH_MIN_N 50000u
#endif

void edmd__set_prefetch(edmd_sim *sim) { edmd__switch_prefetch(sim, sim->n >= PREFETCH_MIN_N); }

void edmd__switch_prefetch(edmd_sim *sim, int on)
{
    sim->prefetch = EDMD__HAVE_PREFETCH && on;
    edmd__queue_defer(&sim->queue, on);
    sim->pipe_at = 0;
    for (unsigned k = 0; k < EDMD__PIPE; ++k)
        sim->pipe[k] = -1;
}

#if EDMD__HAVE_PREFETCH
/* The prefetch pipeline (edmd__prefetch_step). Every event, the queue's lookahead names one
 * disc whose event lies one to three buckets ahead (16-64 events for most), and four stages
 * run on the discs named 0, PIPE_GAP, 2 PIPE_GAP and 3 PIPE_GAP steps earlier, each reading
 * only what the stage before brought in: the disc's record and event; the partner's record
 * and queue node and both discs' counters; the cell slots of the union of both 3 x 3 blocks;
 * the records of the discs in those slots. At N = 1e6 each of these is otherwise a miss of
 * ~190 ns here, and a bucket's worth issued at once (as first done) queued up behind the few
 * line-fill buffers of the core. */
#ifndef PIPE_GAP
#define PIPE_GAP 3u
#endif
/* A function that only prefetches looks pure to GCC, and a call whose result is unused is then
 * dropped: the stages are inlined into edmd__prefetch_step, which has side effects. */
#define STAGE static inline __attribute__((always_inline)) void
#ifndef EDMD__PF_LOC
#define EDMD__PF_LOC 2
#endif
#define PREFETCH(p) __builtin_prefetch((p), 0, EDMD__PF_LOC)
#define PREFETCH_W(p) __builtin_prefetch((p), 1, EDMD__PF_LOC)

STAGE stage_record(const edmd_sim *sim, int32_t i)
{
    PREFETCH(&sim->disc[i]);
    PREFETCH(&sim->event[i]);
}

/* The cells disc i's event will scan: rows y0..y1 by columns x0..x1, the union of the 3 x 3
 * blocks around its own cell and its partner's (or the cell it crosses into), clamped into
 * the grid. */
static inline __attribute__((always_inline)) void
event_block(const edmd_sim *sim, int32_t i, int32_t *x0, int32_t *x1, int32_t *y0, int32_t *y1)
{
    const edmd__grid *g = &sim->grid;
    const edmd__event *ev = &sim->event[i];
    int32_t cx = sim->disc[i].cell.cx, cy = sim->disc[i].cell.cy, ox = cx, oy = cy;
    if (ev->kind == EDMD__EV_PAIR) {
        ox = sim->disc[ev->pair_partner].cell.cx;
        oy = sim->disc[ev->pair_partner].cell.cy;
    } else if (ev->kind == EDMD__EV_CROSS) {
        ox += ev->sub == 0 ? -1 : ev->sub == 1;
        oy += ev->sub == 2 ? -1 : ev->sub == 3;
    }
    *x0 = (cx < ox ? cx : ox) - 1;
    *x1 = (cx > ox ? cx : ox) + 1;
    *y0 = (cy < oy ? cy : oy) - 1;
    *y1 = (cy > oy ? cy : oy) + 1;
    *x0 = *x0 < 0 ? 0 : *x0;
    *y0 = *y0 < 0 ? 0 : *y0;
    *x1 = *x1 >= g->nx ? g->nx - 1 : *x1;
    *y1 = *y1 >= g->ny ? g->ny - 1 : *y1;
}

STAGE stage_partner(const edmd_sim *sim, int32_t i)
{
    int32_t partner = sim->event[i].pair_partner;
    /* what a collision reads and writes of both discs besides their records: counters, and
     * the partner's queue node, which its new prediction moves */
    int32_t j = partner >= 0 ? partner : i;
    PREFETCH_W(&sim->tally[i]);
    PREFETCH_W(&sim->tally[j]);
    PREFETCH(&sim->disc[j]);
    PREFETCH_W(&sim->queue.node[j]);
}

STAGE stage_cells(const edmd_sim *sim, int32_t i)
{
    const edmd__grid *g = &sim->grid;
    int32_t x0, x1, y0, y1;
    event_block(sim, i, &x0, &x1, &y0, &y1);
    for (int32_t y = y0; y <= y1; ++y) {
        size_t c = (size_t)y * (size_t)g->nx;
        PREFETCH(edmd__grid_slots(g, c + (size_t)x0));
        PREFETCH(edmd__grid_slots(g, c + (size_t)x1) + EDMD__CELL_SLOTS - 1);
        PREFETCH(&g->count[c + (size_t)x0]);
    }
}

STAGE stage_neighbours(const edmd_sim *sim, int32_t i)
{
    const edmd__grid *g = &sim->grid;
    int32_t x0, x1, y0, y1;
    event_block(sim, i, &x0, &x1, &y0, &y1);
    for (int32_t y = y0; y <= y1; ++y) {
        size_t c0 = (size_t)y * (size_t)g->nx;
        for (int32_t x = x0; x <= x1; ++x) {
            const int32_t *slot = edmd__grid_slots(g, c0 + (size_t)x);
            for (int k = 0; k < g->count[c0 + (size_t)x]; ++k)
                PREFETCH(&sim->disc[slot[k]]);
        }
    }
}

void edmd__prefetch_step(edmd_sim *sim)
{
    /* a second step when the cursor is still in the bucket right after the heap's: it has
     * fallen behind and would miss that bucket's tail */
    for (int step = 0; step < 2; ++step) {
        uint32_t at = sim->pipe_at++;
        int32_t i = edmd__queue_lookahead(&sim->queue);
        sim->pipe[at % EDMD__PIPE] = i;
        if (i >= 0)
            stage_record(sim, i);
        i = sim->pipe[(at - PIPE_GAP) % EDMD__PIPE];
        if (i >= 0)
            stage_partner(sim, i);
        i = sim->pipe[(at - 2 * PIPE_GAP) % EDMD__PIPE];
        if (i >= 0)
            stage_cells(sim, i);
        i = sim->pipe[(at - 3 * PIPE_GAP) % EDMD__PIPE];
        if (i >= 0)
            stage_neighbours(sim, i);
        if (!edmd__queue_lookahead_behind(&sim->queue))
            break;
    }
}
#endif

void edmd__rebase(edmd_sim *sim)
{
    double now = edmd__now(sim);
    /* The new origin keeps 20 significant bits of the current time, so that for any later
     * time t < 2^32 origin both t - origin and (t - origin) + origin are exact. */
    int e;
    double m = frexp(now, &e);
    double origin = ldexp(floor(ldexp(m, 20)), e - 20);
    if (!(origin > sim->origin))
        return;
    double shift = origin - sim->origin;
    edmd__sync_all(sim, sim->time);
    for (size_t i = 0; i < sim->n; ++i) {
        sim->disc[i].t -= shift;
        sim->tally[i].t_last -= shift;
    }
    sim->time -= shift;
    sim->origin = origin;
    edmd__queue_shift_keys(&sim->queue, shift);
}

void edmd_get_box(const edmd_sim *sim, double box[2], unsigned *periodic)
{
    if (!sim)
        return;
    if (box) {
        box[0] = sim->box[0];
        box[1] = sim->box[1];
    }
    if (periodic)
        *periodic = sim->periodic;
}

/* x (at most one side outside [0, L), as a disc is between its crossing and the event that
 * moves it) wrapped into [0, L); *shift is the image count that the wrap adds. */
static inline double wrap(double x, double L, int *shift)
{
    *shift = 0;
    if (x < 0.0) {
        x += L;
        if (x >= L)
            x = 0.0; /* -x below round-off of L: the disc is at 0 in its own image */
        else
            *shift = -1;
    } else if (x >= L) {
        x -= L;
        *shift = 1;
    }
    return x;
}

void edmd_get_positions(const edmd_sim *sim, double *out)
{
    if (!sim || !out)
        return;
    const double t = sim->time;
    const int px = (sim->periodic & EDMD_PERIODIC_X) != 0, py = (sim->periodic & EDMD_PERIODIC_Y) != 0;
    for (size_t i = 0; i < sim->n; ++i) {
        const edmd__disc *d = &sim->disc[i];
        double dt = t - d->t;
        double x = d->x + d->vx * dt, y = d->y + d->vy * dt;
        size_t k = (size_t)sim->id[i];
        int shift;
        out[2 * k] = px ? wrap(x, sim->box[0], &shift) : x;
        out[2 * k + 1] = py ? wrap(y, sim->box[1], &shift) : y;
    }
}

void edmd_get_images(const edmd_sim *sim, int64_t *out)
{
    const double t = sim->time;
    const int px = (sim->periodic & EDMD_PERIODIC_X) != 0, py = (sim->periodic & EDMD_PERIODIC_Y) != 0;
    for (size_t i = 0; i < sim->n; ++i) {
        const edmd__disc *d = &sim->disc[i];
        double dt = t - d->t;
        size_t k = (size_t)sim->id[i];
        int sx = 0, sy = 0;
        /* the same wrap as edmd_get_positions, so that the two agree */
        if (px)
            (void)wrap(d->x + d->vx * dt, sim->box[0], &sx);
        if (py)
            (void)wrap(d->y + d->vy * dt, sim->box[1], &sy);
        out[2 * k] = sim->image[2 * i] + sx;
        out[2 * k + 1] = sim->image[2 * i + 1] + sy;
    }
}

void edmd_get_velocities(const edmd_sim *sim, double *out)
{
    if (!sim || !out)
        return;
    for (size_t i = 0; i < sim->n; ++i) {
        size_t k = (size_t)sim->id[i];
        out[2 * k] = sim->disc[i].vx;
        out[2 * k + 1] = sim->disc[i].vy;
    }
}

void edmd_get_radii(const edmd_sim *sim, double *out)
{
    if (!sim || !out)
        return;
    for (size_t i = 0; i < sim->n; ++i)
        out[sim->id[i]] = sim->disc[i].r;
}

void edmd_get_masses(const edmd_sim *sim, double *out)
{
    if (!sim || !out)
        return;
    for (size_t i = 0; i < sim->n; ++i)
        out[sim->id[i]] = sim->tally[i].mass;
}

void edmd_get_species(const edmd_sim *sim, int32_t *out)
{
    if (!sim || !out)
        return;
    for (size_t i = 0; i < sim->n; ++i)
        out[sim->id[i]] = sim->species[i];
}

void edmd_get_collision_counts(const edmd_sim *sim, uint64_t *out)
{
    if (!sim || !out)
        return;
    for (size_t i = 0; i < sim->n; ++i)
        out[sim->id[i]] = sim->tally[i].n_coll;
}

void edmd_get_wall_collision_counts(const edmd_sim *sim, uint64_t *out)
{
    if (!sim || !out)
        return;
    for (size_t i = 0; i < sim->n; ++i)
        out[sim->id[i]] = sim->n_wall[i];
}

void edmd_get_counters(const edmd_sim *sim, edmd_stats *out)
{
    if (!sim || !out)
        return;
    const edmd__ledger *l = &sim->ledger;
    memset(out, 0, sizeof *out);
    out->time = edmd__now(sim);
    out->kinetic_energy = NAN;
    out->momentum[0] = out->momentum[1] = NAN;
    out->initial_kinetic_energy = l->initial_kinetic_energy;
    out->dissipated_energy = edmd__sum_value(&l->dissipated);
    for (int w = 0; w < 4; ++w)
        for (int a = 0; a < 2; ++a)
            out->wall_impulse[w][a] = edmd__sum_value(&l->wall_impulse[w][a]);
    out->virial = edmd__sum_value(&l->virial);
    out->max_overlap = l->max_overlap;
    out->n_collisions = l->n_collisions;
    out->n_wall_collisions = l->n_wall_collisions;
    out->n_tc_elastic = l->n_tc_elastic;
    out->n_cell_crossings = l->n_cell_crossings;
    out->n_invalid = l->n_invalid;
    out->n_events = l->n_events;
}

void edmd_get_stats(const edmd_sim *sim, edmd_stats *out)
{
    if (!sim || !out)
        return;
    edmd__sum k = {0, 0}, px = {0, 0}, py = {0, 0};
    for (size_t i = 0; i < sim->n; ++i) {
        const edmd__disc *d = &sim->disc[i];
        double m = sim->tally[i].mass;
        edmd__sum_add(&k, 0.5 * m * (d->vx * d->vx + d->vy * d->vy));
        edmd__sum_add(&px, m * d->vx);
        edmd__sum_add(&py, m * d->vy);
    }
    edmd_get_counters(sim, out);
    out->kinetic_energy = edmd__sum_value(&k);
    out->momentum[0] = edmd__sum_value(&px);
    out->momentum[1] = edmd__sum_value(&py);
}

int edmd_set_restitution(edmd_sim *sim, double restitution)
{
    if (!sim)
        return EDMD_EINVAL;
    int s = edmd__check_params(restitution, 1.0, 1.0, 0.0, sim->err, sizeof sim->err);
    if (s == EDMD_OK)
        sim->restitution = restitution;
    return s;
}

int edmd_set_wall_restitution(edmd_sim *sim, double normal, double tangential)
{
    if (!sim)
        return EDMD_EINVAL;
    int s = edmd__check_params(1.0, normal, tangential, 0.0, sim->err, sizeof sim->err);
    if (s == EDMD_OK) {
        sim->wall_restitution = normal;
        sim->wall_tangential = tangential;
    }
    return s;
}

int edmd_set_tc(edmd_sim *sim, double tc)
{
    if (!sim)
        return EDMD_EINVAL;
    int s = edmd__check_params(1.0, 1.0, 1.0, tc, sim->err, sizeof sim->err);
    if (s == EDMD_OK)
        sim->tc = tc;
    return s;
}

void edmd_get_params(const edmd_sim *sim, double *restitution, double *wall_restitution,
                     double *wall_tangential, double *tc)
{
    if (!sim)
        return;
    if (restitution)
        *restitution = sim->restitution;
    if (wall_restitution)
        *wall_restitution = sim->wall_restitution;
    if (wall_tangential)
        *wall_tangential = sim->wall_tangential;
    if (tc)
        *tc = sim->tc;
}

/* FNV-1a, 64 bit (Fowler, Noll & Vo). */
static uint64_t fnv(uint64_t h, const void *data, size_t size)
{
    const unsigned char *p = data;
    for (size_t k = 0; k < size; ++k) {
        h ^= p[k];
        h *= 1099511628211ull;
    }
    return h;
}

uint64_t edmd_state_hash(const edmd_sim *sim)
{
    if (!sim)
        return 0;
    /* Each disc hashed with its caller index, combined by addition, so the result does not
     * depend on the internal (spatial) order of the discs. */
    uint64_t discs = 0;
    for (size_t i = 0; i < sim->n; ++i) {
        const edmd__disc *d = &sim->disc[i];
        double dt = sim->time - d->t;
        double s[4] = {d->x + d->vx * dt, d->y + d->vy * dt, d->vx, d->vy};
        uint64_t h = 14695981039346656037ull;
        h = fnv(h, &sim->id[i], sizeof sim->id[i]);
        h = fnv(h, s, sizeof s);
        h = fnv(h, &sim->tally[i].n_coll, sizeof sim->tally[i].n_coll);
        h = fnv(h, &sim->n_wall[i], sizeof sim->n_wall[i]);
        discs += h;
    }
    uint64_t h = 14695981039346656037ull;
    double now = edmd__now(sim);
    h = fnv(h, &now, sizeof now);
    h = fnv(h, &discs, sizeof discs);
    h = fnv(h, &sim->ledger.n_collisions, sizeof sim->ledger.n_collisions);
    h = fnv(h, &sim->ledger.n_events, sizeof sim->ledger.n_events);
    return h;
}

size_t edmd_memory_usage(const edmd_sim *sim)
{
    if (!sim)
        return 0;
    size_t n = sim->n;
#define ARRAY_BYTES(name, type, k, alloc, snap) + (k) * sizeof *sim->name
    size_t per_disc = 0 EDMD__PER_DISC(ARRAY_BYTES, EDMD__SKIP_FIELD);
    size_t queue = sizeof(edmd__qnode);
    size_t ring = sim->queue.nslot * sizeof(int32_t);
    size_t grid = 1; /* is_big; cell chain links live in the disc records */
    size_t cells = (size_t)sim->grid.nx * (size_t)sim->grid.ny * (EDMD__CELL_SLOTS * sizeof(int32_t) + 1);
    return sizeof *sim + n * (per_disc + queue + grid) + cells + ring + 63;
}
