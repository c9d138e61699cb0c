/* TeleopRemotePlant: eq (7) against a spring-damper wall. */
#include "TeleopRemotePlant_vars.h"
#include "teleop_plant.h"

static double wall_force(const ModelVars *m, double x, double v) {
    if (x <= m->x_wall) return 0.0;
    double f = m->k_wall * (x - m->x_wall) + m->b_wall * v;
    return f > 0.0 ? f : 0.0; /* a wall pushes, it never pulls */
}

static double environment(const void *model, double t, double x, double v) {
    (void)t;
    return -wall_force(model, x, v);
}

/* The pieces of the wall force: free (0), pushing (1), in the wall but
 * clamped at 0 (2). The force jumps (b_wall v) at contact and kinks at the
 * clamp: the integrator cuts its step at every change. */
static int in_contact(const void *model, double x, double v) {
    const ModelVars *m = model;
    if (x <= m->x_wall) return 0;
    return m->k_wall * (x - m->x_wall) + m->b_wall * v > 0.0 ? 1 : 2;
}

static Plant plant(const ModelVars *m) {
    return (Plant){m->m, m->b, m->mu, m->hInt, environment, in_contact, m};
}

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Plant p = plant(m);
    if (plant_check(fmu, &p) != fmi2OK) return fmi2Error;
    if (!(m->k_wall >= 0.0) || !(m->b_wall >= 0.0)) {
        fmu_log(fmu, fmi2Error, "parameters k_wall = %g and b_wall = %g must be >= 0", m->k_wall, m->b_wall);
        return fmi2Error;
    }
    plant_start(&p, fmu->time, m->tau, m->x0, m->v0, &m->x, &m->v, &m->a);
    m->f_s = wall_force(m, m->x, m->v);
    return fmi2OK;
}

static fmi2Status do_step(FmuInstance *fmu, double t, double h) {
    ModelVars *m = fmu->vars;
    Plant p = plant(m);
    if (plant_step(fmu, &p, t, h, m->tau, &m->x, &m->v, &m->a) != fmi2OK) return fmi2Error;
    m->f_s = wall_force(m, m->x, m->v);
    return fmi2OK;
}

const FmuModel fmu_model = {
    FMU_MODEL_DESCRIPTION,
    .private_size = 1,
    .exit_init = exit_init,
    .do_step = do_step,
};
