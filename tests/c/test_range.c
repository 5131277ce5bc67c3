/* test_range: units at the edge of double precision run correctly or are refused.
 *
 * One valid 100-disc gas (walls), scaled by a length factor and a speed factor:
 *  - refused with EDMD_ERANGE, the message naming the quantity: speeds 1e154; lengths and
 *    speeds 1e80 and 1e-80; lengths and speeds 1e155; box 1e-300 with speeds 1e-300; lengths
 *    1e-160 at rest (refused before as overlapping); mass 1e300 at speed 1e5 (an energy that
 *    overflows); an energy that underflows.
 *  - accepted, and then the run is the unit run rescaled: by powers of two (2^150 lengths,
 *    2^-150 speeds; 2^-300 lengths with 2^250 speeds; 2^-330 masses) bit for bit (positions
 *    over the factor equal to the unit run's, the same collision counts); by 1e60 lengths and
 *    1e-30 speeds with overlaps below 1e-9 and a finite energy conserved to 1e-12.
 *    (The refused energy cases: 1e-295 (speeds 1e-98, masses 1e-100) and 5e257.)
 * The bounds: a box side of exactly 1e100 is accepted, 1.000001e100 is not; discs of radius
 * 2e-100 are accepted, 5e-101 are not.
 * Slowing out of the range: restitution factors in (0, 1e-100) are refused (one collision
 * would leave a speed below the range; a wall restitution of 1e-200 let discs pass through
 * each other), 0 and 1e-100 are accepted; walls of restitution 1e-100 slow every disc below the
 * range within a run, which then stops with EDMD_ERANGE before any two discs overlap.
 */
#include "check.h"

#include <stdlib.h>

enum { N = 100 };

typedef struct gas {
    double pos[2 * N], vel[2 * N], mass[N];
    double radius, box;
} gas;

static void unit_gas(gas *g)
{
    double region[4] = {0.0, 1.0, 0.0, 1.0};
    g->radius = 0.03;
    g->box = 1.0;
    CHECK(edmd_place_random(N, NULL, g->radius, region, 0, 7, g->pos, NULL, 0) == EDMD_OK);
    CHECK(edmd_velocities_isotropic(N, 1.0, 8, g->vel, NULL, 0) == EDMD_OK);
    for (int i = 0; i < N; ++i)
        g->mass[i] = 1.0 + 0.01 * i;
}

/* Create the unit gas scaled by `length`, `speed` and `mass`; status, message in msg. */
static int create_scaled(const gas *g, double length, double speed, double mass, edmd_sim **out,
                         char *msg, size_t msg_size)
{
    static double pos[2 * N], vel[2 * N], m[N];
    for (int k = 0; k < 2 * N; ++k) {
        pos[k] = g->pos[k] * length;
        vel[k] = g->vel[k] * speed;
    }
    for (int i = 0; i < N; ++i)
        m[i] = g->mass[i] * mass;
    edmd_def def = edmd_default_def();
    def.n = N;
    def.positions = pos;
    def.velocities = vel;
    def.masses = m;
    def.radius = g->radius * length;
    def.box[0] = def.box[1] = g->box * length;
    return edmd_create(&def, out, msg, msg_size);
}

static void refused(const gas *g, double length, double speed, double mass, const char *word,
                    const char *what)
{
    char msg[512] = "";
    edmd_sim *sim = (edmd_sim *)&msg;
    int status = create_scaled(g, length, speed, mass, &sim, msg, sizeof msg);
    CHECK_MSG(status == EDMD_ERANGE, "%s: status %d (%s): %s", what, status,
              edmd_strerror(status), msg);
    CHECK(sim == NULL);
    CHECK_MSG(strstr(msg, word) != NULL, "%s: message does not name the %s: %s", what, word, msg);
}

