/* Boundary conditions: the rules off the event loop; see bc.h. */
#include "bc.h"

#include <math.h>

/* One periodic coordinate, at most one side outside [0, L). */
static double wrap_once(double x, double L, int *shift)
{
    *shift = 0;
    if (x < 0.0) {
        x += L;
        if (x >= L)
            x = 0.0; /* -x below round-off of L: the disc is at 0 in its own image */
        else
            *shift = -1;
    } else if (x >= L) {
        x -= L;
        *shift = 1;
    }
    return x;
}

void edmd__bc_wrap(const edmd_sim *sim, double *x, double *y, int shift[2])
{
    int s[2] = {0, 0};
    if (sim->periodic & EDMD_PERIODIC_X)
        *x = wrap_once(*x, sim->box[0], &s[0]);
    if (sim->periodic & EDMD_PERIODIC_Y)
        *y = wrap_once(*y, sim->box[1], &s[1]);
    if (shift) {
        shift[0] = s[0];
        shift[1] = s[1];
    }
}

double edmd__bc_fold(double L, double x, double *k)
{
    *k = 0.0;
    if (x < 0.0 || x >= L) {
        double m = floor(x / L);
        x -= L * m;
        if (x >= L) { /* x was a hair below a multiple of L */
            x = 0.0;
            m += 1.0;
        } else if (x < 0.0) {
            x = 0.0;
        }
        *k = m;
    }
    return x;
}
