/* Gravity: the range rule of the field, its potential energy and its setter (the discs'
 * parabolas are path.h's). The predictions under gravity are predict.c's, the free-fall checks run.c's. */
#ifndef EDMD_GRAVITY_H
#define EDMD_GRAVITY_H

#include "internal.h"
#include "path.h"

/* The checks of edmd_set_gravity, shared with edmd_create and edmd_load: g finite,
 * and 0 or inside the safe range edmd.h states for the box and the radii of `sim`. */
int edmd__check_gravity(const edmd_sim *sim, const double g[2], char *msg, size_t msg_size);
/* The potential energy sum of -m g.x over the unwrapped centres at the current time. */
double edmd__potential(const edmd_sim *sim, const double g[2]);
/* Store g in `sim` with its feature bit (checked already). */
void edmd__put_gravity(edmd_sim *sim, const double g[2]);

#endif
