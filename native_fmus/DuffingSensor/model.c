/* DuffingSensor: the key holder of the split Duffing system (model.json,
 * docs/split.md). Same encodings as DuffingEncrypted, so that the evaluator's
 * polynomial gives the same values. */
#include <math.h>

#include "DuffingSensor_vars.h"
#include "split.h"

typedef struct {
    EncCipher enc; /* first, for enc_release_private */
    long k;        /* updates since the start time */
} Private;

/* Encrypt and send the state, the forcing at update k and the parameters. */
static fmi2Status send(FmuInstance *fmu, ModelVars *m, Private *p) {
    double t = fmu->start_time + (double)p->k * m->Ts;
    const SplitValue out[] = {
        {m->x, 1, m->cx, "encrypting x"},
        {m->v, 1, m->cv, "encrypting v"},
        {m->x * m->x * m->x, 1, m->cx3, "encrypting x^3"},
        {cos(m->omega * t), 1, m->ccos, "encrypting cos(omega t)"},
        {m->v, 3, m->cv3, "encrypting v at scale 3"},
        {m->x, 2, m->cx2, "encrypting x at scale 2"},
        {m->Ts, 1, m->cTs, "encrypting Ts"},
        {m->gamma, 1, m->cGamma, "encrypting gamma"},
        {-m->delta, 1, m->cNegDelta, "encrypting -delta"},
        {-m->alpha, 1, m->cNegAlpha, "encrypting -alpha"},
        {-m->beta, 1, m->cNegBeta, "encrypting -beta"},
    };
    return split_encrypt_all(fmu, &p->enc, out, sizeof out / sizeof out[0], WIRE_LIMBS);
}

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    EncParams ep = ENC_PARAMS(m);
    if (fmu_check_sample_time(fmu, m->Ts) != fmi2OK) return fmi2Error;
    if (split_holder_start(fmu, &p->enc, &ep, m->keyFile, 1, WIRE_LIMBS) != fmi2OK) return fmi2Error;
    m->keyId = split_key_id(&p->enc);
    m->secretId = split_secret_id(&p->enc);
    p->k = 0;
    m->x = m->x0;
    m->v = m->v0;
    fmi2Status s = send(fmu, m, p);
    ENC_DIAGNOSTICS(&p->enc, m);
    return s;
}

/* The next state: the evaluator's x_next, v_next, decrypted with their own scales (v first, as
 * DuffingEncrypted). */
static fmi2Status receive(FmuInstance *fmu, ModelVars *m, Private *p) {
    double x, v;
    if (split_decrypt(fmu, &p->enc, m->cvNext, WIRE_LIMBS, "decrypting cvNext", &v) != fmi2OK ||
        split_decrypt(fmu, &p->enc, m->cxNext, WIRE_LIMBS, "decrypting cxNext", &x) != fmi2OK)
        return fmi2Error;
    m->v = v;
    m->x = x;
    return fmi2OK;
}

static fmi2Status do_step(FmuInstance *fmu, double t, double h) {
    (void)t;
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    if (fmu_one_sample(fmu, h, m->Ts) != fmi2OK) return fmi2Error;
    fmi2Status s = receive(fmu, m, p);
    if (s == fmi2OK) {
        p->k++;
        s = send(fmu, m, p);
    }
    ENC_DIAGNOSTICS(&p->enc, m);
    return s;
}

ENC_FMU_MODEL(Private, exit_init, do_step);
