/* Growth of the radii (Lubachevsky-Stillinger compression) and velocity rescaling: the
 * handle's parameters, the grid rebuilt as the discs outgrow it, the packing fraction. The
 * pair and wall times with growth are predict.c's, the collision rules collide.c's. */
#ifndef EDMD_GROW_H
#define EDMD_GROW_H

#include "internal.h"

/* The rate and the rescaling as edmd_set_growth_rate and edmd_set_rescale check them;
 * EDMD_OK or EDMD_EINVAL / EDMD_ENONFINITE with a message naming the value. */
int edmd__check_growth(double rate, char *msg, size_t msg_size);
int edmd__check_rescale(double kT, double collisions_per_disc, char *msg, size_t msg_size);

/* The growth rate into the handle with the feature bit the hot paths test (feature.h), which is
 * derived from it and not stored. */
void edmd__grow_put_rate(edmd_sim *sim, double rate);

/* The rate against the safe range (edmd__check_range): the speed g (r_i + r_j) at which a
 * contact grows, the radii the records' times `scale`, times the longer box side, at most
 * EDMD__RANGE_MAX; EDMD_OK or EDMD_ERANGE with a message naming the rate. */
int edmd__check_growth_speed(const edmd_sim *sim, double rate, double scale, char *msg,
                             size_t msg_size);

/* The internal time at which the grid must be rebuilt before a disc outgrows its cells or
 * the box (+inf without growth); O(N). */
double edmd__grow_regrid_time(const edmd_sim *sim);

/* At the current time: every disc synced, the grid planned anew for the radii as they are
 * and some room to grow (or none when the box holds no more) and every disc predicted again.
 * EDMD_EGRID or EDMD_EBOX (message in the handle) when the box can no longer hold the grid or
 * the discs; the handle is then unchanged but for the sync. */
int edmd__grow_regrid(edmd_sim *sim);

/* Coverage sum pi r_i^2 / (Lx Ly) at internal time t. */
double edmd__grow_packing(const edmd_sim *sim, double t);

/* The internal time at which the packing fraction reaches `target` (> the current one,
 * growth on). */
double edmd__grow_packing_time(const edmd_sim *sim, double target);

/* Rescale the velocities to rescale_kT now (synced, booked as injected, predicted again) and
 * set the collision count of the next rescale. */
void edmd__grow_rescale(edmd_sim *sim);

/* Disc-disc collisions between rescales. */
uint64_t edmd__grow_rescale_step(const edmd_sim *sim);

#endif
