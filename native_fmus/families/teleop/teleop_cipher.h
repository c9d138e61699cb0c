/*
 * teleop_cipher.h - one side of eqs (8)-(9) on ciphertexts, shared by
 * TeleopControllerEncrypted (which holds the key) and TeleopControllerCloud
 * (which has only the public key), so that both evaluate the same operations
 * in the same order and so give the same values.
 */
#ifndef ENCDYN_TELEOP_CIPHER_H
#define ENCDYN_TELEOP_CIPHER_H

#include "encrypted.h"

enum {
    /* gains */
    C_GM, C_GS, C_KP, C_KD, C_FM, C_FS,
    /* signals */
    C_XM, C_VM, C_AM, C_XS, C_VS, C_AS, C_SM, C_SS,
    /* differences, products, result */
    C_EX, C_EV, C_TMP, C_TAU,
    N_CT
};

/* tau = gain acc + kp (x_other - x_own) + kd (v_other - v_own) + friction sgn into C_TAU, scale 2
 * (arguments: buffer indices); `name` names a failure. */
fmi2Status teleop_tau(FmuInstance *fmu, EncCipher *e, int gain, int acc, int x_own, int x_other, int v_own,
                      int v_other, int friction, int sgn, const char *name);

#endif
