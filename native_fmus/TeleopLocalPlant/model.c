/* TeleopLocalPlant: eq (6) with a step of operator force f_m. */
#include "TeleopLocalPlant_vars.h"
#include "teleop_plant.h"

static double operator_force(const void *model, double t, double x, double v) {
    (void)x, (void)v;
    const ModelVars *m = model;
    return (m->f_start <= t && t < m->f_stop) ? m->f_amp : 0.0;
}

static Plant plant(const ModelVars *m) {
    return (Plant){m->m, m->b, m->mu, m->hInt, operator_force, NULL, m};
}

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Plant p = plant(m);
    if (plant_check(fmu, &p) != fmi2OK) return fmi2Error;
    plant_start(&p, fmu->time, m->tau, m->x0, m->v0, &m->x, &m->v, &m->a);
    m->f_m = operator_force(m, fmu->time, m->x, m->v);
    return fmi2OK;
}

static fmi2Status do_step(FmuInstance *fmu, double t, double h) {
    ModelVars *m = fmu->vars;
    Plant p = plant(m);
    if (plant_step(fmu, &p, t, h, m->tau, &m->x, &m->v, &m->a) != fmi2OK) return fmi2Error;
    m->f_m = operator_force(m, t + h, m->x, m->v);
    return fmi2OK;
}

const FmuModel fmu_model = {
    FMU_MODEL_DESCRIPTION,
    .private_size = 1,
    .exit_init = exit_init,
    .do_step = do_step,
};
