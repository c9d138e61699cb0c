/* DuffingCloudUpdate: the keyless evaluator of the split Duffing system
 * (model.json, docs/split.md): DuffingEncrypted's operations, in its order,
 * on the ciphertexts DuffingSensor sends. */
#include "DuffingCloudUpdate_vars.h"
#include "duffing_cipher.h"
#include "split.h"

typedef struct {
    EncCipher enc; /* first, for enc_release_private */
} Private;

fmi2Status split_evaluate(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    const SplitInput in[] = {
        {m->cx, C_X, "cx"},       {m->cv, C_V, "cv"},           {m->cx3, C_X3, "cx3"},
        {m->ccos, C_COS, "ccos"}, {m->cv3, C_V3, "cv3"},        {m->cx2, C_X2, "cx2"},
        {m->cTs, C_TS, "cTs"},    {m->cGamma, C_GAMMA, "cGamma"}, {m->cNegDelta, C_NDELTA, "cNegDelta"},
        {m->cNegAlpha, C_NALPHA, "cNegAlpha"}, {m->cNegBeta, C_NBETA, "cNegBeta"}};
    int unset = 0;
    if (split_receive_all(fmu, &p->enc, in, sizeof in / sizeof in[0], WIRE_LIMBS, &unset) != fmi2OK)
        return fmi2Error;
    if (unset) return fmi2OK; /* nothing has arrived yet: the outputs stay 0 */
    if (duffing_acceleration(fmu, &p->enc) != fmi2OK || duffing_next_v(fmu, &p->enc) != fmi2OK ||
        duffing_next_x(fmu, &p->enc, C_TS) != fmi2OK)
        return fmi2Error;
    if (split_send(fmu, &p->enc, C_VN, m->cvNext, WIRE_LIMBS, "cvNext") != fmi2OK ||
        split_send(fmu, &p->enc, C_XN, m->cxNext, WIRE_LIMBS, "cxNext") != fmi2OK)
        return fmi2Error;
    return fmi2OK;
}

SplitEvaluator split_evaluator(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    return (SplitEvaluator){m->publicFile, 0.0, N_CT, WIRE_LIMBS, &m->keyId, &m->refusedCalls};
}

SPLIT_EVALUATOR_MODEL;