static void refusals(const gas *g)
{
    refused(g, 1.0, 1e154, 1.0, "speed", "speeds 1e154");
    refused(g, 1e80, 1e80, 1.0, "speed", "lengths and speeds 1e80");
    refused(g, 1e-80, 1e-80, 1.0, "speed", "lengths and speeds 1e-80");
    refused(g, 1e155, 1e155, 1.0, "box side", "lengths and speeds 1e155");
    refused(g, 1e-300, 1e-300, 1.0, "box side", "box 1e-300, speeds 1e-300");
    refused(g, 1e-160, 0.0, 1.0, "box side", "lengths 1e-160 at rest");
    refused(g, 1.0, 1e5, 1e300, "mass", "mass 1e300 at speed 1e5");
    refused(g, 1.0, 1e-98, 1e-100, "energy", "energy 1e-295");
    refused(g, 1.0, 1e98, 1e60, "energy", "energy 1e256");
    /* at rest, lengths 1e-160 were refused as overlapping: the message must not say so */
    char msg[512];
    edmd_sim *sim = NULL;
    create_scaled(g, 1e-160, 0.0, 1.0, &sim, msg, sizeof msg);
    CHECK(strstr(msg, "overlap") == NULL);
}

/* Run the unit gas and its scaled copy to the same number of collisions and compare. */
static void rescaled(const gas *g, double length, double speed, double mass, int exact)
{
    edmd_sim *a = NULL, *b = NULL;
    char msg[512];
    CHECK_STATUS(create_scaled(g, 1.0, 1.0, 1.0, &a, msg, sizeof msg), EDMD_OK);
    int status = create_scaled(g, length, speed, mass, &b, msg, sizeof msg);
    CHECK_MSG(status == EDMD_OK, "scale %g %g %g: %s", length, speed, mass, msg);
    if (!a || !b) {
        edmd_free(a);
        edmd_free(b);
        return;
    }
    edmd_stop stop = edmd_default_stop();
    stop.use_collisions = 1;
    stop.collisions = 20000;
    CHECK_STATUS(edmd_run(a, &stop, NULL), EDMD_OK);
    CHECK_STATUS(edmd_run(b, &stop, NULL), EDMD_OK);
    edmd_stats sa, sb;
    edmd_get_stats(a, &sa);
    edmd_get_stats(b, &sb);
    CHECK(sb.max_overlap < 1e-9);
    CHECK(isfinite(sb.kinetic_energy) && sb.kinetic_energy > 0.0);
    CHECK_REL(sb.kinetic_energy, sb.initial_kinetic_energy, 1e-12);
    if (exact) {
        CHECK_REL(sb.time, sa.time * length / speed, 0.0);
        double pa[2 * N], pb[2 * N];
        edmd_get_positions(a, pa);
        edmd_get_positions(b, pb);
        int same = 1;
        for (int k = 0; k < 2 * N; ++k)
            same &= pb[k] / length == pa[k];
        CHECK_MSG(same, "scale %g %g %g: positions differ from the unit run's", length, speed,
                  mass);
        CHECK_U64_EQ(sb.n_wall_collisions, sa.n_wall_collisions);
        CHECK_U64_EQ(sb.n_events, sa.n_events);
        CHECK_REL(sb.kinetic_energy, sa.kinetic_energy * mass * speed * speed, 0.0);
    }
    edmd_free(a);
    edmd_free(b);
}

static void bounds(const gas *g)
{
    edmd_sim *sim = NULL;
    char msg[512];
    /* the box at exactly the bound: 1e100 / 1 (the unit box) */
    CHECK_STATUS(create_scaled(g, 1e100, 1e-60, 1.0, &sim, msg, sizeof msg), EDMD_OK);
    edmd_free(sim);
    CHECK_STATUS(create_scaled(g, 1e100 * 1.000001, 1e-60, 1.0, &sim, msg, sizeof msg),
                 EDMD_ERANGE);
    /* discs of radius 2e-100 run, of 5e-101 do not */
    CHECK_STATUS(create_scaled(g, 2e-100 / 0.03, 1e50, 1.0, &sim, msg, sizeof msg), EDMD_OK);
    edmd_free(sim);
    CHECK_STATUS(create_scaled(g, 0.5e-100 / 0.03, 1e50, 1.0, &sim, msg, sizeof msg),
                 EDMD_ERANGE);
    CHECK_CONTAINS(msg, "radius");
}

