/* test_guard: no run spins for ever, and precision holds however late the first collision.
 *
 * Refused before the run (EDMD_ESTOP, the message naming the criterion): a single disc asked
 * for collisions or mean_collisions; dissipated > 0 in a fully periodic box of elastic discs
 * with dissipative walls (which it does not have), and for a single inelastic disc between
 * elastic walls. Accepted next to them: collisions = 0 for a single disc (met at once), the
 * same dissipated target with walls on one axis.
 * Stuck runs end with an error naming the discs: two discs of radius 0.25 at x = 0.25 and 0.75
 * in a unit box moving +-1 (touching each other and both walls), a 10 x 10 square lattice of
 * touching discs, a row of touching discs from wall to wall, a light disc squeezed between a
 * wall and a heavy one (masses 1e-100 and 1e100) all end in EDMD_EJAMMED; a triangular bed at
 * the largest radius edmd_place_lattice accepts with restitution 0.5 and t_c = 0, and two
 * inelastic touching discs whose time never leaves 0, end in EDMD_ECOLLAPSE. Each of them
 * stops well before the events it would otherwise run, and the handle stays usable.
 * Never fired on legitimate dense elastic gases (packing 0.70 and 0.89, walls and periodic):
 * argv[1] collisions each, at most 20000 under EDMD_TEST_LIGHT (valgrind); the ctest runs a
 * fast variant, `test_guard 100000000` is the long one.
 * A projectile falling from 1e5, 1e7 and 1e9 length units above a bed at rest (in a box so
 * tall that the memory cap makes its cells some 1e3-1e7 radii high) hits it with overlaps below
 * 1e-9 of the contact distance (the 1e9 fall not under EDMD_TEST_LIGHT): the internal time is rebased before the first collision, and
 * no contact is predicted from further than 64 radii of travel. (Before: 7e-12, 3.8e-7 and
 * 3.3e-8; the release build takes ~4 s for the 1e9 fall, 3.5e7 look-again events.)
 */
#include "check.h"

#include <stdlib.h>

/* A definition of n discs of radius r (walls, unit box unless changed). */
static edmd_def discs(size_t n, const double *p, const double *v, double r)
{
    edmd_def def = edmd_default_def();
    def.n = n;
    def.positions = p;
    def.velocities = v;
    def.radius = r;
    return def;
}

static edmd_sim *create(const edmd_def *def)
{
    edmd_sim *sim = NULL;
    char msg[512];
    int status = edmd_create(def, &sim, msg, sizeof msg);
    CHECK_MSG(status == EDMD_OK, "edmd_create: %s", msg);
    return sim;
}

static int run_until(edmd_sim *sim, double until)
{
    edmd_stop stop = edmd_default_stop();
    stop.use_until = 1;
    stop.until = until;
    return edmd_run(sim, &stop, NULL);
}

static uint64_t events(const edmd_sim *sim)
{
    edmd_stats st;
    edmd_get_counters(sim, &st);
    return st.n_events;
}

/* run(until = 1) of a run that never gets there, with `limit` events as a safety net
 * (before the guard, such runs spun for ever); the status, and the reason in *why. */
static int run_stuck(edmd_sim *sim, uint64_t limit, edmd_stop_reason *why)
{
    edmd_stop stop = edmd_default_stop();
    stop.use_until = 1;
    stop.until = 1.0;
    stop.use_events = 1;
    stop.events = limit;
    int status = edmd_run(sim, &stop, why);
    CHECK_MSG(events(sim) < limit, "%llu events", (unsigned long long)events(sim));
    return status;
}

/* ---- unreachable criteria */

