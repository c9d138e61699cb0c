/*
 * cipher.h - EncDyn's cipher-independent C ABI.
 *
 * One interface for every homomorphic scheme: a context is created from a
 * backend name ("dyer", "plain", "paillier") or from a path to a backend
 * shared library, so a user swaps ciphers without rebuilding the FMU that
 * calls this library (the paper's "exchange cypher.dll").
 *
 * Conventions (libsodium style):
 *   - functions return CIPHER_OK (0) on success and a negative CIPHER_E_* code
 *     on failure; the context keeps a message for the last failure
 *     (cipher_last_error). The library never aborts, exits or prints.
 *   - sizes exist both as macros and as functions.
 *   - a context is never shared: two contexts, in one thread or in two, have
 *     no mutable state in common. One context must not be used from two
 *     threads at once.
 *
 * Ciphertext layout (every ciphertext at every boundary: C, Modelica, FMU,
 * Python) is an array of n signed 32-bit limbs, n >= cipher_ct_limbs(ctx):
 *
 *   ct[0]  magic and scheme: (CIPHER_MAGIC << 16) | scheme tag (16 bits)
 *   ct[1]  scale exponent k: the ciphertext encodes x = m * resolution^k
 *   ct[2]  used value limbs L (0 <= L <= V)
 *   ct[3]  flags (low 8 bits, CIPHER_CT_*) | key fingerprint << 8 (24 bits)
 *   ct[4 .. 4+V)         ciphertext value, unsigned, least significant limb
 *                        first, each limb a uint32 stored as int32; the value
 *                        is below the scheme's ciphertext modulus
 *   ct[4+V]              shadow: signed count of shadow limbs (sign of m)
 *   ct[5+V .. 5+2V)      shadow: |m|, least significant limb first
 *
 * V = cipher_value_limbs(ctx). The shadow is the exact plaintext integer m
 * the ciphertext should decrypt to; it exists only in test-bed mode
 * (CIPHER_DIAGNOSE) and lets decryptions be classified exactly (docs/architecture.md,
 * decision 3) while every intermediate |m| fits the shadow's V limbs. Once
 * |m| outgrows them, CIPHER_CT_SHADOW_SATURATED is set and m is no longer
 * known (a later x - x may well bring it back to 0): a decryption of a
 * saturated ciphertext claims nothing, its verdict is CIPHER_VERDICT_UNKNOWN.
 * Limbs past 5+2V are left untouched.
 */
#ifndef ENCDYN_CIPHER_H
#define ENCDYN_CIPHER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define CIPHER_API __declspec(dllexport)
#else
#define CIPHER_API __attribute__((visibility("default")))
#endif
/* On every function returning a code: ignoring a failure is a compile error under -Werror. */
#if defined(__GNUC__)
#define CIPHER_CHECK __attribute__((warn_unused_result))
#else
#define CIPHER_CHECK
#endif

/* ---- return codes ------------------------------------------------------ */
#define CIPHER_OK 0
#define CIPHER_E_PARAM (-1)       /* a parameter is out of its documented range */
#define CIPHER_E_BACKEND (-2)     /* backend not found, not loadable, or wrong ABI */
#define CIPHER_E_BUFFER (-3)      /* n is smaller than cipher_ct_limbs() */
#define CIPHER_E_HEADER (-4)      /* bad magic, foreign scheme or key, bad length */
#define CIPHER_E_RANGE (-5)       /* value >= modulus, or not encodable */
#define CIPHER_E_SCALE (-6)       /* operands of add/sub carry different scales */
#define CIPHER_E_UNSUPPORTED (-7) /* the scheme cannot do this operation */
#define CIPHER_E_NOMEM (-8)
#define CIPHER_E_RANDOM (-9)      /* the random source failed */
#define CIPHER_E_STATE (-10)      /* key material not exportable from this context */
#define CIPHER_E_KEY (-11)        /* needs the secret key, and this is a public context */
#define CIPHER_E_KEYFILE (-12)    /* key text or file malformed: truncated, foreign, tampered,
                                   * wrong version or kind, or a secret file others can read */
#define CIPHER_E_DEPTH (-13)      /* out of multiplicative depth: no level left to rescale (seal-ckks) */

CIPHER_API const char *cipher_strerror(int code);

