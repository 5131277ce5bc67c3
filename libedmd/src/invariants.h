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

/* Every invariant of a handle between two events: the grid's (edmd__grid_check), the
 * queue's (edmd__queue_check), the places and events of the discs (edmd__check_places) and
 * the contacts (edmd__check_overlaps), in that order. EDMD_OK, or EDMD_ECORRUPT with the
 * handle's message naming the part, the event count and the time (EDMD_ENOMEM if a check
 * could not allocate). The state is left as it was. O(N). */
int edmd__check_invariants(edmd_sim *sim);

/* Builds with EDMD_CHECK_INVARIANTS (a CMake option, for tests) check them every this many
 * events of edmd_run, or every EDMD__CHECK_PER_DISC N events if more: a check costs about
 * as much as 1.5 events per disc, so runs take some 10 % longer. */
#define EDMD__CHECK_EVERY 8192u
#define EDMD__CHECK_PER_DISC 16u
static inline int edmd__check_due(const edmd_sim *sim)
{
    uint64_t every = EDMD__CHECK_PER_DISC * (uint64_t)sim->n;
    return sim->ledger.n_events % (every > EDMD__CHECK_EVERY ? every : EDMD__CHECK_EVERY) == 0;
}

#endif
