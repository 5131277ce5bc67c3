/* Spatial reordering; see reorder.h. */
#include "reorder.h"

#include <stdlib.h>
#include <string.h>

/* out[perm[k]] = in[k] for n elements of `size` bytes, through scratch, back into in. */
static void permute(void *in, size_t size, size_t n, const int32_t *perm, char *scratch)
{
    const char *src = in;
    for (size_t k = 0; k < n; ++k)
        memcpy(scratch + (size_t)perm[k] * size, src + k * size, size);
    memcpy(in, scratch, n * size);
}

int edmd__reorder(edmd_sim *sim)
{
    size_t n = sim->n;
    edmd__grid *g = &sim->grid;
    size_t ncell = (size_t)g->nx * (size_t)g->ny;
    /* calloc, not malloc: GCC (-O2 with sanitizers) cannot see that the sort fills it */
    int32_t *perm = calloc(n, sizeof *perm);
    size_t *start = calloc(ncell + 1, sizeof *start);
    char *scratch = malloc(n * sizeof *sim->disc);
    double *keys = malloc(n * sizeof *keys);
    if (!perm || !start || !scratch || !keys) {
        free(perm);
        free(start);
        free(scratch);
        free(keys);
        return -1;
    }
    /* counting sort by cell */
    for (size_t k = 0; k < n; ++k) {
        const edmd__cell_member *c = &sim->disc[k].cell;
        start[(size_t)c->cy * (size_t)g->nx + (size_t)c->cx + 1]++;
    }
    for (size_t c = 0; c < ncell; ++c)
        start[c + 1] += start[c];
    for (size_t k = 0; k < n; ++k) {
        const edmd__cell_member *c = &sim->disc[k].cell;
        perm[k] = (int32_t)start[(size_t)c->cy * (size_t)g->nx + (size_t)c->cx]++;
    }
    for (size_t k = 0; k < n; ++k)
        keys[k] = edmd__queue_key(&sim->queue, (int32_t)k);
    permute(keys, sizeof *keys, n, perm, scratch);

    for (size_t k = 0; k < n; ++k) {
        edmd__event *e = &sim->event[k];
        if (e->pair_partner >= 0)
            e->pair_partner = perm[e->pair_partner];
    }
    permute(sim->disc, sizeof *sim->disc, n, perm, scratch);
    permute(sim->mass, sizeof *sim->mass, n, perm, scratch);
    permute(sim->species, sizeof *sim->species, n, perm, scratch);
    permute(sim->id, sizeof *sim->id, n, perm, scratch);
    permute(sim->n_coll, sizeof *sim->n_coll, n, perm, scratch);
    permute(sim->n_wall, sizeof *sim->n_wall, n, perm, scratch);
    permute(sim->t_last, sizeof *sim->t_last, n, perm, scratch);
    permute(sim->tiny_streak, sizeof *sim->tiny_streak, n, perm, scratch);
    permute(sim->event, sizeof *sim->event, n, perm, scratch);
    permute(g->is_big, sizeof *g->is_big, n, perm, scratch);
    for (int32_t b = 0; b < g->nbig; ++b)
        g->big[b] = perm[g->big[b]];

    /* refill the cells in the new order */
    edmd__grid_clear(g);
    for (size_t k = 0; k < n; ++k) {
        edmd__cell_member *c = &sim->disc[k].cell;
        edmd__grid_insert(g, (int32_t)k, c->cx, c->cy);
    }
    edmd__queue_reset(&sim->queue, keys);

    free(perm);
    free(start);
    free(scratch);
    free(keys);
    return 0;
}
