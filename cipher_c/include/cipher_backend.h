/*
 * cipher_backend.h - what a cipher backend implements (for backend writers).
 *
 * A backend is a shared library libcipher_<name>.so that exports exactly one
 * symbol, CIPHER_BACKEND_SYMBOL:
 *
 *     const cipher_backend *encdyn_cipher_backend(void);
 *
 * returning a pointer to a constant table (libsodium style: required members
 * must be set, optional members may be NULL). Backends do only the integer
 * arithmetic on GMP values. The dispatcher (libcipher.so) does everything
 * else: limbs <-> mpz, header, length and modulus checks on every input,
 * scales, statistics, the shadow plaintext and the verdicts. So a backend
 * never sees a malformed ciphertext: every value it is given lies in
 * [0, modulus) (or, without modulus, |value| < 2^signed_capacity_bits).
 *
 * Randomness comes from the dispatcher's services table (never link
 * libcipher.so from a backend, never use GMP's gmp_rand*): create() receives
 * the key-generation stream and encrypt() the noise stream, so a seeded
 * context reproduces both its key and its ciphertexts.
 *
 * Backend state is owned by one context and used by one thread at a time, so
 * a backend may keep scratch mpz values in its state; it must not keep any
 * process-global mutable state.
 *
 * All members return CIPHER_OK or a negative CIPHER_E_* code.
 */
#ifndef ENCDYN_CIPHER_BACKEND_H
#define ENCDYN_CIPHER_BACKEND_H

#include <gmp.h>
#include <stddef.h>
#include <stdint.h>

#include "cipher.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CIPHER_BACKEND_ABI 3 /* 2: key_value and load replace key_bits and the exports;
                              * 3: blob ciphertexts (lattice schemes) */
#define CIPHER_BACKEND_SYMBOL "encdyn_cipher_backend"

/* Scheme tags of the bundled backends (ct[0] low 16 bits). A new backend
 * picks a tag not in this list, in 0x0100..0xFFFF. */
#define CIPHER_SCHEME_PLAIN 1
#define CIPHER_SCHEME_DYER 2
#define CIPHER_SCHEME_PAILLIER 3
#define CIPHER_SCHEME_SEAL_BFV 4
#define CIPHER_SCHEME_SEAL_CKKS 5

/* Largest random bound / prime the services handle, in bits. */
#define CIPHER_RANDOM_MAX_BITS 16384

/* A random stream owned by the dispatcher (ChaCha20; seeded or from OS
 * entropy). Opaque to backends. */
typedef struct cipher_rng cipher_rng;

typedef struct cipher_services {
    int abi_version; /* CIPHER_BACKEND_ABI */
    /* len uniformly random bytes. */
    int (*random_bytes)(cipher_rng *rng, void *buf, size_t len);
    /* out uniform in [0, bound); bound > 0 and at most CIPHER_RANDOM_MAX_BITS bits. */
    int (*random_below)(cipher_rng *rng, mpz_ptr out, mpz_srcptr bound);
    /* an odd probable prime of exactly `bits` bits (2 <= bits <=
     * CIPHER_RANDOM_MAX_BITS); 2 is never returned, so at 2 bits it is 3. */
    int (*random_prime)(cipher_rng *rng, mpz_ptr out, int bits);
} cipher_services;

