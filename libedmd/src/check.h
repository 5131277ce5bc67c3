/* Validation of input (check.c). */
#ifndef EDMD_CHECK_H
#define EDMD_CHECK_H

#include "../include/edmd.h"

#include <stddef.h>
#include <stdint.h>

struct edmd__disc;

/* Input discs may overlap each other or a wall by this fraction of the contact distance
 * (round-off of a state the engine wrote out is some 1e-16; this leaves a wide margin). */
#define EDMD__INPUT_TOLERANCE 1e-9

/* The checks of edmd_create, shared with edmd_load: the periodic mask and the box sides;
 * each scalar parameter (param.h); one disc's values against the box (i names the disc in
 * messages), bringing its periodic coordinates into the box and counting each wrap in
 * image[2] (which must be 0 on an axis with walls). Each returns EDMD_OK or the specific code
 * with a message in msg. */
int edmd__check_box(const double box[2], unsigned periodic, char *msg, size_t msg_size);
/* The parts of those checks that the handle-less helpers (init.c) share: a periodic mask with
 * no unknown bits; a quantity `what` (a radius, a mass) that must be finite and positive,
 * EDMD_ENONFINITE or `code` otherwise, its message naming disc i (EDMD__NO_DISC: none, the
 * one value of all discs). */
#define EDMD__NO_DISC ((size_t)-1)
int edmd__check_periodic(unsigned periodic, char *msg, size_t msg_size);
int edmd__check_positive(const char *what, size_t i, double v, int code, char *msg,
                         size_t msg_size);
/* Parameter `id` (param.h) at value v against its row's range and custom check: EDMD_OK,
 * EDMD_ENONFINITE, the row's code or the custom check's, with a message naming it. */
int edmd__check_param(int id, double v, char *msg, size_t msg_size);
int edmd__check_disc(const double box[2], unsigned periodic, size_t i, struct edmd__disc *d, double m,
                     int64_t image[2], char *msg, size_t msg_size);

/* Check that the box, the radii, masses and velocities and the kinetic energy of `sim` lie in
 * the safe range edmd.h states for edmd_create; EDMD_ERANGE with a message naming the
 * quantity (and the disc) otherwise. Lengths, masses and velocities must be finite. */
int edmd__check_range(const edmd_sim *sim, char *msg, size_t msg_size);
/* Whether `k` is an initial kinetic energy edmd_create can have set: 0 or inside the safe
 * range it checks (to the round-off of that check); EDMD_ERANGE naming it otherwise. */
int edmd__check_initial_energy(double k, char *msg, size_t msg_size);

/* Whether a disc of mass m at velocity (vx, vy) stays inside the upper bounds of that range
 * (speed times box side, and 1/N of the largest kinetic energy, so that N such discs do too):
 * a run that heats (growth without rescaling) stops before a collision leaves it. */
int edmd__speed_in_range(const edmd_sim *sim, double vx, double vy, double m);
/* Whether the thermal speeds sqrt(kT / m) at temperature kT (> 0, finite) of every disc stay
 * inside that range with a margin of 1e3 (a thermostat or a rescaling draws or sets speeds of
 * that size); EDMD_ERANGE with a message naming `what` otherwise. */
int edmd__check_thermal(const edmd_sim *sim, double kT, const char *what, char *msg,
                        size_t msg_size);
/* The smallest length x speed (and the smallest dimensionless factor) the safe range admits,
 * and the largest: the pair test squares lengths times speeds, and products between these
 * stay normal doubles. */
#define EDMD__RANGE_MIN 1e-100
#define EDMD__RANGE_MAX 1e100

#endif