/* ---- sizes --------------------------------------------------------------- */
#define CIPHER_MAGIC 0x4544 /* "ED" */
#define CIPHER_HEADER_LIMBS 4
#define CIPHER_ERROR_BYTES 256
/* Largest scale exponent k a ciphertext may carry (0 <= k <= this). */
#define CIPHER_MAX_SCALE 4096
/* plain's fixed capacity: |m| < 2^CIPHER_PLAIN_CAPACITY_BITS, else CIPHER_E_RANGE. */
#define CIPHER_PLAIN_CAPACITY_BITS 4096
CIPHER_API int cipher_header_limbs(void);
CIPHER_API int cipher_error_bytes(void);

/* flags in ct[3] */
#define CIPHER_CT_SHADOW 0x01           /* diagnostic: the shadow plaintext is present */
#define CIPHER_CT_SHADOW_SATURATED 0x02 /* |m| exceeded the shadow capacity */
#define CIPHER_CT_NEGATIVE 0x04         /* value is negative (schemes without modulus) */

/* ---- context ------------------------------------------------------------ */
typedef struct cipher_ctx cipher_ctx;

/* Flags of cipher_params.flags. */
#define CIPHER_DIAGNOSE 0x01   /* test-bed mode: carry shadow plaintexts, classify decryptions */
#define CIPHER_EXPOSE_KEY 0x02 /* allow cipher_secret_export (tests only; never in an FMU) */
#define CIPHER_INSECURE 0x04   /* seal-*: accept parameters below 128-bit security */

typedef struct cipher_params {
    int lambda;        /* dyer: bits of p; paillier: bits of N; plain: unused */
    int rho;           /* dyer: rho of Gen */
    int rho_prime;     /* dyer: rho' of Gen; nu = rho' - rho */
    double resolution; /* encoder resolution Delta > 0: m = round(x / Delta^k) */
    int has_seed;      /* 0: keys and noise from OS entropy; 1: from seed */
    uint64_t seed;     /* seed of the deterministic CSPRNG (ChaCha20) */
    unsigned flags;    /* CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY */
} cipher_params;

/* Create a context. `backend` is a name ("dyer", "plain", "paillier"),
 * looked up as libcipher_<name>.so next to libcipher.so and then in each
 * directory of ENCDYN_CIPHER_PATH (colon-separated), or a path containing
 * '/'. On failure *ctx is NULL and, when err is not NULL, a message naming
 * the parameter and the bound is written there (errlen bytes at most). */
CIPHER_API CIPHER_CHECK int cipher_create(cipher_ctx **ctx, const char *backend, const cipher_params *params,
                             char *err, size_t errlen);
CIPHER_API void cipher_free(cipher_ctx *ctx);
/* Reuse a context (and so its key) for a new run: restart the noise stream
 * and clear the statistics so that the context then behaves exactly like a
 * fresh one created with the same parameters and the given resolution.
 * Lets a sweep generate one key per distinct (lambda, rho, rho', seed). */
CIPHER_API CIPHER_CHECK int cipher_restart(cipher_ctx *ctx, double resolution);
/* Draw this context's noise from its own stream `stream` (at most
 * CIPHER_NOISE_STREAM_MAX bytes), from now on and after every restart. With a
 * seed the stream is derived from (seed, stream), so that two contexts of one
 * seed (two key holders of one system) never share a draw and a run stays
 * reproducible; without a seed, and for contexts from key files, it is fresh OS
 * entropy. The default stream "" is the one cipher_create starts with. */
#define CIPHER_NOISE_STREAM_MAX 255
CIPHER_API CIPHER_CHECK int cipher_noise_stream(cipher_ctx *ctx, const char *stream);

CIPHER_API const char *cipher_last_error(const cipher_ctx *ctx);
CIPHER_API const char *cipher_scheme_name(const cipher_ctx *ctx);
CIPHER_API int cipher_scheme_tag(const cipher_ctx *ctx);

/* Capabilities: bit set of CIPHER_CAP_*. */
#define CIPHER_CAP_ENCRYPTED 0x01 /* the scheme hides plaintexts (plain does not) */
#define CIPHER_CAP_ADD 0x02
#define CIPHER_CAP_SUB 0x04
#define CIPHER_CAP_MUL 0x08     /* ciphertext x ciphertext */
#define CIPHER_CAP_MUL_INT 0x10 /* ciphertext x plaintext integer */
#define CIPHER_CAP_DIAGNOSE 0x20
#define CIPHER_CAP_PUBLIC_ENCRYPT 0x40 /* a public context can encrypt (paillier, seal-*) */
#define CIPHER_CAP_APPROXIMATE 0x80    /* decryptions are approximate (seal-ckks) */
CIPHER_API unsigned cipher_capabilities(const cipher_ctx *ctx);