static void single_disc_criteria(void)
{
    double p[2] = {0.5, 0.5}, v[2] = {0.3, 0.7};
    edmd_def def = discs(1, p, v, 0.1);
    for (unsigned periodic = 0; periodic <= 3; periodic += 3) {
        def.periodic = periodic;
        edmd_sim *sim = create(&def);
        if (!sim)
            return;
        edmd_stop stop = edmd_default_stop();
        stop.use_collisions = 1;
        stop.collisions = 1;
        CHECK_STATUS(edmd_run(sim, &stop, NULL), EDMD_ESTOP);
        CHECK_CONTAINS(edmd_last_error(sim), "collisions = 1");
        CHECK_CONTAINS(edmd_last_error(sim), "single disc");
        stop = edmd_default_stop();
        stop.use_mean_collisions = 1;
        stop.mean_collisions = 1.0;
        CHECK_STATUS(edmd_run(sim, &stop, NULL), EDMD_ESTOP);
        CHECK_CONTAINS(edmd_last_error(sim), "mean_collisions = 1");
        CHECK_DBL_EQ(edmd_time(sim), 0.0); /* refused before anything ran */
        CHECK_U64_EQ(events(sim), 0);
        /* a target already met stops at once */
        stop = edmd_default_stop();
        stop.use_collisions = 1;
        stop.collisions = 0;
        edmd_stop_reason why = EDMD_STOP_NONE;
        CHECK_STATUS(edmd_run(sim, &stop, &why), EDMD_OK);
        CHECK_INT_EQ(why, EDMD_STOP_COLLISIONS);
        /* and with an end time besides, the end time is reached */
        stop = edmd_default_stop();
        stop.use_until = 1;
        stop.until = 2.0;
        CHECK_STATUS(edmd_run(sim, &stop, &why), EDMD_OK);
        CHECK_INT_EQ(why, EDMD_STOP_UNTIL);
        edmd_free(sim);
    }
}

static edmd_sim *two_free_discs(unsigned periodic, double xi, double xi_wall)
{
    double p[4] = {0.25, 0.3, 0.75, 0.6}, v[4] = {0.4, 0.1, -0.3, 0.2};
    edmd_def def = discs(2, p, v, 0.05);
    def.periodic = periodic;
    def.restitution = xi;
    def.wall_restitution = xi_wall;
    return create(&def);
}

static void dissipation_criteria(void)
{
    edmd_stop stop = edmd_default_stop();
    stop.use_dissipated = 1;
    stop.dissipated = 0.5;
    /* elastic discs, dissipative walls, but no walls at all */
    edmd_sim *sim = two_free_discs(EDMD_PERIODIC_X | EDMD_PERIODIC_Y, 1.0, 0.5);
    if (sim) {
        CHECK_STATUS(edmd_run(sim, &stop, NULL), EDMD_ESTOP);
        CHECK_CONTAINS(edmd_last_error(sim), "dissipated = 0.5");
        CHECK_CONTAINS(edmd_last_error(sim), "no walls");
        edmd_free(sim);
    }
    /* the same box with walls on one axis reaches it */
    sim = two_free_discs(EDMD_PERIODIC_X, 1.0, 0.5);
    if (sim) {
        edmd_stop_reason why = EDMD_STOP_NONE;
        CHECK_STATUS(edmd_run(sim, &stop, &why), EDMD_OK);
        CHECK_INT_EQ(why, EDMD_STOP_DISSIPATED);
        edmd_free(sim);
    }
    /* a single inelastic disc between elastic walls has no partner to dissipate with */
    double p[2] = {0.5, 0.5}, v[2] = {0.3, 0.7};
    edmd_def def = discs(1, p, v, 0.1);
    def.restitution = 0.5;
    sim = create(&def);
    if (sim) {
        CHECK_STATUS(edmd_run(sim, &stop, NULL), EDMD_ESTOP);
        CHECK_CONTAINS(edmd_last_error(sim), "single disc");
        edmd_free(sim);
    }
}

/* ---- stuck runs */

/* The run must fail with `code` long before `limit` events, name disc `named` (a caller
 * index) among those involved, and leave a usable handle. */
