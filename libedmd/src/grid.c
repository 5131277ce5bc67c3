/* Cell grid construction and maintenance; see grid.h. */
#include "grid.h"
#include "hot.h"

#include "../include/edmd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Width of cells relative to the contact distance of two small discs: a margin so that
 * round-off in positions (discs a few ulps outside their logical cell) never hides a pair. */
#define CELL_MARGIN (1.0 + 1e-9)

/* Big discs are the largest few whose radius exceeds the next one by this factor. */
#define BIG_GAP 2.0

static int cmp_desc(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x < y) - (x > y);
}

/* The largest radii, sorted in decreasing order, into top[0..k). O(n k), k small. */
static void largest(const double *r, size_t n, double *top, size_t k)
{
    size_t have = 0;
    for (size_t i = 0; i < n; ++i) {
        double v = r[i];
        if (have < k) {
            top[have++] = v;
            if (have == k)
                qsort(top, k, sizeof *top, cmp_desc);
            continue;
        }
        if (v <= top[k - 1])
            continue;
        size_t j = k - 1;
        while (j > 0 && top[j - 1] < v) {
            top[j] = top[j - 1];
            --j;
        }
        top[j] = v;
    }
    if (have < k)
        qsort(top, have, sizeof *top, cmp_desc);
}

int edmd__grid_init(edmd__grid *g, size_t n, const double *radii, const double box[2],
                    unsigned periodic, void *members, size_t stride, char *msg,
                    size_t msg_size)
{
    memset(g, 0, sizeof *g);
    g->members = members;
    g->stride = stride;
    g->n = n;
    g->box[0] = box[0];
    g->box[1] = box[1];
    g->periodic = periodic;

    /* Split off big discs: among the largest few, the cut with the largest radius ratio, if
     * that ratio exceeds BIG_GAP. At most n/64 of them, so the list stays negligible. */
    size_t kmax = n / 64 < EDMD__MAX_BIG ? n / 64 : EDMD__MAX_BIG;
    double top[EDMD__MAX_BIG + 1] = {0.0};
    size_t ktop = kmax + 1 < n ? kmax + 1 : n;
    largest(radii, n, top, ktop);
    double r_max = top[0];
    double r_cut = r_max;
    size_t nbig = 0;
    double best_ratio = BIG_GAP;
    for (size_t i = 1; i <= kmax && i < ktop; ++i) {
        double ratio = top[i - 1] / top[i];
        if (ratio > best_ratio) {
            best_ratio = ratio;
            nbig = i;
            r_cut = top[i];
        }
    }
    g->r_cut = r_cut;

    /* Cells: at least the contact distance of two small discs; in dilute systems larger, so
     * that the grid holds at most about two cells per disc. */
    double area = box[0] * box[1];
    double w_min = 2.0 * r_cut * CELL_MARGIN;
    double w_dilute = sqrt(area / (2.0 * (double)n));
    double w = w_min > w_dilute ? w_min : w_dilute;
    /* At most about four cells per disc, also for extreme aspect ratios (a 1e90 x 1 box must
     * not overflow a cell count). */
    double cells[2] = {floor(box[0] / w), floor(box[1] / w)};
    edmd__cap_cells(cells, 4.0 * (double)n + 64.0);
    double fx = cells[0], fy = cells[1];
    double count[2] = {fx, fy};
    double r_bigmax = nbig ? r_max : r_cut;
    int32_t need = 3;
    /* A periodic axis needs enough cells that the neighbour block does not wrap onto itself;
     * dilute widening may have left too few, so narrow the cells again (never below the
     * contact width) until the block fits: the reach of big discs grows as cells narrow. */
    for (int pass = 0; pass < 8; ++pass) {
        g->nx = (int32_t)count[0];
        g->ny = (int32_t)count[1];
        g->wx = box[0] / count[0];
        g->wy = box[1] / count[1];
        double wmin = g->wx < g->wy ? g->wx : g->wy;
        g->reach_small = nbig ? 1 + (int32_t)floor((r_bigmax + r_cut) * CELL_MARGIN / wmin) : 1;
        g->reach_big = nbig ? 1 + (int32_t)floor(2.0 * r_bigmax * CELL_MARGIN / wmin) : 1;
        need = 2 * (g->reach_small > g->reach_big ? g->reach_small : g->reach_big) + 1;
        int changed = 0;
        for (int axis = 0; axis < 2; ++axis) {
            double most = floor(box[axis] / w_min);
            if ((periodic & (1u << axis)) && count[axis] < need && most > count[axis]) {
                count[axis] = most < need ? most : need;
                changed = 1;
            }
        }
        if (!changed)
            break;
    }
    for (int axis = 0; axis < 2; ++axis) {
        int32_t cells = axis ? g->ny : g->nx;
        if ((periodic & (1u << axis)) && cells < need) {
            if (msg && msg_size)
                snprintf(msg, msg_size,
                         "periodic box side L%c = %.17g holds %d cells of width >= %.17g "
                         "(twice the largest small radius); the neighbour search needs at "
                         "least %d: enlarge the box or shrink the discs",
                         axis ? 'y' : 'x', box[axis], (int)cells, w_min, (int)need);
            return -2;
        }
    }

    size_t ncell = (size_t)g->nx * (size_t)g->ny;
    g->slot = edmd__alloc_hot(ncell * EDMD__CELL_SLOTS * sizeof *g->slot);
    g->count = edmd__alloc_hot(ncell);
    g->is_big = edmd__calloc_hot(n);
    if (!g->slot || !g->count || !g->is_big) {
        edmd__grid_free(g);
        return -1;
    }
    edmd__grid_clear(g);
    if (nbig) {
        double cut = r_cut;
        for (size_t i = 0; i < n && (size_t)g->nbig < nbig; ++i)
            if (radii[i] > cut) {
                g->is_big[i] = 1;
                g->big[g->nbig++] = (int32_t)i;
            }
    }
    return 0;
}