/* Key sizes in bits by name: dyer "p" "kappa" "q" "N"; paillier "N" "N2";
 * every scheme "modulus" (the ciphertext modulus). -1 for an unknown name. */
CIPHER_API int cipher_key_bits(const cipher_ctx *ctx, const char *which);
/* V: limbs of one ciphertext value; and n needed for a whole ciphertext. */
CIPHER_API int cipher_value_limbs(const cipher_ctx *ctx);
CIPHER_API int cipher_ct_limbs(const cipher_ctx *ctx);
/* Bytes of a buffer that always holds any decimal this context writes
 * (cipher_decrypt_integer, cipher_public_export, cipher_secret_export),
 * sign and terminating NUL included. */
CIPHER_API int cipher_decimal_bytes(const cipher_ctx *ctx);
CIPHER_API double cipher_resolution(const cipher_ctx *ctx);

/* ---- encryption --------------------------------------------------------- */
/* Encode x at scale k (m = round(x / Delta^k), ties away from zero) and
 * encrypt. Any scale k >= 0 may be used: constants are encoded at the scale
 * of the term they are added to. While pow(Delta, k) is a normal double, m is
 * exactly round(x / pow(Delta, k)) in double; beyond, x / Delta^k is rounded
 * exactly. CIPHER_E_RANGE if |m| would reach both 2^1024 and the modulus
 * (plain: its capacity 2^CIPHER_PLAIN_CAPACITY_BITS). */
CIPHER_API CIPHER_CHECK int cipher_encrypt(cipher_ctx *ctx, double x, int scale, int32_t *ct, int n);
/* Encrypt the integer m given in decimal (optionally signed) at scale k. */
CIPHER_API CIPHER_CHECK int cipher_encrypt_integer(cipher_ctx *ctx, const char *m, int scale, int32_t *ct, int n);

/* Verdicts of a decryption (docs/architecture.md, decision 3: exact overflow diagnosis). */
#define CIPHER_VERDICT_EXACT 0
#define CIPHER_VERDICT_PLAINTEXT_OVERFLOW 1 /* |m| >= kappa/2: the L side of eq. (1) */
#define CIPHER_VERDICT_NOISE_OVERFLOW 2     /* m fits, noisy integer left (-p/2, p/2): the R side */
#define CIPHER_VERDICT_UNKNOWN 3            /* m not known: diagnosis off, no shadow, or a
                                             * saturated shadow */
/* An approximate scheme (CIPHER_CAP_APPROXIMATE, seal-ckks) decrypts a real x'; the result is
 * put back on the fixed-point grid, m = round(x' / Delta^k), so that the value is exact (the
 * verdict EXACT) while the scheme's error stays below Delta^k / 2; past that it is a noise
 * overflow, and a plaintext overflow when |m Delta^k| >= B/2, B then bounding the value.
 * plain decrypts exactly by construction: its verdict is always EXACT.
 * B above is the plaintext modulus: kappa for dyer, N for paillier.
 * Shadow propagation: add/sub/mul/mul_int act exactly on the shadows; a
 * product with an exact zero is an exact zero; otherwise a missing shadow
 * gives a missing one and a saturated shadow a saturated one. Every
 * decryption is counted under exactly one verdict (CIPHER_STAT_EXACT ..
 * CIPHER_STAT_NOISE_OVERFLOWS, CIPHER_STAT_UNCLASSIFIED). */

/* Decrypt and decode with the ciphertext's own scale: *x = m * Delta^k,
 * right to double precision at every scale. CIPHER_E_RANGE (x and verdict
 * not written) if m * Delta^k is beyond the largest double or, m != 0, below
 * the smallest. verdict may be NULL. */
CIPHER_API CIPHER_CHECK int cipher_decrypt(cipher_ctx *ctx, const int32_t *ct, int n, double *x, int *verdict);
/* Decrypt to the exact integer m in decimal; a buffer of
 * cipher_decimal_bytes(ctx) bytes always suffices. scale and verdict may be
 * NULL. */
CIPHER_API CIPHER_CHECK int cipher_decrypt_integer(cipher_ctx *ctx, const int32_t *ct, int n, char *buf,
                                      size_t buflen, int *scale, int *verdict);

