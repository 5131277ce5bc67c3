/* When will a disc next hit another disc, a wall, or the edge of its cell. */
#ifndef EDMD_PREDICT_H
#define EDMD_PREDICT_H

#include "internal.h"
#include "bc.h"

#include <math.h>

/* Time until two discs at relative position dx (= x_j - x_i) with relative velocity dv and
 * contact distance R touch; +inf if never, and +inf as soon as it is certain not to beat
 * t_best. The smaller root of |dx + dv t| = R in the cancellation-free form
 * t = c / (-b + sqrt(b^2 - v^2 c)), b = dx.dv, c = |dx|^2 - R^2 (Numerical Recipes 5.6).
 * A pair already overlapping by round-off while approaching (c <= 0, b < 0) touches now.
 * Since sqrt(b^2 - v^2 c) <= -b, t >= c / (-2b): that bound rejects most pairs without a
 * square root. */
/* Arranged for the branch predictor (this is the engine's pair test, predict.c): whether a
 * pair approaches is a coin toss, so the first two rejections (receding, b >= 0; the bound not
 * beating t_best) are combined without a jump between them, and only the pairs passing both
 * (about one in six in a dense gas) compute the discriminant. */
static inline double edmd__pair_dt(double dx, double dy, double dvx, double dvy, double R,
                                   double t_best)
{
    double b = dx * dvx + dy * dvy;
    double c = dx * dx + dy * dy - R * R;
    if (!((b < 0.0) & (c < t_best * (-2.0 * b))))
        return INFINITY;
    double disc = b * b - (dvx * dvx + dvy * dvy) * c;
    /* (c <= 0: touching already, which an underflowed disc must not hide) */
    if (!(disc > 0.0 || c <= 0.0))
        return INFINITY;
    double t = c / (sqrt(disc > 0.0 ? disc : 0.0) - b);
    return t > 0.0 ? t : 0.0; /* overlapping by round-off and approaching: now */
}

/* The same with growth: the contact distance is R + Rd t (R at the present, Rd = dR/dt >= 0),
 * so |dx + dv t|^2 = (R + Rd t)^2 is a t^2 + 2 B t + c = 0 with a = v^2 - Rd^2,
 * B = dx.dv - R Rd, c = |dx|^2 - R^2: the earliest root at which the pair closes in on its
 * contact (a t + B < 0). None of edmd__pair_dt's shortcuts hold in general: a pair whose
 * centres recede (dx.dv > 0) still meets when the contact outgrows them (B < 0), and when
 * the contact grows faster than the pair moves apart (a < 0) every pair meets some time,
 * receding or not, at the larger root. Both roots in the cancellation-free forms,
 * c / (-B + sqrt(B^2 - a c)) for B < 0 and (B + sqrt(B^2 - a c)) / (-a) for B >= 0
 * (Numerical Recipes 5.6); the bound c / (-2B) rejects far pairs only when a >= 0. */
static inline double edmd__pair_dt_grow(double dx, double dy, double dvx, double dvy, double R,
                                        double Rd, double t_best)
{
    double B = dx * dvx + dy * dvy - R * Rd;
    double c = dx * dx + dy * dy - R * R;
    double a = dvx * dvx + dvy * dvy - Rd * Rd;
    /* the common outcome, one jump: the contact grows slower than the pair moves (a >= 0)
     * and the pair recedes from it or cannot beat t_best */
    if ((a >= 0.0) & !((B < 0.0) & (c < t_best * (-2.0 * B))))
        return INFINITY;
    double disc = B * B - a * c;
    if (B < 0.0) {
        if (c <= 0.0)
            return 0.0; /* touching by round-off and closing in: now */
        if (!(disc > 0.0))
            return INFINITY;
        return c / (sqrt(disc) - B);
    }
    return (B + sqrt(disc > 0.0 ? disc : 0.0)) / (-a); /* (a < 0 here) */
}

/* Decide whether predictions must cap how far ahead they look (only when a cell's diagonal
 * exceeds that reach for the smallest disc: see find() in predict.c); O(N). Call before the
 * first prediction and whenever the handle may come from elsewhere (a snapshot). */
void edmd__set_recheck(edmd_sim *sim);

/* Find disc i's earliest event from the current time (disc i must be at sim->time), its
 * thermostat kick included, store it in sim->event[i] and reschedule i in the queue. */
void edmd__predict(edmd_sim *sim, int32_t i);

/* The same search without scheduling: the time until disc i's earliest event, and the event.
 * Used by tests against a brute-force search. */
double edmd__predict_find(const edmd_sim *sim, int32_t i, edmd__event *ev);


/* Find a disc overlapping disc i by more than `tolerance` of the contact distance (for
 * validation of input; only partners j > i among small discs are reported, so that each
 * pair is named once). Returns the partner or -1, with the centre distance in *dist. */
int32_t edmd__find_overlap(const edmd_sim *sim, int32_t i, double tolerance, double *dist);
/* The same, and also a partner that disc i would overlap by more than `tolerance` before the
 * next event of either (horizon[k]: the time from now of disc k's next event), moving on
 * their straight paths: a pair the schedule misses. Every disc must be at the current time. */
int32_t edmd__find_missed(const edmd_sim *sim, int32_t i, double tolerance,
                          const double *horizon, double *dist);

#endif
