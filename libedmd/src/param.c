/* The scalar parameters of the handle: their setters and getter. */
#include "internal.h"

int edmd_set_restitution(edmd_sim *sim, double restitution)
{
    if (!sim)
        return EDMD_EINVAL;
    int s = edmd__check_params(restitution, 1.0, 1.0, 0.0, sim->err, sizeof sim->err);
    if (s == EDMD_OK)
        sim->restitution = restitution;
    return s;
}

int edmd_set_wall_restitution(edmd_sim *sim, double normal, double tangential)
{
    if (!sim)
        return EDMD_EINVAL;
    int s = edmd__check_params(1.0, normal, tangential, 0.0, sim->err, sizeof sim->err);
    if (s == EDMD_OK) {
        sim->wall_restitution = normal;
        sim->wall_tangential = tangential;
    }
    return s;
}

int edmd_set_tc(edmd_sim *sim, double tc)
{
    if (!sim)
        return EDMD_EINVAL;
    int s = edmd__check_params(1.0, 1.0, 1.0, tc, sim->err, sizeof sim->err);
    if (s == EDMD_OK)
        sim->tc = tc;
    return s;
}

void edmd_get_params(const edmd_sim *sim, double *restitution, double *wall_restitution,
                     double *wall_tangential, double *tc)
{
    if (!sim)
        return;
    if (restitution)
        *restitution = sim->restitution;
    if (wall_restitution)
        *wall_restitution = sim->wall_restitution;
    if (wall_tangential)
        *wall_tangential = sim->wall_tangential;
    if (tc)
        *tc = sim->tc;
}