/* ---- homomorphic operations (out may alias a or b; all buffers n limbs) --- */
CIPHER_API CIPHER_CHECK int cipher_add(cipher_ctx *ctx, const int32_t *a, const int32_t *b, int32_t *out, int n);
CIPHER_API CIPHER_CHECK int cipher_sub(cipher_ctx *ctx, const int32_t *a, const int32_t *b, int32_t *out, int n);
/* ciphertext x ciphertext: scales add (CIPHER_E_RANGE past CIPHER_MAX_SCALE). */
CIPHER_API CIPHER_CHECK int cipher_mul(cipher_ctx *ctx, const int32_t *a, const int32_t *b, int32_t *out, int n);
/* ciphertext x plaintext integer v: the scale is unchanged. */
CIPHER_API CIPHER_CHECK int cipher_mul_int(cipher_ctx *ctx, const int32_t *a, int64_t v, int32_t *out, int n);

/* ---- statistics (per context) ------------------------------------------- */
#define CIPHER_STAT_ENCRYPTIONS 0
#define CIPHER_STAT_DECRYPTIONS 1
#define CIPHER_STAT_ADDITIONS 2 /* add and sub */
#define CIPHER_STAT_MULTIPLICATIONS 3
#define CIPHER_STAT_INT_MULTIPLICATIONS 4
#define CIPHER_STAT_EXACT 5 /* decryptions classified exact */
#define CIPHER_STAT_PLAINTEXT_OVERFLOWS 6
#define CIPHER_STAT_NOISE_OVERFLOWS 7
#define CIPHER_STAT_MAX_PLAINTEXT_BITS 8 /* largest |m| seen, in bits: from the shadow of every
                                          * ciphertext produced or decrypted in test-bed mode
                                          * (32V+1 if saturated), else from decoded values */
#define CIPHER_STAT_MAX_NOISE_BITS 9     /* largest |c mod p| (centred) seen at decryption, in bits */
#define CIPHER_STAT_UNCLASSIFIED 10      /* decryptions with verdict UNKNOWN (appended last: the
                                          * indices above never change) */
#define CIPHER_STAT_REFUSED 11          /* calls a public context refused with CIPHER_E_KEY */
#define CIPHER_STAT_MIN_PRECISION_BITS 12 /* approximate schemes, test-bed mode: the fewest bits of
                                           * precision seen, floor(-log2 |x - m Delta^k|) clamped to
                                           * [1, 60] (60 for an exact hit); 0 before any */
#define CIPHER_STAT_COUNT 13
/* -1 for an unknown `which`. */
CIPHER_API int64_t cipher_stat(const cipher_ctx *ctx, int which);
CIPHER_API void cipher_stats_reset(cipher_ctx *ctx);

/* ---- key material ------------------------------------------------------- */
/* Public values by name in decimal ("N", and "N2" for paillier). */
CIPHER_API CIPHER_CHECK int cipher_public_export(cipher_ctx *ctx, const char *which, char *buf, size_t buflen);
/* Secret values ("p", "kappa", "q", "lambda", "mu"): only for a context
 * created with CIPHER_EXPOSE_KEY, else CIPHER_E_STATE. For tests of the
 * key generator; never call it from an FMU or write its result anywhere. */
CIPHER_API CIPHER_CHECK int cipher_secret_export(cipher_ctx *ctx, const char *which, char *buf, size_t buflen);

/* ---- key files --------------------------------------------------------------
 * A key is serialized as versioned text (docs/split.md, "Key files"): the
 * public part (scheme, lambda, rho, rho', resolution, wire limbs and the
 * scheme's public values), its key id (BLAKE2b-128 of the public part, hex),
 * in a secret file the secret values, and a checksum over all of it. */
#define CIPHER_KEY_PUBLIC 1
#define CIPHER_KEY_SECRET 2
/* 2: secret files end their secret values with secret_id (version 1 files still load) */
#define CIPHER_KEY_VERSION 2
#define CIPHER_KEY_ID_CHARS 32
#define CIPHER_KEY_MAX_BYTES (64 << 20) /* larger key texts and files are refused (a seal-bfv
                                        * public file with relinearization keys at N = 8192:
                                        * 4.4 MB) */
/* The text of the public or secret key into buf (NUL-terminated); a secret
 * one only from a context created with CIPHER_EXPOSE_KEY (else
 * CIPHER_E_STATE), never from a public one (CIPHER_E_KEY). */
