/* Fixed bug (found by tests/fuzz/fuzz_snapshot.c; such factors are now refused with
 * EDMD_ERANGE, and the setter's refusal leaves the previous one): a wall restitution of 1e-200 or 1e-300,
 * which edmd_create and edmd_set_wall_restitution accept, lets discs pass through each other.
 * Discs stopped at a wall keep 1e-300 of their normal speed (after the run their velocities
 * are ~1e-321); two such discs approach at ~1e-300, and the pair test (predict.h,
 * edmd__pair_dt) squares b = dx.dv and |dv|^2 c, which underflow to 0, so (most likely) their
 * contact is never predicted: the pair test runs out of the range of doubles. Three discs in
 * a closed box reach an overlap of 0.89 contact distances;
 * wall restitutions 0, 1e-100 and above are fine.
 * Build: cc -g -Ilibedmd/include -Ilibedmd/src -Itests/c \
 *           tests/fuzz/regressions/repro_tiny_restitution.c libedmd/src/*.c -lgsl -lgslcblas \
 *           -lm -o repro && ./repro
 * Exits 1 if the bug comes back. */
#include "forge.h"

#include <stdio.h>

int main(void)
{
    int worst = 0;
    const double factors[3] = {1e-100, 1e-200, 1e-300};
    for (int k = 0; k < 3; ++k) {
        /* fuzz_snapshot's fourth base system: three discs in a closed box, run 67 events */
        char msg[512];
        edmd_sim *sim = forge_system(3, 0, 0.05, 0, 1.0, 4, msg, sizeof msg);
        if (!sim) {
            printf("create: %s\n", msg);
            return 2;
        }
        forge_run(sim, 67);
        edmd_set_wall_restitution(sim, factors[k], 1.0);
        forge_run(sim, 220);
        edmd_stats s;
        edmd_get_stats(sim, &s);
        printf("wall restitution %g: largest overlap %.3g of a contact distance\n", factors[k],
               s.max_overlap);
        worst |= s.max_overlap > 1e-6;
        edmd_free(sim);
    }
    return worst;
}
