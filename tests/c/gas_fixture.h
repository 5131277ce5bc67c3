/* gas_fixture.h — a random gas for the C tests: n discs of radius 1 and mass 1 at packing
 * fraction 0.35 in a square box (periodic axes as given), Maxwell velocities at kT = 1,
 * restitutions xi (discs) and xi_wall, t_c = 1e-3 when inelastic. NULL (and a failed check)
 * when the library refuses it. */
#ifndef EDMD_TEST_GAS_FIXTURE_H
#define EDMD_TEST_GAS_FIXTURE_H

#include "check.h"

#include <stdlib.h>

/* The same for discs of radii[n] (NULL: every disc of `radius`) at packing fraction phi. */
static inline edmd_sim *gas_of(size_t n, const double *radii, double radius, double phi,
                        unsigned periodic, double xi, double xi_wall, uint64_t seed)
{
    double *p = malloc(2 * n * sizeof *p), *v = malloc(2 * n * sizeof *v);
    double area = 0.0;
    for (size_t i = 0; i < n; ++i) {
        double r = radii ? radii[i] : radius;
        area += CHECK_PI * r * r;
    }
    double L = radii ? sqrt(area / phi) : sqrt((double)n * CHECK_PI * radius * radius / phi);
    double region[4] = {0.0, L, 0.0, L};
    char msg[512];
    edmd_sim *sim = NULL;
    if (CHECK_MSG(edmd_place_random(n, radii, radius, region, periodic, seed, p, msg, sizeof msg) ==
                      EDMD_OK,
                  "%s", msg) &&
        CHECK(edmd_velocities_maxwell(n, 1.0, NULL, 1.0, seed, v, msg, sizeof msg) == EDMD_OK)) {
        edmd_def d = edmd_default_def();
        d.n = n;
        d.positions = p;
        d.velocities = v;
        d.radii = radii;
        d.radius = radius;
        d.box[0] = d.box[1] = L;
        d.periodic = periodic;
        d.restitution = xi;
        d.wall_restitution = xi_wall;
        d.tc = xi < 1.0 ? 1e-3 : 0.0;
        int st = edmd_create(&d, &sim, msg, sizeof msg);
        CHECK_MSG(st == EDMD_OK, "%s", msg);
    }
    free(p);
    free(v);
    return sim;
}

static inline edmd_sim *gas(size_t n, unsigned periodic, double xi, double xi_wall, uint64_t seed)
{
    return gas_of(n, NULL, 1.0, 0.35, periodic, xi, xi_wall, seed);
}

#endif