static void expect_stuck(edmd_sim *sim, int code, int named, uint64_t limit, const char *what)
{
    if (!sim)
        return;
    edmd_stop_reason why = EDMD_STOP_NONE;
    int status = run_stuck(sim, limit, &why);
    CHECK_MSG(status == code, "%s: status %d (%s), why %d, t = %g: %s", what, status,
              edmd_strerror(status), (int)why, edmd_time(sim), edmd_last_error(sim));
    CHECK_INT_EQ(why, EDMD_STOP_NONE);
    CHECK_MSG(edmd_time(sim) < 1e-6, "%s: t = %g", what, edmd_time(sim));
    const char *msg = edmd_last_error(sim);
    char tok[32];
    snprintf(tok, sizeof tok, "discs %d", named);
    char tok2[32];
    snprintf(tok2, sizeof tok2, ", %d", named);
    CHECK_MSG(strstr(msg, tok) || strstr(msg, tok2), "%s: disc %d not named: %s", what, named,
              msg);
    if (code == EDMD_EJAMMED)
        CHECK_CONTAINS(msg, "jammed");
    else
        CHECK_CONTAINS(msg, "t_c > 0");
    /* still usable: the state is finite and can be saved and queried */
    edmd_stats st;
    edmd_get_stats(sim, &st);
    CHECK(isfinite(st.kinetic_energy));
    CHECK(st.max_overlap < 1e-9);
    edmd_free(sim);
}

static void two_touching(void)
{
    double p[4] = {0.25, 0.5, 0.75, 0.5}, v[4] = {1.0, 0.0, -1.0, 0.0};
    edmd_def def = discs(2, p, v, 0.25);
    expect_stuck(create(&def), EDMD_EJAMMED, 1, 50000000, "two touching discs");
    /* inelastic, they collide at t = 0 exactly for ever: the collapse streak sees it */
    def.restitution = 0.9;
    edmd_sim *sim = create(&def);
    if (sim) {
        int status = run_until(sim, 1.0);
        CHECK_STATUS(status, EDMD_ECOLLAPSE);
        CHECK_DBL_EQ(edmd_time(sim), 0.0);
        edmd_free(sim);
    }
}

static void square_lattice(void)
{
    enum { K = 10, N = K * K };
    double p[2 * N], v[2 * N], r = 0.5 / K;
    for (int i = 0; i < N; ++i) {
        p[2 * i] = r + 2.0 * r * (i % K);
        p[2 * i + 1] = r + 2.0 * r * (i / K);
        v[2 * i] = cos(1.7 * i);
        v[2 * i + 1] = sin(1.7 * i);
    }
    edmd_def def = discs(N, p, v, r);
    expect_stuck(create(&def), EDMD_EJAMMED, 3, 50000000, "10 x 10 square lattice");
}

static void touching_row(void)
{
    enum { N = 10 };
    double p[2 * N], v[2 * N], r = 0.5 / N;
    for (int i = 0; i < N; ++i) {
        p[2 * i] = r + 2.0 * r * i;
        p[2 * i + 1] = 0.5;
        v[2 * i] = cos(1.3 * i);
        v[2 * i + 1] = 0.3 * sin(1.3 * i);
    }
    edmd_def def = discs(N, p, v, r);
    expect_stuck(create(&def), EDMD_EJAMMED, 4, 50000000, "touching row");
}

static void zeno_squeeze(void)
{
    /* disc 0, light, between the left wall and the heavy disc 1 closing in */
    double p[4] = {0.2, 0.5, 0.5, 0.5}, v[4] = {0.0, 0.0, -1.0, 0.0};
    double m[2] = {1e-100, 1e100};
    edmd_def def = discs(2, p, v, 0.05);
    def.masses = m;
    edmd_sim *sim = create(&def);
    if (!sim)
        return;
    CHECK_STATUS(run_stuck(sim, 500000000, NULL), EDMD_EJAMMED);
    CHECK_CONTAINS(edmd_last_error(sim), "discs 0, 1");
    /* the squeeze converges on the time the gap closes, (0.5 - 0.05 - 0.1) / 1 */
    CHECK_NEAR(edmd_time(sim), 0.35, 1e-6);
    edmd_free(sim);
}

