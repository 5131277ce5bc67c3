/* Boundary conditions: the image and wrap rules of the box. */
#ifndef EDMD_BC_H
#define EDMD_BC_H

#include "grid.h"

/* Cell coordinate c on axis `axis` (0: x, 1: y) of the grid: 0 if it lies outside a walled
 * axis; else 1, with the coordinate wrapped into the grid in *out and the image shift (0 or
 * +-L) that brings that cell's discs next to coordinate c in *shift. */
static inline int edmd__grid_wrap(const edmd__grid *g, int axis, int32_t c, int32_t *out,
                                  double *shift)
{
    int32_t n = axis ? g->ny : g->nx;
    *shift = 0.0;
    *out = c;
    if (c >= 0 && c < n)
        return 1;
    if (!(g->periodic & (1u << axis)))
        return 0;
    *shift = c < 0 ? -g->box[axis] : g->box[axis];
    *out = c < 0 ? c + n : c - n;
    return 1;
}

/* Walk over the block of cells within `reach` cells on each axis of cell (cx, cy), row by row
 * from the lowest, each cell as often as it appears in the block: one beyond a walled edge is
 * left out, one beyond a periodic edge is the wrapped cell with the image shift (sx, sy) that
 * brings its discs next to (cx, cy) (edmd__grid_wrap):
 *   edmd__cell_block b = edmd__grid_block(cx, cy, reach);
 *   for (size_t c; edmd__grid_block_next(g, &b, &c, &sx, &sy);) ...
 * (Inlined, the walk's state stays in registers: as fast as two nested loops.) */
typedef struct edmd__cell_block {
    int32_t cx, cy, reach;
    int32_t ox, oy; /* offsets of the cell last looked at */
    int32_t y;      /* row oy, wrapped */
    double sy;      /* row oy's image shift */
} edmd__cell_block;

static inline edmd__cell_block edmd__grid_block(int32_t cx, int32_t cy, int32_t reach)
{
    /* as if just past the end of the row before the first */
    edmd__cell_block b = {cx, cy, reach, reach, -reach - 1, 0, 0.0};
    return b;
}

static inline int edmd__grid_block_next(const edmd__grid *g, edmd__cell_block *b, size_t *cell,
                                        double *sx, double *sy)
{
    for (;;) {
        if (b->ox >= b->reach) { /* the row is done: the next row inside the grid */
            do {
                if (b->oy >= b->reach)
                    return 0;
                ++b->oy;
            } while (!edmd__grid_wrap(g, 1, b->cy + b->oy, &b->y, &b->sy));
            b->ox = -b->reach - 1;
        }
        int32_t x;
        if (edmd__grid_wrap(g, 0, b->cx + ++b->ox, &x, sx)) {
            *cell = (size_t)b->y * (size_t)g->nx + (size_t)x;
            *sy = b->sy;
            return 1;
        }
    }
}

/* Cell offset b - a on an axis of n cells, wrapped into [-n/2, n/2] when periodic; the image
 * shift (in cells, a multiple of n) that was applied is stored in *wrap. */
static inline int32_t edmd__grid_offset(int32_t a, int32_t b, int32_t n, int periodic,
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

/* The image shift (in cells: 0 or +-n, edmd__grid_offset) from the cell of disc i to the
 * nearest periodic image of the cell of disc j, on axis 0 (x) or 1 (y); 0 on a walled axis. */
static inline int32_t edmd__grid_wrap_between(const edmd__grid *g, int32_t i, int32_t j, int axis)
{
    const edmd__cell_member *a = edmd__grid_member(g, i), *b = edmd__grid_member(g, j);
    int32_t wrap;
    edmd__grid_offset(axis ? a->cy : a->cx, axis ? b->cy : b->cx, axis ? g->ny : g->nx,
                      (g->periodic & (1u << axis)) != 0, &wrap);
    return wrap;
}

/* Whether the cell of membership b (a big disc's: the others are found by edmd__grid_block)
 * lies within `reach` cells on each axis of a's, seen through the nearest periodic image
 * (edmd__grid_offset); if so, the image shift that brings b's disc next to a's in (*sx, *sy).
 * (The records, not disc indices: a caller holding a disc's record has its membership at
 * hand, where edmd__grid_member would load the grid's base and stride.) */
static inline int edmd__grid_near(const edmd__grid *g, const edmd__cell_member *a,
                                  const edmd__cell_member *b, int32_t reach, double *sx,
                                  double *sy)
{
    int32_t wx, wy;
    int32_t ox = edmd__grid_offset(a->cx, b->cx, g->nx, (g->periodic & 1u) != 0, &wx);
    int32_t oy = edmd__grid_offset(a->cy, b->cy, g->ny, (g->periodic & 2u) != 0, &wy);
    if (ox > reach || ox < -reach || oy > reach || oy < -reach)
        return 0;
    *sx = wx == 0 ? 0.0 : (wx < 0 ? -g->box[0] : g->box[0]);
    *sy = wy == 0 ? 0.0 : (wy < 0 ? -g->box[1] : g->box[1]);
    return 1;
}

#endif
