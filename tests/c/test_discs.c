/* The per-disc arrays through the handle's copies and renumberings: a gas of N = 10^4 discs
 * (the size from which creation and the event loop renumber the discs spatially) whose every
 * per-disc quantity differs from disc to disc (radius and mass by species, a mass of its own,
 * image counts, wall and collision counters). An array left out of the renumbering, of
 * edmd_clone or of the snapshot shows as a getter that reports another disc's value, or as a continuation that
 * departs from the one that was not renumbered. */
#include "check.h"
#include "internal.h"
#include "reorder.h"

#include <stdlib.h>

#define N 10000

/* Everything the getters report of a handle, in the caller's numbering. */
typedef struct view {
    double pos[2 * N], vel[2 * N], radius[N], mass[N];
    int32_t species[N];
    int64_t image[2 * N];
    uint64_t n_coll[N], n_wall[N], hash;
    edmd_stats stats;
} view;

static void look(const edmd_sim *sim, view *v)
{
    edmd_get_positions(sim, v->pos);
    edmd_get_velocities(sim, v->vel);
    edmd_get_radii(sim, v->radius);
    edmd_get_masses(sim, v->mass);
    edmd_get_species(sim, v->species);
    edmd_get_images(sim, v->image);
    edmd_get_collision_counts(sim, v->n_coll);
    edmd_get_wall_collision_counts(sim, v->n_wall);
    edmd_get_stats(sim, &v->stats);
    v->hash = edmd_state_hash(sim);
}

/* The number of discs (and of image components) on which two views differ, per getter. */
static void compare(const view *a, const view *b, const char *what)
{
    size_t pos = 0, vel = 0, radius = 0, mass = 0, species = 0, image = 0, n_coll = 0, n_wall = 0;
    for (size_t k = 0; k < N; ++k) {
        pos += a->pos[2 * k] != b->pos[2 * k] || a->pos[2 * k + 1] != b->pos[2 * k + 1];
        vel += a->vel[2 * k] != b->vel[2 * k] || a->vel[2 * k + 1] != b->vel[2 * k + 1];
        image += a->image[2 * k] != b->image[2 * k] || a->image[2 * k + 1] != b->image[2 * k + 1];
        radius += a->radius[k] != b->radius[k];
        mass += a->mass[k] != b->mass[k];
        species += a->species[k] != b->species[k];
        n_coll += a->n_coll[k] != b->n_coll[k];
        n_wall += a->n_wall[k] != b->n_wall[k];
    }
    CHECK_MSG(pos + vel + radius + mass + species + image + n_coll + n_wall == 0,
              "%s: discs differing in position %zu, velocity %zu, radius %zu, mass %zu, "
              "species %zu, image %zu, collisions %zu, wall collisions %zu", what, pos, vel,
              radius, mass, species, image, n_coll, n_wall);
    CHECK_U64_EQ(a->hash, b->hash);
    CHECK_U64_EQ(a->stats.n_events, b->stats.n_events);
    CHECK_DBL_EQ(a->stats.kinetic_energy, b->stats.kinetic_energy);
}

static edmd_sim *mixed_gas(double *radius, double *mass, int32_t *species, int64_t *image)
{
    static const double r_of[3] = {0.7, 1.0, 1.3};
    double *p = malloc(2 * N * sizeof *p), *v = malloc(2 * N * sizeof *v);
    double area = 0.0;
    for (size_t k = 0; k < N; ++k) {
        species[k] = (int32_t)(k % 3);
        radius[k] = r_of[k % 3];
        mass[k] = radius[k] * radius[k] * (1.0 + 1e-5 * (double)k); /* one of its own */
        image[2 * k] = (int64_t)(k % 5) - 2;                          /* periodic in x */
        image[2 * k + 1] = 0;                                         /* walls in y */
        area += CHECK_PI * radius[k] * radius[k];
    }
    double L = sqrt(area / 0.5), region[4] = {0.0, L, 0.0, L};
    char msg[512];
    edmd_sim *sim = NULL;
    if (CHECK(edmd_place_random(N, radius, 0.0, region, EDMD_PERIODIC_X, 5, p, msg,
                                sizeof msg) == EDMD_OK) &&
        CHECK(edmd_velocities_maxwell(N, 1.0, mass, 0.0, 5, v, msg, sizeof msg) == EDMD_OK)) {
        edmd_def d = edmd_default_def();
        d.n = N;
        d.positions = p;
        d.velocities = v;
        d.radii = radius;
        d.masses = mass;
        d.species = species;
        d.images = image;
        d.box[0] = d.box[1] = L;
        d.periodic = EDMD_PERIODIC_X;
        d.restitution = 0.95;
        d.wall_restitution = 0.9;
        d.tc = 1e-3;
        CHECK_MSG(edmd_create(&d, &sim, msg, sizeof msg) == EDMD_OK, "%s", msg);
    }
    free(p);
    free(v);
    return sim;
}

