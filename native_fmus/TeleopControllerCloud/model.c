/* TeleopControllerCloud: the keyless evaluator of the split teleoperation
 * (model.json, docs/split.md): TeleopControllerEncrypted's operations, in its
 * order, on the ciphertexts both key holders send. */
#include "TeleopControllerCloud_vars.h"
#include "split.h"
#include "teleop_cipher.h"

typedef struct {
    EncCipher enc; /* first, for enc_release_private */
    int gains;     /* 1 once the gain parameters are in their buffers (at initialization) */
} Private;

/* One side's tau (the polynomial TeleopControllerEncrypted evaluates), sent. */
static fmi2Status side(FmuInstance *fmu, Private *p, int gain, int acc, int x_own, int x_other, int v_own,
                       int v_other, int friction, int sgn, int *out, const char *name) {
    if (teleop_tau(fmu, &p->enc, gain, acc, x_own, x_other, v_own, v_other, friction, sgn, name) != fmi2OK)
        return fmi2Error;
    return split_send(fmu, &p->enc, C_TAU, out, WIRE_LIMBS, name);
}

/* The gains are parameters: set once, before initialization ends, from the key holders'
 * calculated parameters; received into their buffers at the first evaluation (initialization). */
static fmi2Status receive_gains(FmuInstance *fmu, Private *p) {
    ModelVars *m = fmu->vars;
    const SplitInput gains[] = {{m->cgm, C_GM, "cgm"}, {m->cgs, C_GS, "cgs"}, {m->ckp, C_KP, "ckp"},
                                {m->ckd, C_KD, "ckd"}, {m->cfm, C_FM, "cfm"}, {m->cfs, C_FS, "cfs"}};
    int unset = 0;
    if (split_receive_all(fmu, &p->enc, gains, sizeof gains / sizeof gains[0], WIRE_LIMBS, &unset) != fmi2OK)
        return fmi2Error;
    if (unset)
        fmu_log(fmu, fmi2Warning, "parameters cgm, cgs, ckp, ckd, cfm, cfs hold no ciphertext: the outputs stay 0 "
                                  "(connect them to the key holders' calculated parameters)");
    p->gains = !unset;
    return fmi2OK;
}

fmi2Status split_evaluate(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    if (fmu->state == FMU_INIT_MODE && receive_gains(fmu, p) != fmi2OK) return fmi2Error;
    const SplitInput in[] = {{m->cxm, C_XM, "cxm"}, {m->cvm, C_VM, "cvm"}, {m->cam, C_AM, "cam"},
                             {m->cxs, C_XS, "cxs"}, {m->cvs, C_VS, "cvs"}, {m->cas, C_AS, "cas"},
                             {m->csm, C_SM, "csm"}, {m->css, C_SS, "css"}};
    int unset = 0;
    if (split_receive_all(fmu, &p->enc, in, sizeof in / sizeof in[0], WIRE_LIMBS, &unset) != fmi2OK)
        return fmi2Error;
    if (unset || !p->gains) return fmi2OK; /* nothing has arrived yet: the outputs stay 0 */
    if (side(fmu, p, C_GM, C_AM, C_XM, C_XS, C_VM, C_VS, C_FM, C_SM, m->ctau_m, "ctau_m") != fmi2OK ||
        side(fmu, p, C_GS, C_AS, C_XS, C_XM, C_VS, C_VM, C_FS, m->seedSignDefect ? C_SM : C_SS, m->ctau_s,
             "ctau_s") != fmi2OK)
        return fmi2Error;
    return fmi2OK;
}

SplitEvaluator split_evaluator(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    return (SplitEvaluator){m->publicFile, m->Ts, N_CT, WIRE_LIMBS, &m->keyId, &m->refusedCalls};
}

/* SPLIT_EVALUATOR_MODEL with this model's larger private block (its EncCipher first). */
ENC_FMU_MODEL(Private, split_evaluator_exit_init, split_evaluator_do_step);
