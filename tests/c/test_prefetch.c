/* test_prefetch: the prefetch pipeline and the deferred queue inserts (prefetch.c, queue.c) are
 * invisible in the results.
 *  - They are on from N = 50000 (and off below), and after every run the queue holds no
 *    deferred insert (a snapshot then sees whole bucket lists).
 *  - A gas with them switched on and the same gas with them off run to identical state
 *    hashes and bookkeeping, periodic and with walls, past a spatial renumbering (32 events
 *    per disc) and across a snapshot saved and loaded mid-run (which switches them on or
 *    off by N again: both handles are then set by hand); also polydisperse, with cells in
 *    overflow chains and a big disc.
 */
#include "check.h"
#include "internal.h"
#include "prefetch.h"
#include "reorder.h"

#include <stdlib.h>

/* n discs at packing fraction 0.45; with `spread`, radii uniform in [1 - spread, 1 + spread]
 * (wide spreads crowd cells past their slots: overflow chains) and disc 0 four times larger
 * (a big disc, outside the cells). */
static edmd_sim *make(size_t n, unsigned periodic, uint64_t seed, double spread)
{
    double *pos = malloc(2 * n * sizeof *pos), *vel = malloc(2 * n * sizeof *vel);
    double *radii = malloc(n * sizeof *radii);
    test_rng rng;
    test_rng_seed(&rng, seed);
    double area = 0.0;
    for (size_t i = 0; i < n; ++i) {
        radii[i] = spread > 0.0 ? test_rng_range(&rng, 1.0 - spread, 1.0 + spread) : 1.0;
        if (spread > 0.0 && i == 0)
            radii[i] = 4.0;
        area += CHECK_PI * radii[i] * radii[i];
    }
    double L = sqrt(area / 0.45);
    double region[4] = {0.0, L, 0.0, L};
    char msg[512];
    edmd_sim *sim = NULL;
    if (CHECK_MSG(edmd_place_random(n, radii, 0.0, region, periodic, seed, pos, msg,
                                    sizeof msg) == EDMD_OK,
                  "%s", msg) &&
        CHECK(edmd_velocities_maxwell(n, 1.0, NULL, 1.0, seed + 1, vel, msg, sizeof msg) ==
              EDMD_OK)) {
        edmd_def d = edmd_default_def();
        d.n = n;
        d.positions = pos;
        d.velocities = vel;
        d.radii = radii;
        d.box[0] = d.box[1] = L;
        d.periodic = periodic;
        CHECK_MSG(edmd_create(&d, &sim, msg, sizeof msg) == EDMD_OK, "edmd_create: %s", msg);
    }
    free(pos);
    free(vel);
    free(radii);
    return sim;
}

static void run_events(edmd_sim *sim, uint64_t events)
{
    edmd_stop stop = edmd_default_stop();
    stop.use_events = 1;
    stop.events = events;
    CHECK_INT_EQ(edmd_run(sim, &stop, NULL), EDMD_OK);
    CHECK_INT_EQ(sim->queue.npending, 0);
}

static void same(const edmd_sim *a, const edmd_sim *b, const char *what)
{
    edmd_stats sa, sb;
    edmd_get_stats(a, &sa);
    edmd_get_stats(b, &sb);
    CHECK_MSG(edmd_state_hash(a) == edmd_state_hash(b) && sa.n_collisions == sb.n_collisions &&
                  sa.n_events == sb.n_events && sa.kinetic_energy == sb.kinetic_energy,
              "%s: on and off differ (collisions %llu / %llu)", what,
              (unsigned long long)sa.n_collisions, (unsigned long long)sb.n_collisions);
}

static void compare(size_t n, unsigned periodic, double spread, const char *what)
{
    edmd_sim *on = make(n, periodic, 11, spread), *off = make(n, periodic, 11, spread);
    if (!on || !off)
        goto out;
    edmd__switch_prefetch(on, 1);
    edmd__switch_prefetch(off, 0);
    if (spread > 0.0) /* the configuration has what it is for */
        CHECK_MSG(on->grid.nchained > 0 && on->grid.nbig == 1,
                  "%s: %zu cells with chains, %d big discs", what, on->grid.nchained,
                  (int)on->grid.nbig);
    uint64_t stretch = (uint64_t)n * 12;
    run_events(on, stretch);
    run_events(off, stretch);
    same(on, off, what);
    size_t size = 0;
    CHECK_INT_EQ(edmd_save(on, NULL, &size), EDMD_OK);
    void *buf = malloc(size);
    edmd_sim *loaded = NULL;
    if (CHECK(buf && edmd_save(on, buf, &size) == EDMD_OK) &&
        CHECK_INT_EQ(edmd_load(buf, size, &loaded, NULL, 0), EDMD_OK)) {
        edmd__switch_prefetch(loaded, 1);
        for (int k = 0; k < 3; ++k) { /* 36 more events per disc: a renumbering on the way */
            run_events(loaded, stretch);
            run_events(off, stretch);
        }
        same(loaded, off, what);
        CHECK_MSG(loaded->ledger.n_events > (uint64_t)n * EDMD__REORDER_EVERY,
                  "%s: the runs did not reach a renumbering", what);
    }
    edmd_free(loaded);
    free(buf);
out:
    edmd_free(on);
    edmd_free(off);
}

/* On by N: from 50000 discs, for created and for loaded handles. */
static void switched_by_size(size_t n)
{
    edmd_sim *sim = make(n, EDMD_PERIODIC_X | EDMD_PERIODIC_Y, 5, 0.0);
    if (!sim)
        return;
    int expect = n >= 50000;
    CHECK_MSG(sim->prefetch == (expect && EDMD__HAVE_PREFETCH) && sim->queue.defer == expect,
              "N = %zu: pipeline %d, deferral %d", n, sim->prefetch, sim->queue.defer);
    size_t size = 0;
    void *buf = NULL;
    edmd_sim *loaded = NULL;
    if (CHECK_INT_EQ(edmd_save(sim, NULL, &size), EDMD_OK) && (buf = malloc(size)) &&
        CHECK_INT_EQ(edmd_save(sim, buf, &size), EDMD_OK) &&
        CHECK_INT_EQ(edmd_load(buf, size, &loaded, NULL, 0), EDMD_OK))
        CHECK_MSG(loaded->prefetch == sim->prefetch && loaded->queue.defer == expect,
                  "N = %zu loaded: pipeline %d, deferral %d", n, loaded->prefetch,
                  loaded->queue.defer);
    edmd_free(loaded);
    free(buf);
    edmd_free(sim);
}

int main(void)
{
    printf("test_prefetch\n");
    compare(10000, EDMD_PERIODIC_X | EDMD_PERIODIC_Y, 0.0, "periodic, N = 10000");
    compare(12000, 0, 0.0, "walls, N = 12000");
    compare(9000, EDMD_PERIODIC_X | EDMD_PERIODIC_Y, 0.6, "polydisperse with a big disc");
    switched_by_size(49999);
    switched_by_size(50000);
    return check_summary("test_prefetch");
}
