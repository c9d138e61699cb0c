/*
 * stair.c - a test model over the native framework: a staircase that ends
 * the simulation through fmi2Discard + fmi2Terminated, as the Modelica
 * Association's Reference-FMU Stair does (tests/fmus/stair.json).
 * VARS_H names the generated variable table of the variant being built.
 */
#include <math.h>

#include VARS_H

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    if (m->stopCount < 2) {
        fmu_log(fmu, fmi2Error, "parameter stopCount = %d: expected >= 2", m->stopCount);
        return fmi2Error;
    }
    m->counter = 1;
    m->y = 1.0;
    return fmi2OK;
}

static fmi2Status do_step(FmuInstance *fmu, double t, double h) {
    ModelVars *m = fmu->vars;
    double end = t + h, tol = 1e-9 * fmax(1.0, fabs(end));
    /* Each event (start + counter) within the step raises the counter. */
    for (double next = fmu->start_time + m->counter; next <= end + tol; next = fmu->start_time + m->counter) {
        m->counter += 1;
        m->y = m->counter;
        if (m->counter >= m->stopCount) return fmu_end_simulation(fmu, next);
    }
    return fmi2OK;
}

const FmuModel fmu_model = {
    FMU_MODEL_DESCRIPTION,
    .exit_init = exit_init,
    .do_step = do_step,
};
