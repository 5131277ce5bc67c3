/* Boundary conditions: what the edges of the box do, in one room (after DynamO's
 * BoundaryCondition classes, whose PBC and LEBC each answer the same few questions).
 *
 * The box and its periodic mask are the handle's (edmd_sim's `box` and `periodic`, stored once:
 * the grid keeps no copy and asks here). Every rule that depends on what lies beyond an edge
 * goes through these functions:
 *   - leaving:       edmd__bc_periodic (a disc meets a wall, or leaves into the image on the
 *                    far side), edmd__bc_has_wall and edmd__bc_may_cross (which events a disc
 *                    may have at the edge of the grid);
 *   - image choice:  edmd__bc_cell (a cell beyond the edge: which cell and which image shift),
 *                    the block walk edmd__bc_block_next over it (every neighbour scan),
 *                    edmd__bc_cell_offset (the nearest image by cells), edmd__bc_near (a big
 *                    disc's) and edmd__bc_pair_image (the image a pair collision meets);
 *   - crossing:      edmd__bc_cross (a disc into the neighbouring cell, across the edge into
 *                    the image on the far side, its image count stepped);
 *   - wrap:          edmd__bc_wrap (positions as the caller reads them), edmd__bc_fold (input
 *                    positions into the box, with the image counts they add).
 * They are static inline where the event loop calls them (the scans, crossings and pair
 * collisions), so the rules cost what the code written in place cost.
 *
 * Lees-Edwards shear (the +-y images moved by an x offset growing with time, and moving with
 * the shear velocity) is a change of these functions, plus one state: the shear rate and the
 * time its offset counts from (members beside `box` in the handle, parameters of the
 * snapshot). Exactly:
 *   - edmd__bc_cell: beyond the y edge the image shift gains the offset in x (at the time
 *     asked for), and the cell of a +-y image row is the x cell shifted by it;
 *   - edmd__bc_block_next: the grid's sliding cells: a row beyond the y edge is shifted by a
 *     fraction of a cell, so the walk takes one more column there; it also yields the image's
 *     velocity shift (the shear velocity) beside (sx, sy);
 *   - edmd__bc_near and edmd__bc_pair_image: across the y edge the x offset taken in the
 *     sheared frame (y image first, then the nearest x with the offset), and the velocity
 *     shift with it; edmd__bc_cell_offset stays the per-axis rule they build on;
 *   - edmd__bc_cross: across the y edge also x moved by the offset (wrapped in x), vx by the
 *     shear velocity, and the x cell found from the new x instead of the neighbour's;
 *   - edmd__bc_wrap and edmd__bc_fold: y first, then x with the shift that brings (fold then
 *     takes both coordinates: its one caller, edmd__check_disc, passes the pair);
 *   - edmd__bc_periodic, edmd__bc_has_wall, edmd__bc_may_cross: unchanged.
 * Outside the room that takes one call-site change, no rule: the pair tests of predict.c
 * (test_pair, test_pair_grow, overlaps) take the velocity shift where they take (sx, sy) (a
 * shift of 0 added there now would cost the scans an addition and turn a -0 velocity into
 * +0). The event kinds, the queue, the collision rules and the grid's cell bookkeeping stay
 * as they are. */
#ifndef EDMD_BC_H
#define EDMD_BC_H

#include "internal.h"
#include "arrays.h"

#include <stdint.h>

/* Whether axis `axis` (0: x, 1: y) is periodic: a disc reaching the edge leaves into the
 * image on the far side; else the axis ends in walls. */
static inline int edmd__bc_periodic(const edmd_sim *sim, int axis)
{
    return (sim->periodic & (1u << axis)) != 0;
}

/* Cell coordinate c on axis `axis` of the grid: 0 if it lies outside a walled axis; else 1,
 * with the coordinate wrapped into the grid in *out and the image shift (0 or +-L) that brings
 * that cell's discs next to coordinate c in *shift. */
