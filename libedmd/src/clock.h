/* Time keeping: the caller's time, every disc brought to one time, and the origin of the
 * internal times moved up as the simulated time grows. */
#ifndef EDMD_CLOCK_H
#define EDMD_CLOCK_H

#include "internal.h"

/* Advance every disc to time t; no event may lie before t. */
void edmd__sync_all(edmd_sim *sim, double t);

/* The caller's current time. */
static inline double edmd__now(const edmd_sim *sim) { return sim->origin + sim->time; }

/* Move the origin of internal times up to about the current time, every disc's time with it
 * (a disc whose time would not shift exactly brought to now first); O(N). */
void edmd__rebase(edmd_sim *sim);
/* Whether `origin` is one edmd__rebase can have set: 0, or a time >= 0 of 20 significant bits
 * (EDMD_OK); EDMD_ECORRUPT with a message naming it otherwise. */
int edmd__check_origin(double origin, char *msg, size_t msg_size);

#endif