static void run_events(edmd_sim *sim, uint64_t events)
{
    edmd_stop stop = edmd_default_stop();
    stop.use_events = 1;
    stop.events = events;
    edmd_stop_reason why;
    CHECK_STATUS(edmd_run(sim, &stop, &why), EDMD_OK);
    CHECK_INT_EQ(why, EDMD_STOP_EVENTS);
}

int main(void)
{
    static double radius[N], mass[N];
    static int32_t species[N];
    static int64_t image[2 * N];
    static view before, after, copy;
    edmd_sim *sim = mixed_gas(radius, mass, species, image);
    if (!sim)
        return check_summary("test_discs");

    /* creation renumbered the discs: every getter still in the caller's numbering */
    look(sim, &before);
    size_t wrong = 0;
    for (size_t k = 0; k < N; ++k)
        wrong += before.radius[k] != radius[k] || before.mass[k] != mass[k] ||
                 before.species[k] != species[k] || before.image[2 * k] != image[2 * k];
    CHECK_MSG(wrong == 0, "%zu discs report another disc's input after creation", wrong);

    /* past the event loop's first renumbering (32 events a disc), counters of every kind set */
    run_events(sim, (uint64_t)N * (EDMD__REORDER_EVERY + 8));
    look(sim, &before);
    CHECK(before.stats.n_wall_collisions > 0 && before.stats.n_collisions > 0);
    wrong = 0;
    for (size_t k = 0; k < N; ++k)
        wrong += before.radius[k] != radius[k] || before.mass[k] != mass[k] ||
                 before.species[k] != species[k];
    CHECK_MSG(wrong == 0, "%zu discs report another disc's input after a run", wrong);

    /* a clone reports the same, and so does the handle renumbered once more */
    edmd_sim *twin = NULL;
    CHECK_STATUS(edmd_clone(sim, &twin), EDMD_OK);
    if (!twin) {
        edmd_free(sim);
        return check_summary("test_discs");
    }
    CHECK_U64_EQ(edmd_memory_usage(twin), edmd_memory_usage(sim));
    look(twin, &copy);
    compare(&before, &copy, "clone");
    /* a snapshot restored, too */
    size_t size = 0;
    CHECK_STATUS(edmd_save(sim, NULL, &size), EDMD_OK);
    void *buf = malloc(size);
    edmd_sim *restored = NULL;
    char msg[512];
    if (CHECK(buf && edmd_save(sim, buf, &size) == EDMD_OK) &&
        CHECK_MSG(edmd_load(buf, size, &restored, msg, sizeof msg) == EDMD_OK, "%s", msg)) {
        look(restored, &copy);
        compare(&before, &copy, "restored");
    }
    edmd_free(restored);
    free(buf);
    CHECK_INT_EQ(edmd__reorder(sim), 0);
    look(sim, &after);
    compare(&before, &after, "renumbered");

    /* and both go on as one: the renumbered handle as the clone, which was not renumbered */
    run_events(sim, (uint64_t)N * 4);
    run_events(twin, (uint64_t)N * 4);
    look(sim, &after);
    look(twin, &copy);
    compare(&copy, &after, "continued");
    edmd_free(twin);
    edmd_free(sim);
    return check_summary("test_discs");
}
