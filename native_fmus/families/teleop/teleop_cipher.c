/* teleop_cipher.c - one side of eqs (8)-(9) on ciphertexts (teleop_cipher.h). */
#include "teleop_cipher.h"

#define TRY(call) ENC_TRY(fmu, e, call, name)
#define B(i) enc_buf(e, (i))

fmi2Status teleop_tau(FmuInstance *fmu, EncCipher *e, int gain, int acc, int x_own, int x_other, int v_own,
                      int v_other, int friction, int sgn, const char *name) {
    cipher_ctx *c = e->ctx;
    int n = e->limbs;
    TRY(cipher_mul(c, B(gain), B(acc), B(C_TAU), n));
    TRY(cipher_sub(c, B(x_other), B(x_own), B(C_EX), n));
    TRY(cipher_mul(c, B(C_KP), B(C_EX), B(C_TMP), n));
    TRY(cipher_add(c, B(C_TAU), B(C_TMP), B(C_TAU), n));
    TRY(cipher_sub(c, B(v_other), B(v_own), B(C_EV), n));
    TRY(cipher_mul(c, B(C_KD), B(C_EV), B(C_TMP), n));
    TRY(cipher_add(c, B(C_TAU), B(C_TMP), B(C_TAU), n));
    TRY(cipher_mul(c, B(friction), B(sgn), B(C_TMP), n));
    TRY(cipher_add(c, B(C_TAU), B(C_TMP), B(C_TAU), n));
    return fmi2OK;
}