static void slowing(const gas *g)
{
    edmd_sim *sim = NULL;
    char msg[512];
    CHECK_STATUS(create_scaled(g, 1.0, 1.0, 1.0, &sim, msg, sizeof msg), EDMD_OK);
    if (!sim)
        return;
    CHECK_STATUS(edmd_set_wall_restitution(sim, 1e-200, 1.0), EDMD_ERANGE);
    CHECK_CONTAINS(edmd_last_error(sim), "wall restitution");
    CHECK_STATUS(edmd_set_wall_restitution(sim, 1.0, 1e-300), EDMD_ERANGE);
    CHECK_CONTAINS(edmd_last_error(sim), "tangential");
    CHECK_STATUS(edmd_set_restitution(sim, 5e-101), EDMD_ERANGE);
    CHECK_STATUS(edmd_set_restitution(sim, 0.0), EDMD_OK);
    CHECK_STATUS(edmd_set_restitution(sim, 1.0), EDMD_OK);
    CHECK_STATUS(edmd_set_wall_restitution(sim, 1e-100, 1e-100), EDMD_OK);
    edmd_stop stop = edmd_default_stop();
    stop.use_events = 1;
    stop.events = 2000000;
    edmd_stop_reason why;
    /* discs crowd at the walls at vanishing speeds and are hit there again and again: the run
     * stops with an error (stalled, or slowed out of the range), never with discs overlapping */
    int status = edmd_run(sim, &stop, &why);
    CHECK_MSG(status == EDMD_ERANGE || status == EDMD_EJAMMED || status == EDMD_ECOLLAPSE,
              "slowing gas: status %d: %s", status, edmd_last_error(sim));
    edmd_stats s;
    edmd_get_stats(sim, &s);
    CHECK_MSG(s.max_overlap < 1e-9, "overlap %g before the slowed gas was stopped",
              s.max_overlap);
    CHECK(s.n_wall_collisions > 0);
    edmd_free(sim);

    /* a gas created just inside the range cools by inelastic collisions out of it */
    CHECK_STATUS(create_scaled(g, 1.0, 4e-99, 1.0, &sim, msg, sizeof msg), EDMD_OK);
    if (!sim)
        return;
    CHECK_STATUS(edmd_set_restitution(sim, 0.5), EDMD_OK);
    CHECK_STATUS(edmd_set_tc(sim, 1e97), EDMD_OK); /* (no collapse on the way: ~1e-3 of a mean free time) */
    CHECK_STATUS(edmd_run(sim, &stop, &why), EDMD_ERANGE);
    CHECK_CONTAINS(edmd_last_error(sim), "slowed");
    edmd_get_stats(sim, &s);
    CHECK(s.dissipated_energy > 0.1 * s.initial_kinetic_energy);
    CHECK_MSG(s.max_overlap < 1e-9, "overlap %g in the cooling gas", s.max_overlap);
    edmd_free(sim);
}

int main(void)
{
    gas g;
    unit_gas(&g);
    refusals(&g);
    rescaled(&g, ldexp(1.0, 150), ldexp(1.0, -150), 1.0, 1);
    rescaled(&g, ldexp(1.0, -300), ldexp(1.0, 250), 1.0, 1);
    rescaled(&g, 1.0, 1.0, ldexp(1.0, -330), 1);
    rescaled(&g, 1e60, 1e-30, 1.0, 0);
    bounds(&g);
    slowing(&g);
    return check_summary("test_range");
}
