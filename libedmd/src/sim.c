/* Handle lifecycle (create, clone, free, memory usage), validation of input, parameter
 * changes, time keeping (sync, rebase). */
#include "internal.h"
#include "hot.h"
#include "predict.h"
#include "prefetch.h"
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
    d.gravity[0] = d.gravity[1] = 0.0;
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
#define ALLOC_LAZY(name, bytes) /* (NULL: edmd__lazy_want) */
/* 64-byte alignment by hand (C99 has no aligned_alloc): one record, one cache line. */
#define ALLOC_LINE(name, bytes)                                                             \
    sim->name##_block = edmd__alloc_hot((bytes) + 63);                                      \
    if (sim->name##_block)                                                                  \
        sim->name = (void *)((char *)sim->name##_block +                                    \
                             ((64 - (uintptr_t)sim->name##_block % 64) % 64));
#define IS_LAZY_PLAIN 0
#define IS_LAZY_HOT 0
#define IS_LAZY_LINE 0
#define IS_LAZY_LAZY 1
#define ALLOC_ARRAY(name, type, k, alloc, snap, dflt)                                       \
    ALLOC_##alloc(name, (k) * n * sizeof *sim->name) ok = ok && (IS_LAZY_##alloc || sim->name);

edmd_sim *edmd__alloc_sim(size_t n)
{
    edmd_sim *sim = calloc(1, sizeof *sim);
    if (!sim)
        return NULL;
    sim->n = n;
    sim->queue.root = -1;
    edmd__guard_init(sim);
    int ok = 1;
    EDMD__PER_DISC(ALLOC_ARRAY, EDMD__SKIP_FIELD)
    if (!ok) {
        edmd_free(sim);
        return NULL;
    }
    return sim;
}

/* The image row's fill: the narrow counts of the tally. */
static void fill_image(edmd_sim *sim)
{
    for (size_t i = 0; i < sim->n; ++i)
        for (int a = 0; a < 2; ++a)
            sim->image[2 * i + a] = sim->tally[i].image[a];
}
#define FILL_species(sim)
#define FILL_n_wall(sim)
#define FILL_kick(sim)
#define FILL_image(sim) fill_image(sim);
#define WANT_PLAIN(name, type, k, dflt)
#define WANT_HOT(name, type, k, dflt)
#define WANT_LINE(name, type, k, dflt)
#define WANT_LAZY(name, type, k, dflt)                                                      \
    if ((mask & EDMD__LAZY_##name) && !sim->name) {                                         \
        size_t len = (k) * sim->n;                                                          \
        if (!(sim->name = malloc(len * sizeof *sim->name)))                                 \
            return edmd__fail(sim, EDMD_ENOMEM, "out of memory for the " #name              \
                              " array of N = %zu discs", sim->n);                          \
        for (size_t e = 0; e < len; ++e)                                                    \
            sim->name[e] = (type)(dflt);                                                    \
        FILL_##name(sim)                                                                    \
    }
#define WANT_ARRAY(name, type, k, alloc, snap, dflt) WANT_##alloc(name, type, k, dflt)

int edmd__lazy_want(edmd_sim *sim, unsigned mask)
{
    EDMD__PER_DISC(WANT_ARRAY, EDMD__SKIP_FIELD)
    return EDMD_OK;
}

int edmd__image_widen(edmd_sim *sim)
{
    int status = edmd__lazy_want(sim, EDMD__LAZY_image);
    sim->image_full = status != EDMD_OK;
    return status;
}

/* Whether LAZY row `name` may go: every element its default and nothing needing it. */
#define NEEDED_species(sim) 0
#define NEEDED_n_wall(sim) ((sim)->periodic != (EDMD_PERIODIC_X | EDMD_PERIODIC_Y))
#define NEEDED_kick(sim) ((sim)->andersen.on)
#define NEEDED_image(sim) (!narrow_images(sim))
#define SETTLE_PLAIN(name, type, k, dflt)
#define SETTLE_HOT(name, type, k, dflt)
#define SETTLE_LINE(name, type, k, dflt)
#define SETTLE_LAZY(name, type, k, dflt)                                                    \
    if (sim->name && !NEEDED_##name(sim)) {                                                 \
        int plain = 1;                                                                      \
        for (size_t e = 0; plain && e < (k) * sim->n; ++e)                                  \
            plain = sim->name[e] == (type)(dflt);                                           \
        if (plain) {                                                                        \
            free(sim->name);                                                                \
            sim->name = NULL;                                                               \
        }                                                                                   \
    }
#define SETTLE_ARRAY(name, type, k, alloc, snap, dflt) SETTLE_##alloc(name, type, k, dflt)

/* Whether every wide image count fits the tally's narrow ones (those are then filled, and
 * the wide array holds only zeros for SETTLE to drop). */
static int narrow_images(edmd_sim *sim)
{
    for (size_t e = 0; e < 2 * sim->n; ++e)
        if (!(sim->image[e] > -EDMD__IMAGE_NARROW && sim->image[e] < EDMD__IMAGE_NARROW))
            return 0;
    for (size_t i = 0; i < sim->n; ++i)
        for (int a = 0; a < 2; ++a) {
            sim->tally[i].image[a] = (int16_t)sim->image[2 * i + a];
            sim->image[2 * i + a] = 0;
        }
    return 1;
}

void edmd__lazy_settle(edmd_sim *sim)
{
    EDMD__PER_DISC(SETTLE_ARRAY, EDMD__SKIP_FIELD)
}

#define FREE_PLAIN(name) free(sim->name);
#define FREE_HOT(name) free(sim->name);
#define FREE_LAZY(name) free(sim->name);
#define FREE_LINE(name) free(sim->name##_block);
#define FREE_ARRAY(name, type, k, alloc, snap, dflt) FREE_##alloc(name)

void edmd_free(edmd_sim *sim)
{
    if (!sim)
        return;
    EDMD__PER_DISC(FREE_ARRAY, EDMD__SKIP_FIELD)
    edmd__andersen_free(&sim->andersen);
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
    /* each collision would scale a speed by v: a few take it below the safe range, where the
     * pair test's squares underflow and discs pass through each other */
    if (v > 0.0 && v < EDMD__RANGE_MIN)
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "%s = %.17g is below the safe range (0 or at least %g); use 0 for "
                             "a perfectly inelastic collision", what, v, EDMD__RANGE_MIN);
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

int edmd__check_periodic(unsigned periodic, char *msg, size_t msg_size)
{
    if (periodic & ~(unsigned)(EDMD_PERIODIC_X | EDMD_PERIODIC_Y))
        return edmd__message(msg, msg_size, EDMD_EINVAL, "periodic mask %u has unknown bits",
                        periodic);
    return EDMD_OK;
}

int edmd__check_positive(const char *what, size_t i, double v, int code, char *msg,
                         size_t msg_size)
{
    if (isfinite(v) && v > 0.0)
        return EDMD_OK;
    char who[32] = "";
    if (i != EDMD__NO_DISC)
        snprintf(who, sizeof who, "disc %zu: ", i);
    if (!isfinite(v))
        return edmd__message(msg, msg_size, EDMD_ENONFINITE, "%s%s = %g is not finite", who,
                             what, v);
    return edmd__message(msg, msg_size, code, "%s%s = %.17g is not positive", who, what, v);
}

int edmd__check_box(const double box[2], unsigned periodic, char *msg, size_t msg_size)
{
    int status = edmd__check_periodic(periodic, msg, msg_size);
    if (status != EDMD_OK)
        return status;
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
    int status = edmd__check_positive("radius", i, d->r, EDMD_ERADIUS, msg, msg_size);
    if (status != EDMD_OK ||
        (status = edmd__check_positive("mass", i, m, EDMD_EMASS, msg, msg_size)) != EDMD_OK)
        return status;
    for (int a = 0; a < 2; ++a) {
        double L = box[a];
        if (periodic & (1u << a)) {
            if (!(2.0 * d->r < L))
                return edmd__message(msg, msg_size, EDMD_EBOX,
                                "disc %zu: diameter %.17g is not smaller than the periodic box "
                                "side L%c = %.17g",
                                i, 2.0 * d->r, axis_name[a], L);
            double k;
            double x = edmd__bc_fold(L, pos[a], &k);
            if (!(fabs(k) < 9.0e18))
                return edmd__message(msg, msg_size, EDMD_EOUTSIDE,
                                "disc %zu: centre %c = %.17g is %.3g periodic boxes away "
                                "from the box (the image count would overflow)",
                                i, axis_name[a], pos[a], k);
            image[a] += (int64_t)k;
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
#define RANGE_MIN EDMD__RANGE_MIN
#define RANGE_MAX EDMD__RANGE_MAX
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

int edmd__check_initial_energy(double k, char *msg, size_t msg_size)
{
    double bound = pow(10.0, RANGE_ENERGY_LOG10) * (1.0 + 1e-12);
    if (k == 0.0 || (k >= 1.0 / bound && k <= bound))
        return EDMD_OK;
    return edmd__message(msg, msg_size, EDMD_ERANGE,
                         "initial kinetic energy %.17g is neither 0 nor inside the safe range "
                         "[1e-%.0f, 1e%.0f] of energies",
                         k, RANGE_ENERGY_LOG10, RANGE_ENERGY_LOG10);
}

int edmd__speed_in_range(const edmd_sim *sim, double vx, double vy, double m)
{
    double v = fmax(fabs(vx), fabs(vy)), length = fmax(sim->box[0], sim->box[1]);
    /* (each disc's share of the largest kinetic energy: then so is their sum) */
    double share = 0.5 * m * (vx * vx + vy * vy) * (double)sim->n;
    return v * length <= RANGE_MAX && share <= pow(10.0, RANGE_ENERGY_LOG10);
}

/* The thermal speeds sqrt(kT / m) (a normal component's standard deviation) keep this
 * margin inside the safe range of speeds: a Maxwell draw beyond 1000 of them, or the
 * largest of many below 1/1000 of them, does not happen. */
#define SPEED_MARGIN 1e3

int edmd__check_thermal(const edmd_sim *sim, double kT, const char *what, char *msg,
                        size_t msg_size)
{
    double r_min = INFINITY, m_min = INFINITY, m_max = 0.0;
    for (size_t i = 0; i < sim->n; ++i) {
        r_min = fmin(r_min, sim->disc[i].r);
        m_min = fmin(m_min, sim->tally[i].mass);
        m_max = fmax(m_max, sim->tally[i].mass);
    }
    double length = fmax(sim->box[0], sim->box[1]);
    double fast = sqrt(kT / m_min), slow = sqrt(kT / m_max);
    /* (the bounds of edmd__check_range, with the margin) */
    if (!(SPEED_MARGIN * fast * length <= RANGE_MAX) || !(slow * r_min >= SPEED_MARGIN * RANGE_MIN))
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "%s = %.17g gives thermal speeds %.3g to %.3g, outside the safe "
                             "range of speeds (with a margin of %g) for the box side %.17g and "
                             "the smallest radius %.17g; choose units nearer the system's",
                             what, kT, slow, fast, SPEED_MARGIN, length, r_min);
    return EDMD_OK;
}

void edmd__fill_grid(edmd_sim *sim)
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
    edmd__message_buffer(&msg, &msg_size, local, sizeof local);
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
    int species = 0;
    for (size_t i = 0; def->species && !species && i < n; ++i)
        species = def->species[i] != 0;
    if (!sim || !radii ||
        edmd__lazy_want(sim, (species ? EDMD__LAZY_species : 0u) |
                                 (def->periodic != (EDMD_PERIODIC_X | EDMD_PERIODIC_Y)
                                      ? EDMD__LAZY_n_wall : 0u)) != EDMD_OK) {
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
    sim->grow_margin = 1.0;
    sim->next_rescale = UINT64_MAX;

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
        if (sim->species)
            sim->species[i] = def->species[i];
        sim->id[i] = (int32_t)i;
        int64_t image[2] = {def->images ? def->images[2 * i] : 0,
                            def->images ? def->images[2 * i + 1] : 0};
        status = edmd__check_disc(def->box, def->periodic, i, d, sim->tally[i].mass, image,
                                  msg, msg_size);
        if (status != EDMD_OK)
            goto fail;
        for (int a = 0; a < 2; ++a) {
            if (!sim->image && !(image[a] > -EDMD__IMAGE_NARROW && image[a] < EDMD__IMAGE_NARROW) &&
                edmd__image_widen(sim) != EDMD_OK) {
                status = edmd__message(msg, msg_size, EDMD_ENOMEM,
                                       "edmd_create: out of memory for N = %zu discs", n);
                goto fail;
            }
            if (sim->image)
                sim->image[2 * i + a] = image[a];
            sim->tally[i].image[a] = sim->image ? 0 : (int16_t)image[a];
        }
        d->version = 0;
        /* no event yet; reordering before the first predictions remaps these indices */
        memset(&sim->event[i], 0, sizeof sim->event[i]);
        sim->event[i].pair_partner = -1;
        sim->tally[i].n_coll = 0;
        if (sim->n_wall)
            sim->n_wall[i] = 0;
        sim->tally[i].t_last = -INFINITY;
        sim->tally[i].tiny_streak = 0;
        edmd__sum_add(&energy, 0.5 * sim->tally[i].mass * (d->vx * d->vx + d->vy * d->vy));
    }
    sim->ledger.initial_kinetic_energy = edmd__sum_value(&energy);
    status = edmd__check_range(sim, msg, msg_size);
    if (status == EDMD_OK)
        status = edmd__check_gravity(sim, def->gravity, msg, msg_size);
    if (status != EDMD_OK)
        goto fail;
    edmd__put_gravity(sim, def->gravity);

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
    edmd__fill_grid(sim);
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
    if (edmd__andersen_copy(&sim->andersen, &src->andersen) != EDMD_OK) {
        sim->andersen.rng = NULL;
        *sim = keep;
        edmd_free(sim);
        return EDMD_ENOMEM;
    }
#define KEEP_PLAIN(name)
#define KEEP_HOT(name)
#define KEEP_LAZY(name)
#define KEEP_LINE(name) sim->name##_block = keep.name##_block;
/* (a LAZY row is allocated as the source has it; out of memory, the clone is freed below) */
#define COPY_ARRAY(name, type, k, alloc, snap, dflt)                                        \
    KEEP_##alloc(name) sim->name = keep.name;                                               \
    if (IS_LAZY_##alloc && src->name)                                                       \
        sim->name = malloc((k) * n * sizeof *src->name);                                    \
    if (sim->name)                                                                          \
        memcpy(sim->name, src->name, (k) * n * sizeof *src->name);                          \
    else if (src->name)                                                                     \
        lazy_ok = 0;
    int lazy_ok = 1;
    EDMD__PER_DISC(COPY_ARRAY, EDMD__SKIP_FIELD)
    memset(&sim->queue, 0, sizeof sim->queue);
    memset(&sim->grid, 0, sizeof sim->grid);
    if (!lazy_ok || edmd__queue_copy(&sim->queue, &src->queue) != 0 ||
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
        edmd__move(sim, &sim->disc[i], t);
    sim->time = t;
}

/* The origin for the current time `now`: its 20 leading significant bits, so that for any
 * later time t < 2^32 origin both t - origin and (t - origin) + origin are exact. */
static double origin_for(double now)
{
    int e;
    double m = frexp(now, &e);
    return ldexp(floor(ldexp(m, 20)), e - 20);
}

int edmd__check_origin(double origin, char *msg, size_t msg_size)
{
    if (!(origin >= 0.0 && origin_for(origin) == origin))
        return edmd__message(msg, msg_size, EDMD_ECORRUPT,
                             "time origin %.17g is no origin a run sets: 0, or a time >= 0 of at "
                             "most 20 significant bits",
                             origin);
    return EDMD_OK;
}

void edmd__rebase(edmd_sim *sim)
{
    double origin = origin_for(edmd__now(sim));
    if (!(origin > sim->origin))
        return;
    double shift = origin - sim->origin;
    for (size_t i = 0; i < sim->n; ++i) {
        /* Where predictions are rechecked (cells far wider than the discs), a disc whose own
         * time shifts exactly keeps its point and time: a free flight past any number of
         * rebases stays one step from its last event, not a sum of rounded steps. Any other
         * disc is brought to now first, whose shift is exact. (Elsewhere cell crossings move
         * every disc at least every few radii anyway, and runs keep the bits they had.) */
        edmd__disc *d = &sim->disc[i];
        double t = d->t - shift, back = t - d->t;
        if (!sim->recheck ||
            (d->t - (t - back)) + (-shift - back) != 0.0) { /* (t's error: Knuth's TwoSum) */
            edmd__move(sim, d, sim->time);
            t = sim->time - shift;
        }
        d->t = t;
        sim->tally[i].t_last -= shift;
        if (sim->kick) /* (as the queue's keys: a kick's key stays its kick time) */
            sim->kick[i] -= shift;
    }
    sim->time -= shift;
    sim->grow_t0 -= shift;
    sim->guard.stall_t0 -= shift;
    sim->origin = origin;
    edmd__queue_shift_keys(&sim->queue, shift);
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

/* The range rule of edmd.h for g: with G its largest component, 2 G L^3 <= 1e200 and
 * G r_min^3 >= 1e-200, i.e. sqrt(2 G L) L (the speed of a fall from rest across the box,
 * times its side) and sqrt(G r) r inside the speed x length rule. */
int edmd__check_gravity(const edmd_sim *sim, const double g[2], char *msg, size_t msg_size)
{
    static const char axis_name[2] = {'x', 'y'};
    for (int a = 0; a < 2; ++a)
        if (!isfinite(g[a]))
            return edmd__message(msg, msg_size, EDMD_ENONFINITE,
                                 "gravity g%c = %g is not finite", axis_name[a], g[a]);
    double G = fabs(g[0]) > fabs(g[1]) ? fabs(g[0]) : fabs(g[1]);
    if (G == 0.0)
        return EDMD_OK;
    double length = sim->box[0] > sim->box[1] ? sim->box[0] : sim->box[1];
    double r_min = INFINITY;
    for (size_t i = 0; i < sim->n; ++i)
        r_min = sim->disc[i].r < r_min ? sim->disc[i].r : r_min;
    if (!(2.0 * G * length * length * length <= RANGE_MAX * RANGE_MAX))
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "gravity (%.17g, %.17g) times twice the cube of the box side %.17g is "
                             "above the safe %g (a fall across the box would be too fast for the "
                             "collision test); choose a time unit nearer the time of that fall",
                             g[0], g[1], length, RANGE_MAX * RANGE_MAX);
    if (!(G * r_min * r_min * r_min >= RANGE_MIN * RANGE_MIN))
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "gravity (%.17g, %.17g) times the cube of the smallest radius %.17g "
                             "is below the safe %g (a fall through one radius would be too slow "
                             "for the collision test); choose a time unit nearer the time of "
                             "that fall, or gravity 0",
                             g[0], g[1], r_min, RANGE_MIN * RANGE_MIN);
    return EDMD_OK;
}

void edmd__put_gravity(edmd_sim *sim, const double g[2])
{
    sim->gravity[0] = g[0];
    sim->gravity[1] = g[1];
    sim->falling = g[0] != 0.0 || g[1] != 0.0;
}

int edmd_set_gravity(edmd_sim *sim, const double g[2])
{
    if (!sim)
        return EDMD_EINVAL;
    if (!g)
        return edmd__fail(sim, EDMD_EINVAL, "edmd_set_gravity: g is NULL");
    int s = edmd__check_gravity(sim, g, sim->err, sizeof sim->err);
    if (s != EDMD_OK || (g[0] == sim->gravity[0] && g[1] == sim->gravity[1]))
        return s;
    if (sim->growth != 0.0 && (g[0] != 0.0 || g[1] != 0.0))
        return edmd__fail(sim, EDMD_EINVAL,
                          "edmd_set_gravity: gravity (%.17g, %.17g) together with growth (rate "
                          "%.17g) is not supported: switch the growth off first", g[0], g[1],
                          sim->growth);
    /* every disc to now on its old path, whose predictions then no longer hold */
    edmd__sync_all(sim, sim->time);
    double before = edmd__potential(sim, sim->gravity);
    edmd__put_gravity(sim, g);
    /* the potential of the discs where they are changes with the field: its work */
    edmd__ledger_inject(&sim->ledger, edmd__potential(sim, sim->gravity) - before);
    for (size_t i = 0; i < sim->n; ++i)
        edmd__predict(sim, (int32_t)i);
    edmd__motion_changed(sim);
    return EDMD_OK;
}

void edmd_get_gravity(const edmd_sim *sim, double g[2])
{
    if (!sim || !g)
        return;
    g[0] = sim->gravity[0];
    g[1] = sim->gravity[1];
}

size_t edmd_memory_usage(const edmd_sim *sim)
{
    if (!sim)
        return 0;
    size_t n = sim->n;
#define ARRAY_BYTES(name, type, k, alloc, snap, dflt) + (sim->name ? (k) * sizeof *sim->name : 0)
    size_t per_disc = 0 EDMD__PER_DISC(ARRAY_BYTES, EDMD__SKIP_FIELD);
    size_t queue = sizeof(edmd__qnode);
    size_t ring = sim->queue.nslot * sizeof(int32_t);
    size_t grid = 1; /* is_big; cell chain links live in the disc records */
    size_t cells = (size_t)sim->grid.nx * (size_t)sim->grid.ny * (EDMD__CELL_SLOTS * sizeof(int32_t) + 1);
    size_t rng = sim->andersen.rng ? gsl_rng_size(sim->andersen.rng) + sizeof(gsl_rng) : 0;
    return sizeof *sim + n * (per_disc + queue + grid) + cells + ring + rng + 63;
}
