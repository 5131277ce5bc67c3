/* The discs' paths between events: the straight line, and the parabola under gravity. Every
 * module that moves a disc in time calls edmd__move; the time keeping (clock.c) and the
 * features that change the motion (gravity.c) sit above this header. */
#ifndef EDMD_PATH_H
#define EDMD_PATH_H

#include "internal.h"
#include "feature.h"

/* Move disc i along its straight line to time t. */
static inline void edmd__advance(edmd__disc *d, double t)
{
    double dt = t - d->t;
    d->x += d->vx * dt;
    d->y += d->vy * dt;
    d->t = t;
}

/* The same along its parabola under the acceleration g: x += (v + g dt / 2) dt, v += g dt. */
static inline void edmd__advance_falling(edmd__disc *d, double t, const double g[2])
{
    double dt = t - d->t;
    d->x += (d->vx + 0.5 * g[0] * dt) * dt;
    d->y += (d->vy + 0.5 * g[1] * dt) * dt;
    d->vx += g[0] * dt;
    d->vy += g[1] * dt;
    d->t = t;
}

/* Move disc d of `sim` to time t on its path: the straight line without gravity (the same
 * bits as edmd__advance), the parabola with it. */
static inline void edmd__move(const edmd_sim *sim, edmd__disc *d, double t)
{
    if (edmd__on(sim, EDMD__FEATURE_GRAVITY))
        edmd__advance_falling(d, t, sim->gravity);
    else
        edmd__advance(d, t);
}

#endif
