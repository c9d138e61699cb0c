/* TeleopControllerEncrypted: eqs (8)-(9) in ciphertext, sampled at Ts
 * (scales and degrees in model.json and docs/fmus.md). */
#include "TeleopControllerEncrypted_vars.h"
#include "teleop_cipher.h"

typedef struct {
    EncCipher enc; /* first, for enc_release_private */
} Private;

static double sign(double v) { return (v > 0.0) - (v < 0.0); }

/* One side's tau (the polynomial TeleopControllerCloud evaluates too), decrypted. */
static fmi2Status side(FmuInstance *fmu, Private *p, int gain, int acc, int x_own, int x_other, int v_own,
                       int v_other, int friction, int sgn, int decode32, double *tau, const char *name) {
    if (teleop_tau(fmu, &p->enc, gain, acc, x_own, x_other, v_own, v_other, friction, sgn, name) != fmi2OK)
        return fmi2Error;
    return enc_decrypt(fmu, &p->enc, C_TAU, decode32, tau, name);
}

static fmi2Status evaluate(FmuInstance *fmu, ModelVars *m, Private *p) {
    const EncValue signals[] = {
        {C_XM, m->xm, "encrypting xm"}, {C_VM, m->vm, "encrypting vm"},
        {C_AM, m->am, "encrypting am"}, {C_XS, m->xs, "encrypting xs"},
        {C_VS, m->vs, "encrypting vs"}, {C_AS, m->as, "encrypting as"},
        {C_SM, sign(m->vm), "encrypting sign(vm)"},
        {C_SS, sign(m->seedSignDefect ? m->vm : m->vs), "encrypting the sign of tau_s"}};
    double tau_m, tau_s;
    if (ENC_ENCRYPT(fmu, &p->enc, signals) != fmi2OK ||
        side(fmu, p, C_GM, C_AM, C_XM, C_XS, C_VM, C_VS, C_FM, C_SM, m->decode32, &tau_m, "tau_m") != fmi2OK ||
        side(fmu, p, C_GS, C_AS, C_XS, C_XM, C_VS, C_VM, C_FS, C_SS, m->decode32, &tau_s, "tau_s") != fmi2OK)
        return fmi2Error;
    m->tau_m = tau_m;
    m->tau_s = tau_s;
    return fmi2OK;
}

/* The gains, encrypted once per run at scale 1. The seed profile encrypts the masses mm, ms and
 * -mms on their own and adds mm + (-mms), ms + (-mms) in ciphertext, as the seed code does. */
static fmi2Status encrypt_gains(FmuInstance *fmu, ModelVars *m, Private *p) {
    const EncValue shared[] = {{C_KP, m->kp, "encrypting kp"}, {C_KD, m->kd, "encrypting kd"},
                               {C_FM, m->cf * m->mu_m, "encrypting cf mu_m"},
                               {C_FS, m->cf * m->mu_s, "encrypting cf mu_s"}};
    if (!m->seedProfile) {
        const EncValue mass[] = {{C_GM, m->mm - m->mms, "encrypting mm - mms"},
                                 {C_GS, m->ms - m->mms, "encrypting ms - mms"}};
        return ENC_ENCRYPT(fmu, &p->enc, mass) == fmi2OK ? ENC_ENCRYPT(fmu, &p->enc, shared) : fmi2Error;
    }
    const EncValue mass[] = {{C_GM, m->mm, "encrypting mm"}, {C_GS, m->ms, "encrypting ms"},
                             {C_EX, -m->mms, "encrypting -mms"}};
    if (ENC_ENCRYPT(fmu, &p->enc, mass) != fmi2OK || ENC_ENCRYPT(fmu, &p->enc, shared) != fmi2OK)
        return fmi2Error;
    cipher_ctx *c = p->enc.ctx;
    int n = p->enc.limbs;
    ENC_TRY(fmu, &p->enc, cipher_add(c, enc_buf(&p->enc, C_GM), enc_buf(&p->enc, C_EX), enc_buf(&p->enc, C_GM), n),
            "mm + (-mms)");
    ENC_TRY(fmu, &p->enc, cipher_add(c, enc_buf(&p->enc, C_GS), enc_buf(&p->enc, C_EX), enc_buf(&p->enc, C_GS), n),
            "ms + (-mms)");
    return fmi2OK;
}

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    EncParams ep = ENC_PARAMS(m);
    if (fmu_check_sample_time(fmu, m->Ts) != fmi2OK || enc_check_decode(fmu, m->decode32) != fmi2OK ||
        (m->seedProfile && enc_check_seed_key(fmu, &ep) != fmi2OK))
        return fmi2Error;
    if (enc_start(fmu, &p->enc, &ep, N_CT) != fmi2OK) return fmi2Error;
    if (encrypt_gains(fmu, m, p) != fmi2OK) return fmi2Error;
    fmi2Status s = evaluate(fmu, m, p);
    ENC_DIAGNOSTICS(&p->enc, m);
    return s;
}

static fmi2Status do_step(FmuInstance *fmu, double t, double h) {
    (void)t;
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    if (fmu_sample_count(fmu, h, m->Ts) < 0) return fmi2Error;
    fmi2Status s = evaluate(fmu, m, p);
    ENC_DIAGNOSTICS(&p->enc, m);
    return s;
}

ENC_FMU_MODEL(Private, exit_init, do_step);
