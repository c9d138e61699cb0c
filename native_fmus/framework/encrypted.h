/*
 * encrypted.h - what the encrypted models share: the cipher context with its
 * parameters (created in fmi2ExitInitializationMode, kept across fmi2Reset
 * when the key parameters are unchanged and seeded), a pool of ciphertext
 * buffers, error reporting, and the diagnostics outputs.
 */
#ifndef ENCDYN_ENCRYPTED_H
#define ENCDYN_ENCRYPTED_H

#include <stdint.h>

#include "cipher.h"
#include "fmu.h"

typedef struct {
    const char *cipher;
    int lambda, rho, rho_prime;
    double resolution;
    int seed, diagnose;
} EncParams;

typedef struct {
    cipher_ctx *ctx;
    EncParams key;  /* parameters the context was made with (cipher: owned copy) */
    char *backend;  /* what was passed to cipher_create */
    int limbs;      /* n of every ciphertext buffer */
    int n_buffers;
    int32_t *pool;
} EncCipher;

/* Every encrypted model's ModelVars has the cipher parameters and the
 * diagnostics of docs/fmu_contract.md under the same names. */
#define ENC_PARAMS(m) \
    ((EncParams){(m)->cipher, (m)->lambda, (m)->rho, (m)->rhoPrime, (m)->resolution, (m)->seed, (m)->diagnose})
#define ENC_DIAGNOSTICS(e, m) \
    enc_diagnostics((e), &(m)->overflowPlaintext, &(m)->overflowNoise, &(m)->overflowEvents, \
                    &(m)->maxPlaintextBits, &(m)->maxNoiseBits, &(m)->unclassifiedDecryptions)

/* Make the context ready for a run and provide n_buffers ciphertexts: reuse
 * the existing context (cipher_restart) when cipher, lambda, rho, rhoPrime,
 * seed and diagnose are unchanged and seed >= 0, else create a new one.
 * Refuses schemes that cannot multiply ciphertexts. Logs naming the
 * parameters on failure. */
fmi2Status enc_start(FmuInstance *fmu, EncCipher *e, const EncParams *p, int n_buffers);
/* n_buffers ciphertext buffers for e->ctx (kept when the sizes are unchanged); fmi2Error when
 * out of memory, with nothing logged. */
fmi2Status enc_pool(FmuInstance *fmu, EncCipher *e, int n_buffers);
/* Free the context (and its backend string), keeping the pool. */
void enc_drop(FmuInstance *fmu, EncCipher *e);
int32_t *enc_buf(EncCipher *e, int i);
/* Log a failed cipher call (rc < 0) with the library's message and return fmi2Error. */
fmi2Status enc_fail(FmuInstance *fmu, const EncCipher *e, const char *what, int rc);
/* Return enc_fail(fmu, e, what, rc) from the caller when a cipher call fails. */
#define ENC_TRY(fmu, e, call, what)                                   \
    do {                                                              \
        int rc_ = (call);                                             \
        if (rc_ != CIPHER_OK) return enc_fail((fmu), (e), (what), rc_); \
    } while (0)

/* One value to encrypt at scale 1 into buffer `buf`; `what` names it on failure. */
typedef struct {
    int buf;
    double value;
    const char *what;
} EncValue;
/* Encrypt every value of an EncValue array, stopping at the first failure (logged). */
fmi2Status enc_encrypt_values(FmuInstance *fmu, EncCipher *e, const EncValue *values, size_t n);
#define ENC_ENCRYPT(fmu, e, values) enc_encrypt_values((fmu), (e), (values), sizeof(values) / sizeof(values)[0])
/* How a decryption is decoded (parameter decode32, docs/fmu_contract.md): the exact integer m
 * (GMP, the default), or m through a 32-bit int as the seed authors' code does with
 * static_cast<int> of a Boost cpp_int, which saturates at INT32_MIN / INT32_MAX (Boost 1.7x
 * eval_convert_to), or with the two's-complement wrap-around of a plain integer cast. */
enum { ENC_DECODE_EXACT = 0, ENC_DECODE_INT32_SATURATE = 1, ENC_DECODE_INT32_WRAP = 2 };
/* Decrypt buffer `buf` and decode it with its own scale by `decode` into *x; logs naming `what`
 * on failure. An m that fits an int32 decodes the same way in every mode. */
fmi2Status enc_decrypt(FmuInstance *fmu, EncCipher *e, int buf, int decode, double *x, const char *what);
/* The int32 the seed's decode makes of the decimal integer `m`: 1 when m fits (*out = m), else 0
 * with *out saturated (ENC_DECODE_INT32_SATURATE) or wrapped modulo 2^32 (ENC_DECODE_INT32_WRAP). */
int enc_int32_of_decimal(const char *m, int decode, int32_t *out);
/* fmi2Error naming the parameter unless decode is one of the ENC_DECODE_ values. */
fmi2Status enc_check_decode(FmuInstance *fmu, int decode);
/* The seed code reads kappa and p from a table of primes that starts at 31 bits: fmi2Error naming
 * lambda and nu = rhoPrime - rho when either is below it (the seed profiles). */
#define ENC_SEED_PRIME_FLOOR 31
fmi2Status enc_check_seed_key(FmuInstance *fmu, const EncParams *p);
/* Fill the diagnostics outputs from the context statistics. unclassified counts the decryptions
 * whose verdict is unknown: they were not checked, so events = 0 says nothing about them. */
void enc_diagnostics(const EncCipher *e, int *plaintext, int *noise, int *events, int *max_plain_bits,
                     int *max_noise_bits, int *unclassified);
void enc_release(FmuInstance *fmu, EncCipher *e);
/* FmuModel.release of a model whose private block begins with its EncCipher. */
void enc_release_private(FmuInstance *fmu);

/* An encrypted model's FmuModel: its private data (private_type) starts with the EncCipher
 * that enc_release_private frees. */
#define ENC_FMU_MODEL(private_type, exit_init_fn, do_step_fn)                                         \
    const FmuModel fmu_model = {FMU_MODEL_DESCRIPTION, .private_size = sizeof(private_type),          \
                                .exit_init = (exit_init_fn), .do_step = (do_step_fn),                  \
                                .release = enc_release_private}

#endif