static inline int edmd__bc_cell(const edmd_sim *sim, int axis, int32_t c, int32_t *out,
                                double *shift)
{
    int32_t n = axis ? sim->grid.ny : sim->grid.nx;
    *shift = 0.0;
    *out = c;
    if (c >= 0 && c < n)
        return 1;
    if (!(sim->periodic & (1u << axis)))
        return 0;
    *shift = c < 0 ? -sim->box[axis] : sim->box[axis];
    *out = c < 0 ? c + n : c - n;
    return 1;
}

/* Walk over the block of cells within `reach` cells on each axis of cell (cx, cy), row by row
 * from the lowest, each cell as often as it appears in the block: one beyond a walled edge is
 * left out, one beyond a periodic edge is the wrapped cell with the image shift (sx, sy) that
 * brings its discs next to (cx, cy) (edmd__bc_cell):
 *   edmd__cell_block b = edmd__bc_block(cx, cy, reach);
 *   for (size_t c; edmd__bc_block_next(sim, &b, &c, &sx, &sy);) ...
 * (Inlined, the walk's state stays in registers: as fast as two nested loops.) */
typedef struct edmd__cell_block {
    int32_t cx, cy, reach;
    int32_t ox, oy; /* offsets of the cell last looked at */
    int32_t y;      /* row oy, wrapped */
    double sy;      /* row oy's image shift */
} edmd__cell_block;

static inline edmd__cell_block edmd__bc_block(int32_t cx, int32_t cy, int32_t reach)
{
    /* as if just past the end of the row before the first */
    edmd__cell_block b = {cx, cy, reach, reach, -reach - 1, 0, 0.0};
    return b;
}

static inline int edmd__bc_block_next(const edmd_sim *sim, edmd__cell_block *b, size_t *cell,
                                      double *sx, double *sy)
{
    for (;;) {
        if (b->ox >= b->reach) { /* the row is done: the next row inside the grid */
            do {
                if (b->oy >= b->reach)
                    return 0;
                ++b->oy;
            } while (!edmd__bc_cell(sim, 1, b->cy + b->oy, &b->y, &b->sy));
            b->ox = -b->reach - 1;
        }
        int32_t x;
        if (edmd__bc_cell(sim, 0, b->cx + ++b->ox, &x, sx)) {
            *cell = (size_t)b->y * (size_t)sim->grid.nx + (size_t)x;
            *sy = b->sy;
            return 1;
        }
    }
}

/* Cell offset b - a on an axis of n cells, wrapped into [-n/2, n/2] when periodic (the
 * nearest image by cells); the image shift (in cells, a multiple of n) that was applied is
 * stored in *wrap. */
static inline int32_t edmd__bc_cell_offset(int32_t a, int32_t b, int32_t n, int periodic,
                                           int32_t *wrap)
{
    int32_t d = b - a;
    *wrap = 0;
    if (periodic) {
        if (2 * d > n) {
            d -= n;
            *wrap = -n;
        } else if (2 * d < -n) {
            d += n;
            *wrap = n;
        }
    }
    return d;
}

/* Whether the cell of membership b (a big disc's: the others are found by the block walk)
 * lies within `reach` cells on each axis of a's, seen through the nearest periodic image
 * (edmd__bc_cell_offset); if so, the image shift that brings b's disc next to a's in
 * (*sx, *sy). (The records, not disc indices: a caller holding a disc's record has its
 * membership at hand.) */
static inline int edmd__bc_near(const edmd_sim *sim, const edmd__cell_member *a,
                                const edmd__cell_member *b, int32_t reach, double *sx,
                                double *sy)
{
    int32_t wx, wy;
    int32_t ox = edmd__bc_cell_offset(a->cx, b->cx, sim->grid.nx, (sim->periodic & 1u) != 0, &wx);
    int32_t oy = edmd__bc_cell_offset(a->cy, b->cy, sim->grid.ny, (sim->periodic & 2u) != 0, &wy);
    if (ox > reach || ox < -reach || oy > reach || oy < -reach)
        return 0;
    *sx = wx == 0 ? 0.0 : (wx < 0 ? -sim->box[0] : sim->box[0]);
    *sy = wy == 0 ? 0.0 : (wy < 0 ? -sim->box[1] : sim->box[1]);
    return 1;
}

