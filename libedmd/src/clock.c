/* Time keeping; see clock.h. */
#include "clock.h"
#include "gravity.h"

#include <math.h>

/* Advance every disc to time t (no event lies before t). */
void edmd__sync_all(edmd_sim *sim, double t)
{
    for (size_t i = 0; i < sim->n; ++i)
        edmd__move(sim, &sim->disc[i], t);
    sim->time = t;
}

/* The origin for the current time `now`: its 20 leading significant bits, so that for any
 * later time t < 2^32 origin both t - origin and (t - origin) + origin are exact. */
static double origin_for(double now)
{
    int e;
    double m = frexp(now, &e);
    return ldexp(floor(ldexp(m, 20)), e - 20);
}

int edmd__check_origin(double origin, char *msg, size_t msg_size)
{
    if (!(origin >= 0.0 && origin_for(origin) == origin))
        return edmd__message(msg, msg_size, EDMD_ECORRUPT,
                             "time origin %.17g is no origin a run sets: 0, or a time >= 0 of at "
                             "most 20 significant bits",
                             origin);
    return EDMD_OK;
}

void edmd__rebase(edmd_sim *sim)
{
    double origin = origin_for(edmd__now(sim));
    if (!(origin > sim->origin))
        return;
    double shift = origin - sim->origin;
    for (size_t i = 0; i < sim->n; ++i) {
        /* Where predictions are rechecked (cells far wider than the discs), a disc whose own
         * time shifts exactly keeps its point and time: a free flight past any number of
         * rebases stays one step from its last event, not a sum of rounded steps. Any other
         * disc is brought to now first, whose shift is exact. (Elsewhere cell crossings move
         * every disc at least every few radii anyway, and runs keep the bits they had.) */
        edmd__disc *d = &sim->disc[i];
        double t = d->t - shift, back = t - d->t;
        if (!sim->recheck ||
            (d->t - (t - back)) + (-shift - back) != 0.0) { /* (t's error: Knuth's TwoSum) */
            edmd__move(sim, d, sim->time);
            t = sim->time - shift;
        }
        d->t = t;
        sim->tally[i].t_last -= shift;
        if (sim->kick) /* (as the queue's keys: a kick's key stays its kick time) */
            sim->kick[i] -= shift;
    }
    sim->time -= shift;
    sim->grow_t0 -= shift;
    sim->guard.stall_t0 -= shift;
    sim->origin = origin;
    edmd__queue_shift_keys(&sim->queue, shift);
}
