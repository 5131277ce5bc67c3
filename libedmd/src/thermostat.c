/* The Andersen thermostat; see thermostat.h. */
#include "internal.h"
#include "cursor.h"
#include "predict.h"

#include <gsl/gsl_randist.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Every disc's kick time drawn afresh from now (the process is memoryless), +inf when off;
 * a disc whose scheduled event was a kick, or that now has a kick before its event, is
 * predicted again. The discs are at their own times: each is moved to now first. */
static void schedule(edmd_sim *sim)
{
    edmd__andersen *a = &sim->andersen;
    for (size_t k = 0; k < sim->n; ++k) {
        int32_t i = (int32_t)k;
        double kick = a->on ? sim->time + gsl_ran_exponential(a->rng, 1.0 / a->rate) : INFINITY;
        if (sim->kick)
            sim->kick[i] = kick;
        if (sim->event[i].kind == EDMD__EV_KICK || kick < edmd__queue_key(&sim->queue, i)) {
            edmd__move(sim, &sim->disc[i], sim->time);
            edmd__predict(sim, i);
        }
    }
    edmd__queue_flush(&sim->queue);
}

int edmd__andersen_check(const edmd_sim *sim, double kT, double rate, char *msg,
                         size_t msg_size)
{
    if (!isfinite(rate))
        return edmd__message(msg, msg_size, EDMD_ENONFINITE,
                             "thermostat rate = %g is not finite", rate);
    if (rate < 0.0)
        return edmd__message(msg, msg_size, EDMD_EINVAL,
                             "thermostat rate = %.17g is negative (0 switches it off)", rate);
    if (rate == 0.0)
        return EDMD_OK;
    if (!isfinite(kT))
        return edmd__message(msg, msg_size, EDMD_ENONFINITE, "thermostat kT = %g is not finite",
                             kT);
    if (!(kT > 0.0))
        return edmd__message(msg, msg_size, EDMD_EINVAL,
                             "thermostat kT = %.17g is not positive", kT);
    int status = edmd__check_thermal(sim, kT, "thermostat kT", msg, msg_size);
    if (status != EDMD_OK)
        return status;
    double r_min = INFINITY, m_min = INFINITY;
    for (size_t i = 0; i < sim->n; ++i) {
        r_min = fmin(r_min, sim->disc[i].r);
        m_min = fmin(m_min, sim->tally[i].mass);
    }
    double tau = r_min / sqrt(kT / m_min);
    if (!(rate * tau <= EDMD__ANDERSEN_MAX_RATE && rate * tau >= EDMD__RANGE_MIN))
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "thermostat rate = %.17g per disc is %.3g kicks per time %.3g a "
                             "disc at kT takes to move the smallest radius, outside the safe "
                             "range [%g, %g]",
                             rate, rate * tau, tau, EDMD__RANGE_MIN, EDMD__ANDERSEN_MAX_RATE);
    /* the first kicks come about 1 / (N rate) from now; a disc kicked there must still have
     * events that the time can tell apart */
    double first = edmd__now(sim) + 1.0 / ((double)sim->n * rate);
    if (!(tau >= EDMD__TIME_RESOLUTION * first))
        return edmd__message(msg, msg_size, EDMD_ERANGE,
                             "thermostat kT = %.17g is too great a jump: a disc at kT moves the "
                             "smallest radius in %.3g, below %.3g of the time %.3g of the first "
                             "kicks, so that its events would fall below the spacing of doubles "
                             "there; raise kT in smaller steps (runs at each), or start the "
                             "thermostat nearer t = 0 in a time unit of the hot gas",
                             kT, tau, EDMD__TIME_RESOLUTION, first);
    return EDMD_OK;
}

int edmd_set_andersen(edmd_sim *sim, double kT, double rate, uint64_t seed)
{
    if (!sim)
        return EDMD_EINVAL;
    sim->err[0] = '\0';
    int status = edmd__andersen_check(sim, kT, rate, sim->err, sizeof sim->err);
    if (status != EDMD_OK)
        return status;
    if (rate > 0.0 && (status = edmd__lazy_want(sim, EDMD__LAZY_kick)) != EDMD_OK)
        return status;
    gsl_rng *rng = NULL;
    if (rate > 0.0 && !(rng = edmd__rng_make(seed)))
        return edmd__fail(sim, EDMD_ENOMEM, "out of memory for the thermostat's generator");
    edmd__andersen *a = &sim->andersen;
    edmd__andersen_free(a);
    a->on = rate > 0.0;
    a->kT = a->on ? kT : 0.0;
    a->rate = rate;
    a->rng = rng;
    schedule(sim);
    edmd__motion_changed(sim);
    edmd__lazy_settle(sim); /* (off, the kick times go) */
    return EDMD_OK;
}

void edmd_get_andersen(const edmd_sim *sim, double *kT, double *rate)
{
    if (!sim)
        return;
    if (kT)
        *kT = sim->andersen.kT;
    if (rate)
        *rate = sim->andersen.rate;
}

