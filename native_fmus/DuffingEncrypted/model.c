/* DuffingEncrypted: eqs (3)-(5) of the paper in ciphertext (scales and
 * degrees in model.json and docs/fmus.md). */
#include <math.h>

#include "DuffingEncrypted_vars.h"
#include "duffing_cipher.h"

typedef struct {
    EncCipher enc; /* first, for enc_release_private */
    long k;        /* updates since the start time */
} Private;

#define TRY(call, what) ENC_TRY(fmu, &p->enc, call, what)

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    EncParams ep = ENC_PARAMS(m);
    if (fmu_check_sample_time(fmu, m->Ts) != fmi2OK) return fmi2Error;
    if (enc_start(fmu, &p->enc, &ep, N_CT) != fmi2OK) return fmi2Error;
    const EncValue params[] = {
        {C_TS, m->Ts, "encrypting Ts"},          {C_GAMMA, m->gamma, "encrypting gamma"},
        {C_NDELTA, -m->delta, "encrypting -delta"}, {C_NALPHA, -m->alpha, "encrypting -alpha"},
        {C_NBETA, -m->beta, "encrypting -beta"}};
    if (ENC_ENCRYPT(fmu, &p->enc, params) != fmi2OK) return fmi2Error;
    p->k = 0;
    m->x = m->x0;
    m->v = m->v0;
    ENC_DIAGNOSTICS(&p->enc, m);
    return fmi2OK;
}

/* One update of eqs (3)-(5) in ciphertext. */
static fmi2Status update(FmuInstance *fmu, ModelVars *m, Private *p, double t) {
    cipher_ctx *c = p->enc.ctx;
    int n = p->enc.limbs;
#define B(i) enc_buf(&p->enc, (i))
    TRY(cipher_encrypt(c, m->x, 1, B(C_X), n), "encrypting x");
    TRY(cipher_encrypt(c, m->v, 1, B(C_V), n), "encrypting v");
    TRY(cipher_encrypt(c, m->x * m->x * m->x, 1, B(C_X3), n), "encrypting x^3");
    TRY(cipher_encrypt(c, cos(m->omega * t), 1, B(C_COS), n), "encrypting cos(omega t)");
    /* the polynomial DuffingCloudUpdate evaluates too; the encryptions between in this order */
    if (duffing_acceleration(fmu, &p->enc) != fmi2OK) return fmi2Error;
    TRY(cipher_encrypt(c, m->v, 3, B(C_V3), n), "encrypting v at scale 3");
    if (duffing_next_v(fmu, &p->enc) != fmi2OK) return fmi2Error;
    TRY(cipher_encrypt(c, m->x, 2, B(C_X2), n), "encrypting x at scale 2");
    if (duffing_next_x(fmu, &p->enc) != fmi2OK) return fmi2Error;
    double v, x;
    TRY(cipher_decrypt(c, B(C_VN), n, &v, NULL), "decrypting v");
    TRY(cipher_decrypt(c, B(C_XN), n, &x, NULL), "decrypting x");
#undef B
    m->v = v;
    m->x = x;
    return fmi2OK;
}

static fmi2Status do_step(FmuInstance *fmu, double t, double h) {
    (void)t;
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    long n = fmu_sample_count(fmu, h, m->Ts);
    if (n < 0) return fmi2Error;
    fmi2Status s = fmi2OK;
    for (long i = 0; i < n && s == fmi2OK; i++, p->k++)
        s = update(fmu, m, p, fmu->start_time + (double)p->k * m->Ts);
    ENC_DIAGNOSTICS(&p->enc, m);
    return s;
}

const FmuModel fmu_model = {
    FMU_MODEL_DESCRIPTION,
    .private_size = sizeof(Private),
    .exit_init = exit_init,
    .do_step = do_step,
    .release = enc_release_private,
};
