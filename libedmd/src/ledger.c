/* Bookkeeping of collisions; see ledger.h. */
#include "ledger.h"

void edmd__ledger_pair(edmd__ledger *l, double dissipated, double virial, double overlap)
{
    l->n_collisions++;
    if (dissipated != 0.0)
        edmd__sum_add(&l->dissipated, dissipated);
    edmd__sum_add(&l->virial, virial);
    if (overlap > l->max_overlap)
        l->max_overlap = overlap;
}

void edmd__ledger_wall(edmd__ledger *l, int wall, double dissipated, const double impulse[2],
                       double overlap)
{
    l->n_wall_collisions++;
    if (dissipated != 0.0)
        edmd__sum_add(&l->dissipated, dissipated);
    edmd__sum_add(&l->wall_impulse[wall][0], impulse[0]);
    edmd__sum_add(&l->wall_impulse[wall][1], impulse[1]);
    if (overlap > l->max_overlap)
        l->max_overlap = overlap;
}

void edmd__ledger_inject(edmd__ledger *l, double energy) { edmd__sum_add(&l->injected, energy); }

static int sum_finite(const edmd__sum *a) { return isfinite(a->s) && isfinite(a->c); }

int edmd__ledger_finite(const edmd__ledger *l)
{
    int ok = isfinite(l->initial_kinetic_energy) && sum_finite(&l->dissipated) &&
             sum_finite(&l->injected) &&
             sum_finite(&l->virial) && isfinite(l->max_overlap);
    for (int w = 0; w < 4; ++w)
        ok = ok && sum_finite(&l->wall_impulse[w][0]) && sum_finite(&l->wall_impulse[w][1]);
    return ok;
}
