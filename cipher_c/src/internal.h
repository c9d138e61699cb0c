/* internal.h - shared between the dispatcher's translation units: the
 * context, the decoded operand, the random streams, the limb codec
 * (codec.c), the backend loader (loader.c) and key files (keyfile.c). */
#ifndef ENCDYN_CIPHER_INTERNAL_H
#define ENCDYN_CIPHER_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "cipher_backend.h"

#define RNG_BUFFER_BYTES 256
/* Shadow capacity of a blob backend: |m| < 2^256, far past any plaintext modulus t <= 2^60,
 * so a plaintext overflow is still seen exactly before the shadow saturates. */
#define CIPHER_BLOB_SHADOW_LIMBS 8

struct cipher_rng {
    unsigned char key[32];
    uint64_t block; /* ChaCha20 block counter of the next refill */
    unsigned char buf[RNG_BUFFER_BYTES];
    size_t pos; /* bytes of buf already used */
};

/* label distinguishes the streams of one seed (key generation, noise). */
int rng_init(cipher_rng *rng, const char *label, int has_seed, uint64_t seed);
/* The same, for one named stream of the seed (cipher_noise_stream); "" is rng_init's. */
int rng_init_stream(cipher_rng *rng, const char *label, const char *stream, int has_seed, uint64_t seed);
void rng_wipe(cipher_rng *rng);
int rng_bytes(cipher_rng *rng, void *buf, size_t len);
int rng_below(cipher_rng *rng, mpz_ptr out, mpz_srcptr bound);
int rng_prime(cipher_rng *rng, mpz_ptr out, int bits);

extern const cipher_services cipher_services_table;

#define CT_FLAGS_KNOWN (CIPHER_CT_SHADOW | CIPHER_CT_SHADOW_SATURATED | CIPHER_CT_NEGATIVE)

enum shadow_state { SH_NONE, SH_EXACT, SH_SATURATED };

/* One decoded ciphertext: value, scale and (test-bed mode) shadow. */
typedef struct operand {
    mpz_t v;
    int scale;
    int sh; /* enum shadow_state */
    mpz_t m;
    const int32_t *blob; /* blob backends: the value's limbs (in the input, or blob_tmp) */
    int L;               /* and their count */
} operand;

struct cipher_ctx {
    void *dl;
    const cipher_backend *be;
    void *state;
    cipher_params params;
    unsigned caps;
    int diag;
    int is_public; /* made from a public key: no secret, decrypt (and most encrypt) refused */
    int V;        /* value limbs */
    int S;        /* shadow limbs: V, or CIPHER_BLOB_SHADOW_LIMBS for a blob backend */
    int blob;     /* the backend's ciphertexts are blobs (cipher_backend.h, ABI 3) */
    int nlimbs;   /* 5 + V + S */
    int mod_bits; /* bits of the modulus, or the signed capacity */
    int dec_bytes;
    mpz_srcptr modulus; /* NULL: signed values (plain) */
    mpz_srcptr ptmod;   /* NULL: always exact */
    uint32_t fingerprint;
    char key_id[CIPHER_KEY_ID_CHARS + 1];
    char secret_id[CIPHER_KEY_ID_CHARS + 1]; /* "" for a public context */
    cipher_rng key_rng;
    cipher_rng noise_rng;
    char noise_stream[CIPHER_NOISE_STREAM_MAX + 1]; /* "" unless cipher_noise_stream named one */
    int64_t stats[CIPHER_STAT_COUNT];
    operand a, b, r;
    int32_t *wire_tmp; /* nlimbs: cipher_unpack's scratch */
    int32_t *blob_tmp; /* V: a blob backend's result before store() */
    char err[CIPHER_ERROR_BYTES];
};

/* cipher.c */
int fail(cipher_ctx *ctx, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* fail() for a backend member that returned rc in `op`, with the backend's own message. */
int backend_fail(cipher_ctx *ctx, int rc, const char *op);
void write_err(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
int bits_of(mpz_srcptr z);
void note_max(cipher_ctx *ctx, int which, int64_t v);
/* Count a call that a public context refuses and fail with CIPHER_E_KEY naming `op`. */
int refuse(cipher_ctx *ctx, const char *op);
/* Finish a context whose backend state exists: sizes, fingerprint, key id, operands. */
int ctx_finish(cipher_ctx *ctx, char *err, size_t errlen);
/* Undo everything cipher_create or cipher_key_load did before the failure. */
void ctx_abort(cipher_ctx *ctx);
int check_resolution(double r, char *err, size_t errlen);
int write_decimal(cipher_ctx *ctx, const char *what, mpz_srcptr z, char *buf, size_t buflen);

/* codec.c: limb arrays <-> operands */
void limbs_to_mpz(mpz_ptr z, const int32_t *src, int L);
int mpz_to_limbs(int32_t *dst, int V, mpz_srcptr z);
/* Decode ct (named `what` in messages) into op; never reads past n. */
int load(cipher_ctx *ctx, const char *what, const int32_t *ct, int n, operand *op);
/* Write op to out (n already checked); nothing is written on failure. */
int store(cipher_ctx *ctx, const operand *op, int32_t *out);
int check_out(cipher_ctx *ctx, const int32_t *out, int n);

/* loader.c: a backend by name or path */
/* caller: an address in the calling binary, whose directory's libcipher_<name>.so may be
 * loaded by path (NULL: none) */
int open_backend(const char *spec, const void *caller, void **dl, const cipher_backend **be,
                 char *err, size_t errlen);
int valid_name(const char *s);

/* keyfile.c: the canonical public text (what the key id hashes) */
int public_text(cipher_ctx *ctx, char **out, size_t *len);
/* hex of BLAKE2b-128 over label and text (key ids, checksums) */
/* ctx->secret_id: BLAKE2b-128 of the key id and the secret values ("" without a secret). */
int make_secret_id(cipher_ctx *ctx);
void labelled_hash(const char *label, const char *text, size_t len, char hex[CIPHER_KEY_ID_CHARS + 1]);

#endif
