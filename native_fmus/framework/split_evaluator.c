/* split_evaluator.c - the life cycle of the split evaluators (split.h): only
 * they define split_evaluator() and split_evaluate(). */
#include "split.h"

static void count_refused(const EncCipher *e, int *refused) {
    int64_t r = cipher_stat(e->ctx, CIPHER_STAT_REFUSED);
    *refused = r > INT32_MAX ? INT32_MAX : (int)r;
}

fmi2Status split_evaluator_exit_init(FmuInstance *fmu) {
    EncCipher *e = fmu->priv;
    SplitEvaluator v = split_evaluator(fmu);
    if (v.Ts > 0.0 && fmu_check_sample_time(fmu, v.Ts) != fmi2OK) return fmi2Error;
    if (split_evaluator_start(fmu, e, v.public_file, v.n_buffers, v.wire_limbs) != fmi2OK) return fmi2Error;
    *v.key_id = split_key_id(e);
    fmi2Status s = split_evaluate(fmu);
    count_refused(e, v.refused);
    return s;
}

fmi2Status split_evaluator_do_step(FmuInstance *fmu, double t, double h) {
    (void)t;
    SplitEvaluator v = split_evaluator(fmu);
    if (v.Ts > 0.0 && fmu_sample_count(fmu, h, v.Ts) < 0) return fmi2Error;
    fmi2Status s = split_evaluate(fmu);
    count_refused(fmu->priv, v.refused);
    return s;
}