/* The largest radius at which edmd_place_lattice places n discs in the unit square (to the
 * last bits, by bisection). */
static double largest_lattice_radius(size_t n, double *pos)
{
    double region[4] = {0.0, 1.0, 0.0, 1.0}, lo = 1e-3, hi = 0.5;
    for (int k = 0; k < 200; ++k) {
        double mid = 0.5 * (lo + hi);
        if (edmd_place_lattice(n, mid, region, 0, pos, NULL, 0) == EDMD_OK)
            lo = mid;
        else
            hi = mid;
    }
    CHECK(edmd_place_lattice(n, lo, region, 0, pos, NULL, 0) == EDMD_OK);
    return lo;
}

static void collapsing_bed(void)
{
    enum { N = 100 };
    double p[2 * N], v[2 * N];
    double r = largest_lattice_radius(N, p);
    CHECK(edmd_velocities_isotropic(N, 1.0, 3, v, NULL, 0) == EDMD_OK);
    edmd_def def = discs(N, p, v, r);
    def.restitution = 0.5;
    edmd_sim *sim = create(&def);
    if (!sim)
        return;
    int status = run_stuck(sim, 50000000, NULL);
    CHECK_MSG(status == EDMD_ECOLLAPSE, "bed: status %d, t = %g: %s", status, edmd_time(sim),
              edmd_last_error(sim));
    CHECK_CONTAINS(edmd_last_error(sim), "t_c > 0");
    edmd_free(sim);
}

/* ---- never on legitimate dense gases */

static void dense_gas(double phi, unsigned periodic, uint64_t collisions)
{
    /* a triangular lattice of discs of radius 1/2 and spacing d, in a box it fills (from
     * wall to wall, or tiling the periodic box), at packing phi (above 0.72 it stays a
     * solid, whose discs rattle in their cages: the densest collision sequence) */
    enum { NX = 64, NY = 64, N = NX * NY }; /* (fewer do not reach 0.89 with walls) */
    double *p = malloc(2 * N * sizeof *p), *v = malloc(2 * N * sizeof *v);
    const double r = 0.5, h = sqrt(3.0) / 2.0;
    double lo = 1.0, hi = 2.0, W = 0.0, H = 0.0;
    for (int k = 0; k < 100; ++k) {
        double d = 0.5 * (lo + hi);
        W = periodic ? NX * d : d * (NX - 0.5) + 2.0 * r;
        H = periodic ? NY * d * h : d * (NY - 1) * h + 2.0 * r;
        if (N * CHECK_PI * r * r / (W * H) > phi)
            lo = d;
        else
            hi = d;
    }
    W *= 1.0 + 1e-12;
    H *= 1.0 + 1e-12;
    double region[4] = {0.0, W, 0.0, H};
    char msg[512];
    CHECK_MSG(edmd_place_lattice(N, r, region, periodic, p, msg, sizeof msg) == EDMD_OK, "%s",
              msg);
    CHECK_REL(N * CHECK_PI * r * r / (W * H), phi, 1e-9); /* (not the touching lattice) */
    CHECK(edmd_velocities_maxwell(N, 1.0, NULL, 1.0, 11, v, msg, sizeof msg) == EDMD_OK);
    edmd_def def = discs(N, p, v, r);
    def.box[0] = W;
    def.box[1] = H;
    def.periodic = periodic;
    edmd_sim *sim = create(&def);
    if (sim) {
        edmd_stop stop = edmd_default_stop();
        stop.use_collisions = 1;
        stop.collisions = collisions;
        edmd_stop_reason why = EDMD_STOP_NONE;
        int status = edmd_run(sim, &stop, &why);
        CHECK_MSG(status == EDMD_OK, "packing %.2f, periodic %u: %s", phi, periodic,
                  edmd_last_error(sim));
        CHECK_INT_EQ(why, EDMD_STOP_COLLISIONS);
        edmd_stats st;
        edmd_get_stats(sim, &st);
        CHECK_REL(st.kinetic_energy, st.initial_kinetic_energy, 1e-9);
        CHECK(st.max_overlap < 1e-9);
        printf("packing %.2f periodic %u: %llu collisions to t = %.6g, max overlap %.2g\n", phi,
               periodic, (unsigned long long)st.n_collisions, st.time, st.max_overlap);
        edmd_free(sim);
    }
    free(p);
    free(v);
}

