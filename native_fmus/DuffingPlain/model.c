/* DuffingPlain: eqs (3)-(5) of the paper in doubles (forward Euler at Ts). */
#include <math.h>

#include "DuffingPlain_vars.h"

typedef struct {
    long k; /* updates since the start time: t_k = start + k Ts without drift */
} Private;

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    if (fmu_check_sample_time(fmu, m->Ts) != fmi2OK) return fmi2Error;
    p->k = 0;
    m->x = m->x0;
    m->v = m->v0;
    return fmi2OK;
}

static fmi2Status do_step(FmuInstance *fmu, double t, double h) {
    (void)t;
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    long n = fmu_sample_count(fmu, h, m->Ts);
    if (n < 0) return fmi2Error;
    for (long i = 0; i < n; i++, p->k++) {
        double tk = fmu->start_time + (double)p->k * m->Ts;
        /* the seed profile's forcing is a Simulink sine block with phase omega pi/2 */
        double f = m->seedProfile ? m->gamma * sin(m->omega * tk + m->omega * 3.14159265358979323846 / 2)
                                  : m->gamma * cos(m->omega * tk);
        double a = f - m->delta * m->v - m->alpha * m->x - m->beta * m->x * m->x * m->x;
        double v = m->v;
        m->v = v + m->Ts * a;
        m->x = m->x + m->Ts * v;
    }
    return fmi2OK;
}

const FmuModel fmu_model = {
    FMU_MODEL_DESCRIPTION,
    .private_size = sizeof(Private),
    .exit_init = exit_init,
    .do_step = do_step,
};