void edmd__andersen_kick(edmd_sim *sim, int32_t i)
{
    edmd__andersen *a = &sim->andersen;
    edmd__disc *d = &sim->disc[i];
    edmd__move(sim, d, sim->time);
    double m = sim->tally[i].mass, sigma = sqrt(a->kT / m);
    double before = 0.5 * m * (d->vx * d->vx + d->vy * d->vy);
    d->vx = gsl_ran_gaussian_ziggurat(a->rng, sigma);
    d->vy = gsl_ran_gaussian_ziggurat(a->rng, sigma);
    edmd__ledger_inject(&sim->ledger, 0.5 * m * (d->vx * d->vx + d->vy * d->vy) - before);
    d->version++; /* the partners' pair events with the old path are void */
    a->n_kicks++;
    sim->kick[i] = sim->time + gsl_ran_exponential(a->rng, 1.0 / a->rate);
    edmd__predict(sim, i);
}

int edmd__andersen_copy(edmd__andersen *dst, const edmd__andersen *src)
{
    *dst = *src;
    dst->rng = NULL;
    if (src->rng && !(dst->rng = gsl_rng_clone(src->rng)))
        return EDMD_ENOMEM;
    return EDMD_OK;
}

void edmd__andersen_free(edmd__andersen *a)
{
    if (a->rng)
        gsl_rng_free(a->rng);
    a->rng = NULL;
}

/* thermostat: f64 kT | f64 rate | u64 kicks | u64 generator bytes g (0 when off) | g bytes of
 * the generator's state (gsl_rng_state). */
void edmd__andersen_put(cursor *c, const edmd_sim *sim)
{
    const edmd__andersen *a = &sim->andersen;
    uint64_t g = a->rng ? gsl_rng_size(a->rng) : 0;
    put(c, &a->kT, sizeof a->kT);
    put(c, &a->rate, sizeof a->rate);
    put(c, &a->n_kicks, sizeof a->n_kicks);
    put(c, &g, sizeof g);
    if (g)
        put(c, gsl_rng_state(a->rng), (size_t)g);
}

/* The block into sim->andersen, with a generator of its own when the block has one (of the
 * size of this GSL's MT19937 state); the values are checked by edmd__andersen_check_restored. */
int edmd__andersen_get(cursor *c, edmd_sim *sim, char *msg, size_t msg_size)
{
    edmd__andersen *a = &sim->andersen;
    uint64_t g = 0;
    get(c, &a->kT, sizeof a->kT);
    get(c, &a->rate, sizeof a->rate);
    get(c, &a->n_kicks, sizeof a->n_kicks);
    get(c, &g, sizeof g);
    if (c->bad || g == 0)
        return EDMD_OK;
    if (!(a->rng = edmd__rng_make(1)))
        return edmd__message(msg, msg_size, EDMD_ENOMEM,
                             "out of memory for the thermostat's generator");
    if (g != gsl_rng_size(a->rng))
        return edmd__message(msg, msg_size, EDMD_ECORRUPT,
                             "thermostat generator state of %llu bytes, where MT19937's has %zu",
                             (unsigned long long)g, gsl_rng_size(a->rng));
    get(c, gsl_rng_state(a->rng), (size_t)g);
    return EDMD_OK;
}

/* The restored thermostat as edmd_set_andersen would accept it, on exactly when it has a
 * generator, whose state MT19937 can be in; every kick time not in the past (+inf when off). */
int edmd__andersen_check_restored(edmd_sim *sim, char *msg, size_t msg_size)
{
    edmd__andersen *a = &sim->andersen;
    if (edmd__andersen_check(sim, a->kT, a->rate, msg, msg_size) != EDMD_OK)
        return EDMD_ECORRUPT;
    a->on = a->rate > 0.0;
    if (a->on != (a->rng != NULL) || (!a->on && a->kT != 0.0))
        return edmd__message(msg, msg_size, EDMD_ECORRUPT,
                             "thermostat kT = %.17g, rate = %.17g %s a generator", a->kT, a->rate,
                             a->rng ? "with" : "without");
    if (a->rng && !edmd__rng_state_valid(a->rng))
        return edmd__message(msg, msg_size, EDMD_ECORRUPT,
                             "thermostat generator state is not one MT19937 can be in");
    for (size_t i = 0; i < sim->n; ++i) {
        double kick = sim->kick[i];
        /* (a kick is drawn a finite exponential time ahead) */
        if (a->on ? !(kick >= sim->time && kick < INFINITY) : kick != INFINITY)
            return edmd__message(msg, msg_size, EDMD_ECORRUPT,
                                 "disc %d: thermostat kick at %.17g, %s", (int)sim->id[i], kick,
                                 a->on ? "before the time, never or not a number"
                                       : "while the thermostat is off");
    }
    return EDMD_OK;
}
