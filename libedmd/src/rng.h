/* The random-number factory: the generators of the initial conditions, seeded by the one rule
 * edmd.h states (the thermostat's draws are counter-based, thermostat.h). */
#ifndef EDMD_RNG_H
#define EDMD_RNG_H

#include <gsl/gsl_rng.h>
#include <stdint.h>

/* A GSL MT19937 generator seeded by the rule edmd.h states for the initial conditions
 * (init.c); NULL when memory runs out. The caller frees it (gsl_rng_free). */
gsl_rng *edmd__rng_make(uint64_t seed);

#endif
