/* TeleopControllerPlain: eqs (8)-(9) in doubles, sampled at Ts (seedSignDefect: tau_s's friction
 * term from sign(vm), as the paper's seed code computes it). */
#include "TeleopControllerPlain_vars.h"

static double sign(double v) { return (v > 0.0) - (v < 0.0); }

static void evaluate(ModelVars *m) {
    m->tau_m = (m->mm - m->mms) * m->am + m->kp * (m->xs - m->xm) + m->kd * (m->vs - m->vm) +
               m->cf * m->mu_m * sign(m->vm);
    m->tau_s = (m->ms - m->mms) * m->as + m->kp * (m->xm - m->xs) + m->kd * (m->vm - m->vs) +
               m->cf * m->mu_s * sign(m->seedSignDefect ? m->vm : m->vs);
}

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    if (fmu_check_sample_time(fmu, m->Ts) != fmi2OK) return fmi2Error;
    evaluate(m);
    return fmi2OK;
}

static fmi2Status do_step(FmuInstance *fmu, double t, double h) {
    (void)t;
    ModelVars *m = fmu->vars;
    if (fmu_sample_count(fmu, h, m->Ts) < 0) return fmi2Error;
    evaluate(m);
    return fmi2OK;
}

const FmuModel fmu_model = {
    FMU_MODEL_DESCRIPTION,
    .private_size = 1,
    .exit_init = exit_init,
    .do_step = do_step,
};