/* Add to dx = (x_j - x_i, y_j - y_i) the image shift of the image of j that i meets: the one
 * the offset of their cells says (the nearest by cells, as the scans found it; exact where
 * rounding a minimum image of the positions could pick the wrong one); and to the relative
 * velocity dv that image's velocity shift (none with these rules: the images of a periodic
 * box move as the disc does). */
static inline void edmd__bc_pair_image(const edmd_sim *sim, int32_t i, int32_t j, double dx[2],
                                       double dv[2])
{
    (void)dv;
    const edmd__cell_member *a = &sim->disc[i].cell, *b = &sim->disc[j].cell;
    for (int axis = 0; axis < 2; ++axis) {
        int32_t wrap;
        edmd__bc_cell_offset(axis ? a->cy : a->cx, axis ? b->cy : b->cx,
                             axis ? sim->grid.ny : sim->grid.nx,
                             (sim->periodic & (1u << axis)) != 0, &wrap);
        if (wrap)
            dx[axis] += wrap < 0 ? -sim->box[axis] : sim->box[axis];
    }
}

/* Disc i, its record at the crossing, moves into the neighbouring cell across side `side` of
 * its own (edmd__grid_side); across the edge of the grid (a periodic axis: the crossing was
 * predicted because edmd__bc_may_cross allows it, which a walled edge never does: the cell
 * is then taken as it is) that is the cell on the far side, where its
 * centre moves to the image and its image count steps (*status: EDMD_OK, or EDMD_ENOMEM from
 * edmd__image_step). Returns the step: -1 across the lower edge, +1 the upper, 0 inside. */
static inline int edmd__bc_cross(edmd_sim *sim, int32_t i, int side, int *status)
{
    edmd__disc *d = &sim->disc[i];
    int axis = side / 2;
    int32_t dx, dy;
    edmd__grid_side(side, &dx, &dy);
    int32_t c[2] = {d->cell.cx + dx, d->cell.cy + dy};
    double shift;
    (void)edmd__bc_cell(sim, axis, c[axis], &c[axis], &shift);
    edmd__grid_move(&sim->grid, i, c[0], c[1]);
    *status = EDMD_OK;
    if (shift == 0.0)
        return 0;
    double *x = axis ? &d->y : &d->x;
    *x -= shift;
    int step = shift < 0.0 ? -1 : 1;
    *status = edmd__image_step(sim, i, axis, step);
    return step;
}

/* Whether a disc may have a wall event on side `side` (0 -x, 1 +x, 2 -y, 3 +y). */
static inline int edmd__bc_has_wall(const edmd_sim *sim, int side)
{
    return side >= 0 && side < 4 && !(sim->periodic & (1u << (side / 2)));
}

/* Whether a disc in cell `cell` may cross side `side` of it: inside the grid always, at its
 * edge only on a periodic axis. */
static inline int edmd__bc_may_cross(const edmd_sim *sim, const edmd__cell_member *cell, int side)
{
    if (side < 0 || side >= 4)
        return 0;
    int axis = side / 2, outward = side % 2;
    int32_t c = axis ? cell->cy : cell->cx, last = (axis ? sim->grid.ny : sim->grid.nx) - 1;
    int leaves = outward ? c == last : c == 0;
    return !leaves || (sim->periodic & (1u << axis));
}

/* Centre (*x, *y), at most one side outside the box on each periodic axis (as a disc is
 * between its crossing and the event that moves it), wrapped into the box on its periodic
 * axes; shift[a] (if not NULL) the image count the wrap adds on axis a. */
void edmd__bc_wrap(const edmd_sim *sim, double *x, double *y, int shift[2]);

/* x, anywhere on a periodic axis of side L, folded into [0, L) (the input rule of
 * edmd_create and edmd_load); *k the number of sides subtracted, the image count that adds,
 * a double since it may exceed int64_t (the caller refuses that). */
double edmd__bc_fold(double L, double x, double *k);

#endif
