/* The random-number factory: the generators of the initial conditions and the thermostat,
 * seeded by the one rule edmd.h states. */
#ifndef EDMD_RNG_H
#define EDMD_RNG_H

#include <gsl/gsl_rng.h>
#include <stdint.h>

/* A GSL MT19937 generator seeded by the rule edmd.h states for the initial conditions
 * (init.c); NULL when memory runs out. The caller frees it (gsl_rng_free). */
gsl_rng *edmd__rng_make(uint64_t seed);
/* Whether such a generator's state (restored from a snapshot) is one MT19937 can be in. */
int edmd__rng_state_valid(const gsl_rng *rng);

#endif
