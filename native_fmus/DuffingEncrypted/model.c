/* DuffingEncrypted: eqs (3)-(5) of the paper in ciphertext (scales and
 * degrees in model.json and docs/fmus.md), or the seed authors' variant of
 * them (seedProfile). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "DuffingEncrypted_vars.h"
#include "duffing_cipher.h"

/* The shared buffers (duffing_cipher.h; C_V3 and C_X2 hold v and x at the scales of Ts a and
 * Ts v), and the seed profile's Enc(1) and Enc_1(Ts) (its position update's Ts). */
enum { C_ONE = N_CT, C_TS1, N_BUFFERS };

/* Largest plaintext integer the seed profile passes to cipher_mul_int (|m| < 2^53: exact in double). */
#define SEED_MAX_FACTOR 9007199254740992.0

typedef struct {
    EncCipher enc; /* first, for enc_release_private */
    long k;        /* updates since the start time */
} Private;

#define TRY(call, what) ENC_TRY(fmu, &p->enc, call, what)
#define B(i) enc_buf(&p->enc, (i))

/* Ts in the velocity update is encoded at scale 1 (eqs (3)-(5)) or, in the seed profile, at
 * scale 2; the position update takes Ts at scale 1 in both. */
static int ts_scale(const ModelVars *m) { return m->seedProfile ? 2 : 1; }

/* Enc(Ts), Enc(gamma), Enc(-delta), Enc(-alpha), Enc(-beta), in this order (it fixes which noise
 * draws each takes). The seed profile encrypts Enc(1) instead of gamma, then Enc_1(Ts), last: its
 * forcing is a plaintext input times Enc(1), and its position update takes Ts at scale 1. */
static fmi2Status encrypt_parameters(FmuInstance *fmu, ModelVars *m, Private *p) {
    cipher_ctx *c = p->enc.ctx;
    int n = p->enc.limbs;
    TRY(cipher_encrypt(c, m->Ts, ts_scale(m), B(C_TS), n), "encrypting Ts");
    if (!m->seedProfile) TRY(cipher_encrypt(c, m->gamma, 1, B(C_GAMMA), n), "encrypting gamma");
    const EncValue params[] = {{C_NDELTA, -m->delta, "encrypting -delta"},
                               {C_NALPHA, -m->alpha, "encrypting -alpha"},
                               {C_NBETA, -m->beta, "encrypting -beta"}};
    if (ENC_ENCRYPT(fmu, &p->enc, params) != fmi2OK) return fmi2Error;
    if (!m->seedProfile) return fmi2OK;
    /* Enc(1) is the integer round(1/Delta) (1 at scale 1); labelled scale 2, the plaintext forcing
     * at scale 1 times it is a scale-2 term of a, as the products of ciphertexts are. */
    char one[32];
    snprintf(one, sizeof one, "%.0f", round(1.0 / m->resolution));
    TRY(cipher_encrypt_integer(c, one, 2, B(C_ONE), n), "encrypting 1 (the seed profile's Enc(1))");
    TRY(cipher_encrypt(c, m->Ts, 1, B(C_TS1), n), "encrypting Ts at scale 1 (the seed profile's x update)");
    return fmi2OK;
}

static fmi2Status exit_init(FmuInstance *fmu) {
    ModelVars *m = fmu->vars;
    Private *p = fmu->priv;
    EncParams ep = ENC_PARAMS(m);
    if (fmu_check_sample_time(fmu, m->Ts) != fmi2OK || enc_check_decode(fmu, m->decode32) != fmi2OK)
        return fmi2Error;
    if (m->seedProfile && enc_check_seed_key(fmu, &ep) != fmi2OK) return fmi2Error;
    if (m->seedProfile && !(1.0 / m->resolution < SEED_MAX_FACTOR)) {
        fmu_log(fmu, fmi2Error, "seedProfile: 1/resolution = %g must be below 2^53", 1.0 / m->resolution);
        return fmi2Error;
    }
    if (enc_start(fmu, &p->enc, &ep, N_BUFFERS) != fmi2OK) return fmi2Error;
    if (encrypt_parameters(fmu, m, p) != fmi2OK) return fmi2Error;
    p->k = 0;
    m->x = m->x0;
    m->v = m->v0;
    ENC_DIAGNOSTICS(&p->enc, m);
    return fmi2OK;
}

/* a += gamma cos(omega t) (both encrypted), or in the seed profile the plaintext forcing
 * gamma sin(omega t + omega pi/2) at scale 1 times Enc(1). */
static fmi2Status forcing(FmuInstance *fmu, ModelVars *m, Private *p, double t) {
    cipher_ctx *c = p->enc.ctx;
    int n = p->enc.limbs;
    if (!m->seedProfile) {
        TRY(cipher_encrypt(c, cos(m->omega * t), 1, B(C_COS), n), "encrypting cos(omega t)");
        /* the polynomial DuffingCloudUpdate evaluates too */
        return duffing_acceleration(fmu, &p->enc);
    }
    double f = round(m->gamma * sin(m->omega * t + m->omega * 3.14159265358979323846 / 2) / m->resolution);
    if (!(fabs(f) < SEED_MAX_FACTOR)) {
        fmu_log(fmu, fmi2Error, "seedProfile: the forcing gamma sin(omega t + omega pi/2) / resolution = %g "
                "at t = %g is not below 2^53", f, t);
        return fmi2Error;
    }
    TRY(cipher_mul_int(c, B(C_ONE), (int64_t)f, B(C_A), n), "a: gamma sin(omega t + omega pi/2) * Enc(1)");
    return duffing_add_restoring(fmu, &p->enc);
}

/* One update of eqs (3)-(5) in ciphertext. */
static fmi2Status update(FmuInstance *fmu, ModelVars *m, Private *p, double t) {
    cipher_ctx *c = p->enc.ctx;
    int n = p->enc.limbs;
    int sv = ts_scale(m) + 2, sx = 2; /* scales of Ts a and of Ts v */
    if (m->reencryptParameters && encrypt_parameters(fmu, m, p) != fmi2OK) return fmi2Error;
    TRY(cipher_encrypt(c, m->x, 1, B(C_X), n), "encrypting x");
    TRY(cipher_encrypt(c, m->v, 1, B(C_V), n), "encrypting v");
    TRY(cipher_encrypt(c, m->x * m->x * m->x, 1, B(C_X3), n), "encrypting x^3");
    /* a = forcing + (-delta) v + (-alpha) x + (-beta) x^3, scale 2 */
    if (forcing(fmu, m, p, t) != fmi2OK) return fmi2Error;
    /* v_next = Ts a + v (scale 3, seed profile 4); x_next = Ts v + x (scale 2) */
    TRY(cipher_encrypt(c, m->v, sv, B(C_V3), n), "encrypting v at the scale of Ts a");
    if (duffing_next_v(fmu, &p->enc) != fmi2OK) return fmi2Error;
    TRY(cipher_encrypt(c, m->x, sx, B(C_X2), n), "encrypting x at the scale of Ts v");
    if (duffing_next_x(fmu, &p->enc, m->seedProfile ? C_TS1 : C_TS) != fmi2OK) return fmi2Error;
    double v, x;
    if (enc_decrypt(fmu, &p->enc, C_VN, m->decode32, &v, "decrypting v") != fmi2OK ||
        enc_decrypt(fmu, &p->enc, C_XN, m->decode32, &x, "decrypting x") != fmi2OK)
        return fmi2Error;
    m->v = v;
    m->x = x;
    return fmi2OK;
}
#undef B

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

ENC_FMU_MODEL(Private, exit_init, do_step);
