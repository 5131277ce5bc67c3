/* The schedule's invariants (invariants.c), shared by edmd_load and the checks during runs. */
#ifndef EDMD_INVARIANTS_H
#define EDMD_INVARIANTS_H

#include "internal.h"

/* How far the centre of disc d moved to time t may be off (round-off of the times). */
double edmd__drift(const edmd_sim *sim, const edmd__disc *d, double t);
/* Disc d's centre between the walls up to that round-off and err; with `clamp`, such a centre
 * is then moved onto the walls' side of contact. */
int edmd__inside(const edmd_sim *sim, edmd__disc *d, double err, int clamp);
/* Each disc where its cell says at the current time, its event (its queue key) possible and
 * not before the current time. The grid and the queue must have passed their own checks.
 * EDMD_ECORRUPT naming the disc. */
int edmd__check_places(const edmd_sim *sim, char *msg, size_t msg_size);
/* No two discs overlap at the current time, nor would before the next event of either: a
 * contact the schedule misses. The state is left bitwise as it was. EDMD_ECORRUPT naming the
 * pair, EDMD_ENOMEM. */
int edmd__check_overlaps(edmd_sim *sim, char *msg, size_t msg_size);

#endif