void edmd__grid_free(edmd__grid *g)
{
    free(g->slot);
    free(g->count);
    free(g->is_big);
    memset(g, 0, sizeof *g);
}

int edmd__grid_copy(edmd__grid *dst, const edmd__grid *src, void *members)
{
    size_t n = src->n, ncell = (size_t)src->nx * (size_t)src->ny;
    *dst = *src;
    dst->members = members;
    dst->slot = edmd__alloc_hot(ncell * EDMD__CELL_SLOTS * sizeof *dst->slot);
    dst->count = edmd__alloc_hot(ncell);
    dst->is_big = edmd__alloc_hot(n);
    if (!dst->slot || !dst->count || !dst->is_big) {
        edmd__grid_free(dst);
        return -1;
    }
    memcpy(dst->count, src->count, ncell);
    memcpy(dst->slot, src->slot, ncell * EDMD__CELL_SLOTS * sizeof *dst->slot);
    memcpy(dst->is_big, src->is_big, n);
    return 0;
}

void edmd__grid_clear(edmd__grid *g)
{
    size_t nslot = (size_t)g->nx * (size_t)g->ny * EDMD__CELL_SLOTS;
    for (size_t k = 0; k < nslot; ++k)
        g->slot[k] = EDMD__CELL_EMPTY;
    memset(g->count, 0, (size_t)g->nx * (size_t)g->ny);
    g->nchained = 0;
}

static uint8_t occupied(const int32_t *s)
{
    uint8_t k = 0;
    for (int m = 0; m < EDMD__CELL_SLOTS; ++m)
        k = (uint8_t)(k + (s[m] >= 0));
    return k;
}