CIPHER_API CIPHER_CHECK int cipher_key_export(cipher_ctx *ctx, int kind, char *buf, size_t buflen);
/* Bytes of a buffer that always holds cipher_key_export's text. */
CIPHER_API int cipher_key_text_bytes(const cipher_ctx *ctx);
/* A context from key text (len bytes; `source` names it in messages): a
 * secret text gives a key holder's context, a public one a public context.
 * want: CIPHER_KEY_PUBLIC or CIPHER_KEY_SECRET to require that kind, 0 for
 * either. flags: CIPHER_DIAGNOSE, CIPHER_EXPOSE_KEY; noise from OS entropy.
 * CIPHER_E_KEYFILE with a message naming the source and what is wrong. */
CIPHER_API CIPHER_CHECK int cipher_key_load(cipher_ctx **ctx, const char *text, size_t len, int want,
                                            unsigned flags, const char *source, char *err,
                                            size_t errlen);
/* The same from a file; a secret file must not be readable by group or
 * others (mode 0600 or 0400). */
CIPHER_API CIPHER_CHECK int cipher_key_load_file(cipher_ctx **ctx, const char *path, int want,
                                                 unsigned flags, char *err, size_t errlen);
/* The key id in hex (CIPHER_KEY_ID_CHARS + 1 bytes), the same for a key's
 * secret context, its public context and every context made from its files. */
CIPHER_API CIPHER_CHECK int cipher_key_id(const cipher_ctx *ctx, char *buf, size_t buflen);
/* The secret id in hex (CIPHER_KEY_ID_CHARS + 1 bytes): BLAKE2b-128 of the key
 * id and the secret values, so that two key holders whose public parts agree
 * but whose secrets differ show different ones. CIPHER_E_KEY for a public
 * context. */
CIPHER_API CIPHER_CHECK int cipher_secret_id(const cipher_ctx *ctx, char *buf, size_t buflen);
/* 1 for a public context, 0 for a key holder's, -1 for NULL. */
CIPHER_API int cipher_is_public(const cipher_ctx *ctx);

/* ---- the wire form ----------------------------------------------------------
 * What crosses an FMU boundary: the header, the L used value limbs, then only
 * in test-bed mode (CIPHER_CT_SHADOW) the shadow count and its |count| limbs,
 * then zeros up to the array's length wn. A diagnostic ciphertext whose
 * shadow does not fit is sent saturated (m no longer known). */
/* 4 + V: the shortest wire array that holds every ciphertext without shadow. */
CIPHER_API int cipher_wire_limbs(const cipher_ctx *ctx);
/* ct (n limbs, checked like any input) to wire (wn limbs); they may alias. */
CIPHER_API CIPHER_CHECK int cipher_pack(cipher_ctx *ctx, const int32_t *ct, int n, int32_t *wire, int wn);
/* wire to ct (n >= cipher_ct_limbs): checks the header, lengths, that limbs
 * past the ciphertext are zero, and the value's range. */
CIPHER_API CIPHER_CHECK int cipher_unpack(cipher_ctx *ctx, const int32_t *wire, int wn, int32_t *ct, int n);

/* ---- ciphertexts as bytes (FMI 3.0 Binary variables, files) ----------------
 * The wire form as bytes, for every backend: each wire limb as 4 bytes little
 * endian, cut after the last used limb (header, value, and in test-bed mode
 * the shadow). So the bytes of a ciphertext are as long as it needs, at most
 * cipher_ct_max_bytes(ctx) for any ciphertext of this key: a context made from
 * a public key file knows it too (an FMU's maxSize). */
CIPHER_API size_t cipher_ct_max_bytes(const cipher_ctx *ctx);
/* ct (n limbs, checked like any input) to buf; *len receives the byte count. */
CIPHER_API CIPHER_CHECK int cipher_ct_serialize(cipher_ctx *ctx, const int32_t *ct, int n, uint8_t *buf,
                                                size_t buflen, size_t *len);
/* len bytes (a multiple of 4, at most cipher_ct_max_bytes) to ct (n >= cipher_ct_limbs),
 * checked as cipher_unpack checks a wire array. */
CIPHER_API CIPHER_CHECK int cipher_ct_deserialize(cipher_ctx *ctx, const uint8_t *buf, size_t len,
                                                  int32_t *ct, int n);

#ifdef __cplusplus
}
#endif
#endif
