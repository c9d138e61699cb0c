/*
 * duffing_cipher.h - the ciphertext polynomial of eqs (3)-(5), shared by
 * DuffingEncrypted (which holds the key) and DuffingCloudUpdate (which has
 * only the public key), so that both evaluate the same operations in the
 * same order on the same encodings, and so give the same values.
 */
#ifndef ENCDYN_DUFFING_CIPHER_H
#define ENCDYN_DUFFING_CIPHER_H

#include "encrypted.h"

/* Ciphertext buffers: the parameters, the signals, then intermediate values and results. */
enum { C_TS, C_GAMMA, C_NDELTA, C_NALPHA, C_NBETA, C_X, C_V, C_X3, C_COS, C_A, C_TMP, C_V3, C_X2, C_VN, C_XN, N_CT };

/* a = gamma cos + (-delta) v + (-alpha) x + (-beta) x^3 into C_A, scale 2. */
fmi2Status duffing_acceleration(FmuInstance *fmu, EncCipher *e);
/* C_A += (-delta) v + (-alpha) x + (-beta) x^3: the part of a after the forcing term (the seed
 * profile of DuffingEncrypted puts its own forcing term into C_A first). */
fmi2Status duffing_add_restoring(FmuInstance *fmu, EncCipher *e);
/* v_next = Ts a + v into C_VN (scale 3), from C_A and C_V3. */
fmi2Status duffing_next_v(FmuInstance *fmu, EncCipher *e);
/* x_next = Ts v + x into C_XN, from buffer `ts` (Enc(Ts): C_TS, or the seed profile's Enc_1(Ts)),
 * C_V and C_X2 (scale 2 when Ts is at scale 1). */
fmi2Status duffing_next_x(FmuInstance *fmu, EncCipher *e, int ts);

#endif