/* ---- a late first collision */

/* A bed of discs at rest on the floor of a tall box and a projectile `height` above it,
 * falling at speed 5; returns the largest overlap after the impact, relative to the contact
 * distance, and stores the impact time. */
static double late_impact(double height, double *impact)
{
    enum { NB = 20, N = NB + 1 };
    double r = 0.45, p[2 * N], v[2 * N] = {0};
    for (int i = 0; i < NB; ++i) {
        p[2 * i] = i + 0.5;
        p[2 * i + 1] = r;
    }
    p[2 * NB] = 0.5 * NB + 0.3; /* off-centre, between two bed discs */
    p[2 * NB + 1] = 3.0 * r + height;
    v[2 * NB + 1] = -5.0;
    edmd_def def = discs(N, p, v, r);
    def.box[0] = NB;
    def.box[1] = p[2 * NB + 1] + 2.0 * r;
    edmd_sim *sim = create(&def);
    if (!sim)
        return INFINITY;
    edmd_stop stop = edmd_default_stop();
    stop.use_collisions = 1;
    stop.collisions = 1;
    CHECK_STATUS(edmd_run(sim, &stop, NULL), EDMD_OK);
    *impact = edmd_time(sim);
    /* the bed's first collisions, and the projectile's rebound */
    stop = edmd_default_stop();
    stop.use_until = 1;
    stop.until = *impact + 100.0;
    CHECK_STATUS(edmd_run(sim, &stop, NULL), EDMD_OK);
    edmd_stats st;
    edmd_get_stats(sim, &st);
    CHECK_REL(st.kinetic_energy, st.initial_kinetic_energy, 1e-9);
    edmd_free(sim);
    return st.max_overlap;
}

static void late_impacts(int light)
{
    const double heights[3] = {1e5, 1e7, 1e9};
    /* the 1e9 fall is 3.5e7 look-again events on the code paths of the 1e7 one: under
     * valgrind (EDMD_TEST_LIGHT) it would take minutes and check no other memory access */
    for (int k = 0; k < (light ? 2 : 3); ++k) {
        double impact = 0.0, overlap = late_impact(heights[k], &impact);
        printf("projectile from %g: impact at t = %.6g, max overlap %.3g\n", heights[k],
               impact, overlap);
        CHECK_MSG(overlap < 1e-9, "height %g: overlap %g", heights[k], overlap);
        CHECK_REL(impact, heights[k] / 5.0, 1e-5);
    }
}

int main(int argc, char **argv)
{
    uint64_t collisions = argc > 1 ? strtoull(argv[1], NULL, 10) : 1000000u;
    int light = getenv("EDMD_TEST_LIGHT") != NULL;
    if (light && collisions > 20000u)
        collisions = 20000u; /* under valgrind: the dense gases still run many guard windows */
    single_disc_criteria();
    dissipation_criteria();
    two_touching();
    square_lattice();
    touching_row();
    zeno_squeeze();
    collapsing_bed();
    dense_gas(0.70, 0, collisions);
    dense_gas(0.70, EDMD_PERIODIC_X | EDMD_PERIODIC_Y, collisions);
    dense_gas(0.89, 0, collisions);
    dense_gas(0.89, EDMD_PERIODIC_X | EDMD_PERIODIC_Y, collisions);
    late_impacts(light);
    return check_summary("test_guard");
}
