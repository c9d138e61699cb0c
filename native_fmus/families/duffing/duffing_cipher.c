/* duffing_cipher.c - eqs (3)-(5) on ciphertexts (duffing_cipher.h). */
#include "duffing_cipher.h"

#define TRY(call, what) ENC_TRY(fmu, e, call, what)
#define B(i) enc_buf(e, (i))

fmi2Status duffing_acceleration(FmuInstance *fmu, EncCipher *e) {
    cipher_ctx *c = e->ctx;
    int n = e->limbs;
    TRY(cipher_mul(c, B(C_GAMMA), B(C_COS), B(C_A), n), "a: gamma * cos(omega t)");
    return duffing_add_restoring(fmu, e);
}

fmi2Status duffing_add_restoring(FmuInstance *fmu, EncCipher *e) {
    cipher_ctx *c = e->ctx;
    int n = e->limbs;
    TRY(cipher_mul(c, B(C_NDELTA), B(C_V), B(C_TMP), n), "a: -delta * v");
    TRY(cipher_add(c, B(C_A), B(C_TMP), B(C_A), n), "a: + (-delta v)");
    TRY(cipher_mul(c, B(C_NALPHA), B(C_X), B(C_TMP), n), "a: -alpha * x");
    TRY(cipher_add(c, B(C_A), B(C_TMP), B(C_A), n), "a: + (-alpha x)");
    TRY(cipher_mul(c, B(C_NBETA), B(C_X3), B(C_TMP), n), "a: -beta * x^3");
    TRY(cipher_add(c, B(C_A), B(C_TMP), B(C_A), n), "a: + (-beta x^3)");
    return fmi2OK;
}

fmi2Status duffing_next_v(FmuInstance *fmu, EncCipher *e) {
    TRY(cipher_mul(e->ctx, B(C_TS), B(C_A), B(C_VN), e->limbs), "v: Ts * a");
    TRY(cipher_add(e->ctx, B(C_VN), B(C_V3), B(C_VN), e->limbs), "v: + v");
    return fmi2OK;
}

fmi2Status duffing_next_x(FmuInstance *fmu, EncCipher *e, int ts) {
    TRY(cipher_mul(e->ctx, B(ts), B(C_V), B(C_XN), e->limbs), "x: Ts * v");
    TRY(cipher_add(e->ctx, B(C_XN), B(C_X2), B(C_XN), e->limbs), "x: + x");
    return fmi2OK;
}