typedef struct cipher_backend {
    int abi_version;     /* CIPHER_BACKEND_ABI */
    const char *name;    /* "dyer" */
    int scheme_tag;      /* CIPHER_SCHEME_* or a private tag */
    unsigned capabilities; /* CIPHER_CAP_*: must match the optional members present */
    /* 0 for schemes with a ciphertext modulus. > 0 for schemes without one
     * (plain): values are signed with |value| < 2^signed_capacity_bits, and
     * the dispatcher returns CIPHER_E_RANGE for results beyond it. */
    int signed_capacity_bits;

    /* ---- required ---- */
    /* Validate params (CIPHER_E_PARAM with a message naming the parameter
     * and its bound, written to err), generate the key from key_rng, and
     * keep svc for later encrypt() calls. */
    int (*create)(void **state, const cipher_params *params, const cipher_services *svc,
                  cipher_rng *key_rng, char *err, size_t errlen);
    void (*destroy)(void *state);
    /* The ciphertext modulus (values lie in [0, modulus)); NULL iff
     * signed_capacity_bits > 0. */
    mpz_srcptr (*modulus)(void *state);
    /* Plaintext bound B used by the verdicts: a decryption that is wrong
     * while |m| >= B/2 is a plaintext overflow, otherwise a noise overflow.
     * dyer: kappa; paillier: N. NULL: decryption is always exact (plain). */
    mpz_srcptr (*plaintext_modulus)(void *state);
    /* c = Enc(m); m is any integer (reduce it as the scheme does). */
    int (*encrypt)(void *state, mpz_ptr c, mpz_srcptr m, cipher_rng *noise_rng);
    /* m = Dec(c), centred (signed). *noise_bits: bits of the scheme's noise
     * magnitude at this decryption (dyer: |centred(c mod p)|), 0 if none. */
    int (*decrypt)(void *state, mpz_ptr m, int *noise_bits, mpz_srcptr c);
    int (*add)(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b);

    /* ---- optional (NULL: CIPHER_E_UNSUPPORTED / unknown name) ---- */
    int (*sub)(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b);
    int (*mul)(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b);
    int (*mul_int)(void *state, mpz_ptr out, mpz_srcptr a, int64_t v);
    /* ---- key values and key files (NULL names: the scheme has no key values, as plain) ---- */
    /* NULL-terminated names of the values a public / a secret key file holds, in file order. */
    const char *const *public_names;
    const char *const *secret_names;
    /* The key value named `which`, or NULL for an unknown name, for a secret one when
     * secret = 0, and for a secret one that a state made from a public file does not hold.
     * The dispatcher answers key_bits, the exports and key files through it. */
    mpz_srcptr (*key_value)(void *state, const char *which, int secret);
    /* Make a state from the values of a key file: values[] holds the public_names' values,
     * then (secret = 1) the secret_names'. Check that they form a key of params (CIPHER_E_PARAM,
     * a message naming the value). A public state (secret = 0) is never asked to decrypt, nor
     * to encrypt unless capabilities has CIPHER_CAP_PUBLIC_ENCRYPT. */
    int (*load)(void **state, const cipher_params *params, const cipher_services *svc,
                mpz_srcptr const *values, int secret, char *err, size_t errlen);

    /* ---- ABI 3: blob ciphertexts (lattice schemes) ----
     * A backend whose ciphertext is not one integer (a lattice ciphertext: polynomials of
     * hundreds of KB) sets blob_limbs. Its ciphertext value is then a block of at most
     * blob_limbs(state) limbs (ct[4 .. 4+L)) that only the backend reads and checks; modulus()
     * returns NULL, signed_capacity_bits is 0, encrypt/decrypt/add stay NULL and the dispatcher
     * calls the blob_* members instead. Header, scale, shadow, verdicts and statistics stay the
     * dispatcher's, so the exact diagnosis works unchanged: plaintext_modulus is the bound B.
     * Every blob_* member reads all of its inputs before it writes `out` (at most
     * blob_limbs limbs; *used receives the limbs written); in a failure it sets the message
     * returned by message(). */
    int (*blob_limbs)(void *state);
    /* out = Enc(m); x = m * resolution^k, for schemes that encrypt reals (CKKS). */
    int (*blob_encrypt)(void *state, int32_t *out, int *used, mpz_srcptr m, double x,
                        cipher_rng *noise_rng);
    /* Exact schemes set m (centred); approximate ones (CIPHER_CAP_APPROXIMATE) set *x.
     * *noise_bits as for decrypt. */
    int (*blob_decrypt)(void *state, mpz_ptr m, double *x, int *noise_bits, const int32_t *in,
                        int used);
    /* op: 0 add, 1 sub, 2 mul (with relinearization). */
    int (*blob_op)(void *state, int op, int32_t *out, int *used, const int32_t *a, int la,
                   const int32_t *b, int lb);
    int (*blob_mul_int)(void *state, int32_t *out, int *used, const int32_t *a, int la,
                        int64_t v);
    /* What the last failing member found (SEAL's own reason), or NULL. */
    const char *(*message)(void *state);
    /* ---- ABI 3: byte values in key files (lattice keys: public, relinearization, secret) ----
     * NULL-terminated names of the byte values a public / a secret key file holds after its
     * decimal ones (base64 lines). They are not in the key id: the public decimal values must
     * identify the key (seal-*: a hash of the public key). */
    const char *const *public_blob_names;
    const char *const *secret_blob_names;
    /* The bytes of the named value (valid while the state lives), CIPHER_OK; or a failure. */
    int (*blob_value)(void *state, const char *which, const unsigned char **data, size_t *len);
    /* load() for such a backend: the decimal values, then blobs[i] of lens[i] bytes in the
     * order of public_blob_names (then, secret = 1, secret_blob_names). */
    int (*load_blobs)(void **state, const cipher_params *params, const cipher_services *svc,
                      mpz_srcptr const *values, const unsigned char *const *blobs,
                      const size_t *lens, int secret, char *err, size_t errlen);
} cipher_backend;

typedef const cipher_backend *(*cipher_backend_entry)(void);

/* z = v for any int64_t (GMP's *_si take a long, 32 bits on some ABIs). */
static inline void cipher_mpz_set_i64(mpz_ptr z, int64_t v)
{
    uint64_t mag = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    mpz_import(z, 1, 1, sizeof mag, 0, 0, &mag);
    if (v < 0)
        mpz_neg(z, z);
}

#ifdef __cplusplus
}
#endif
#endif
