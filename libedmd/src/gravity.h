/* Gravity: the discs' parabolas, the range rule of the field, its potential energy and its
 * setter. The predictions under gravity are predict.c's, the free-fall checks run.c's. */
#ifndef EDMD_GRAVITY_H
#define EDMD_GRAVITY_H

#include "internal.h"
#include "feature.h"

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

/* The checks of edmd_set_gravity, shared with edmd_create and edmd_load: g finite,
 * and 0 or inside the safe range edmd.h states for the box and the radii of `sim`. */
int edmd__check_gravity(const edmd_sim *sim, const double g[2], char *msg, size_t msg_size);
/* The potential energy sum of -m g.x over the unwrapped centres at the current time. */
double edmd__potential(const edmd_sim *sim, const double g[2]);
/* Store g in `sim` with its feature bit (checked already). */
void edmd__put_gravity(edmd_sim *sim, const double g[2]);

#endif