void edmd__grid_recount(edmd__grid *g)
{
    size_t ncell = (size_t)g->nx * (size_t)g->ny;
    g->nchained = 0;
    for (size_t c = 0; c < ncell; ++c) {
        const int32_t *s = edmd__grid_slots(g, c);
        g->count[c] = occupied(s);
        g->nchained += s[EDMD__CELL_SLOTS - 1] < EDMD__CELL_EMPTY;
    }
}

static size_t cell_of(const edmd__grid *g, const edmd__cell_member *m)
{
    return (size_t)m->cy * (size_t)g->nx + (size_t)m->cx;
}

enum { LAST = EDMD__CELL_SLOTS - 1 };

static void unlink_slots(edmd__grid *g, int32_t i)
{
    edmd__cell_member *m = edmd__grid_member(g, i);
    int32_t *s = edmd__grid_slots(g, cell_of(g, m));
    int32_t last = s[LAST];
    if (last >= EDMD__CELL_EMPTY) { /* no chain: the last occupied slot fills i's */
        int k = 0, end = EDMD__CELL_SLOTS;
        while (s[k] != i)
            ++k;
        while (s[end - 1] < 0)
            --end;
        s[k] = s[end - 1];
        s[end - 1] = EDMD__CELL_EMPTY;
        return;
    }
    /* A chain: the first slots are full. Take i out of a slot or the chain, and refill the
     * slot from the chain; a chain of one becomes a plain last slot again. */
    int32_t head = -2 - last;
    for (int k = 0; k < LAST; ++k)
        if (s[k] == i) {
            edmd__cell_member *moved = edmd__grid_member(g, head);
            s[k] = head;
            head = moved->next;
            moved->next = -1;
            goto relink;
        }
    if (head == i) {
        head = m->next;
    } else {
        int32_t j = head;
        while (edmd__grid_member(g, j)->next != i)
            j = edmd__grid_member(g, j)->next;
        edmd__grid_member(g, j)->next = m->next;
    }
relink:
    m->next = -1;
    if (edmd__grid_member(g, head)->next < 0) {
        s[LAST] = head;
        g->nchained--;
    } else {
        s[LAST] = edmd__cell_chain(head);
    }
}

static void link_slots(edmd__grid *g, int32_t i)
{
    edmd__cell_member *m = edmd__grid_member(g, i);
    int32_t *s = edmd__grid_slots(g, cell_of(g, m));
    m->next = -1;
    for (int k = 0; k < EDMD__CELL_SLOTS; ++k)
        if (s[k] == EDMD__CELL_EMPTY) {
            s[k] = i;
            return;
        }
    if (s[LAST] >= 0) { /* full: the last slot's disc starts a chain */
        edmd__grid_member(g, s[LAST])->next = -1;
        m->next = s[LAST];
        g->nchained++;
    } else {
        m->next = -2 - s[LAST];
    }
    s[LAST] = edmd__cell_chain(i);
}

static void unlink_disc(edmd__grid *g, int32_t i)
{
    size_t c = cell_of(g, edmd__grid_member(g, i));
    unlink_slots(g, i);
    g->count[c] = occupied(edmd__grid_slots(g, c));
}

static void link_disc(edmd__grid *g, int32_t i)
{
    size_t c = cell_of(g, edmd__grid_member(g, i));
    link_slots(g, i);
    g->count[c] = occupied(edmd__grid_slots(g, c));
}

void edmd__grid_insert(edmd__grid *g, int32_t i, int32_t cx, int32_t cy)
{
    edmd__cell_member *m = edmd__grid_member(g, i);
    m->cx = cx;
    m->cy = cy;
    m->next = -1;
    if (!g->is_big[i])
        link_disc(g, i);
}

void edmd__grid_move(edmd__grid *g, int32_t i, int32_t cx, int32_t cy)
{
    edmd__cell_member *m = edmd__grid_member(g, i);
    if (!g->is_big[i])
        unlink_disc(g, i);
    m->cx = cx;
    m->cy = cy;
    if (!g->is_big[i])
        link_disc(g, i);
}
