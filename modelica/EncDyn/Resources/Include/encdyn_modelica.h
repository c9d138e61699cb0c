/*
 * encdyn_modelica.h - glue between EncDyn.Cipher (Modelica) and cipher.h.
 *
 * Included through the Include annotation of every external function of
 * EncDyn.Cipher, so it is compiled by the Modelica tool together with the
 * model code (and with the tool's ModelicaUtilities.h). That keeps cipher_c
 * free of Modelica headers.
 *
 * Why a glue layer at all: Modelica cannot see C return codes, so every
 * cipher_* call is checked here and a failure is reported with
 * ModelicaFormatError (which does not return) naming the function, the
 * parameter and the library's own message.
 *
 * Type mapping (Modelica specification, section 12.9): Integer -> int,
 * Real -> double, Boolean -> int, String -> const char *, ExternalObject ->
 * void *, input Integer[:] -> const int *, output Integer[:] -> int *, and
 * size(c, 1) in an explicit external call -> int. On every platform EncDyn
 * supports int is 32 bits, the width of one ciphertext limb (int32_t).
 *
 * Every function is static inline: the header may be included in more than
 * one translation unit of one model without clashing or warning.
 */
#ifndef ENCDYN_MODELICA_H
#define ENCDYN_MODELICA_H

#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ModelicaUtilities.h"
#include "cipher.h"

#define ENCDYN_MO_PATH_BYTES 4096

/* Limbs are int32_t in cipher.h and int in the Modelica mapping. */
typedef char encdyn_mo_int_is_32_bits[(sizeof(int) == sizeof(int32_t)) ? 1 : -1];

/* The directory of the binary this glue is compiled into (an FMU's
 * binaries/<platform>/<model>.so, or a simulation executable), from
 * /proc/self/maps; "" when unknown. Lets an FMU prefer the cipher backend
 * shipped beside it over whatever libcipher.so was loaded first. */
static inline void encdyn_mo_own_dir(char *dir, size_t len)
{
    dir[0] = '\0';
#if defined(__linux__)
    const uintptr_t self = (uintptr_t)&encdyn_mo_own_dir;
    char line[ENCDYN_MO_PATH_BYTES + 128];
    FILE *maps = fopen("/proc/self/maps", "r");
    if (maps == NULL) {
        return;
    }
    while (fgets(line, sizeof line, maps) != NULL) {
        unsigned long lo = 0, hi = 0;
        const char *path = strchr(line, '/');
        if (sscanf(line, "%lx-%lx", &lo, &hi) != 2 || path == NULL || self < lo || self >= hi) {
            continue;
        }
        const char *slash = strrchr(path, '/');
        size_t n = (size_t)(slash - path);
        if (n < len) {
            memcpy(dir, path, n);
            dir[n] = '\0';
        }
        break;
    }
    fclose(maps);
#else
    (void)len;
#endif
}

/* A bare backend name ("dyer") becomes <own dir>/libcipher_<name>.so when
 * that file exists; anything else goes to cipher_create unchanged. */
static inline const char *encdyn_mo_backend(const char *name, char *buf, size_t len)
{
    char dir[ENCDYN_MO_PATH_BYTES];
    if (strchr(name, '/') != NULL) {
        return name;
    }
    encdyn_mo_own_dir(dir, sizeof dir);
    if (dir[0] == '\0') {
        return name;
    }
    int n = snprintf(buf, len, "%s/libcipher_%s.so", dir, name);
    if (n < 0 || (size_t)n >= len) {
        return name;
    }
    FILE *probe = fopen(buf, "rb");
    if (probe == NULL) {
        return name;
    }
    fclose(probe);
    return buf;
}

/* A key whose ciphertexts need more than `capacity` limbs (EncDyn.Cipher.nLimbs)
 * is refused by name: `what` is the Modelica class, `key` says where the key
 * came from. Returns ctx, or NULL after the error. */
static inline void *encdyn_mo_fits(cipher_ctx *ctx, const char *what, const char *key, int capacity)
{
    int needed = cipher_ct_limbs(ctx);
    if (needed > capacity) {
        cipher_free(ctx);
        ModelicaFormatError("%s: %s needs %d limbs per ciphertext, EncDyn.Cipher.nLimbs is %d: lower "
                            "lambda or raise rhoPrime",
                            what, key, needed, capacity);
        return NULL;
    }
    return ctx;
}

/* A context from a key file (cipher_key_load_file): want is CIPHER_KEY_SECRET
 * for a key holder, CIPHER_KEY_PUBLIC for an evaluator. The library's message
 * names the file and what is wrong with it (missing, readable by others, the
 * wrong kind, truncated, tampered). */
static inline void *encdyn_mo_load(const char *what, const char *path, int want, unsigned flags,
                                   int capacity)
{
    char err[CIPHER_ERROR_BYTES];
    const size_t errlen = sizeof err;
    char key[ENCDYN_MO_PATH_BYTES + 16];
    cipher_ctx *ctx = NULL;
    err[0] = '\0';
    int rc = cipher_key_load_file(&ctx, path, want, flags, err, errlen);
    if (rc != CIPHER_OK) {
        ModelicaFormatError("%s: %s (%s)", what, err, cipher_strerror(rc));
        return NULL;
    }
    snprintf(key, sizeof key, "key file \"%s\"", path);
    return encdyn_mo_fits(ctx, what, key, capacity);
}

/* Constructor of EncDyn.Cipher.Context. With a keyFile the key (and lambda,
 * rho, rhoPrime) come from that secret key file, whose scheme and resolution
 * must equal cipherName and resolution, and the noise from OS entropy;
 * without, the key is generated from the parameters (seeded when seed >= 0).
 * capacity is EncDyn.Cipher.nLimbs. */
static inline void *encdyn_mo_create(const char *cipherName, int lambda, int rho, int rhoPrime,
                                     double resolution, int seed, int diagnose, const char *keyFile,
                                     int capacity)
{
    char err[CIPHER_ERROR_BYTES];
    const size_t errlen = sizeof err;
    char path[ENCDYN_MO_PATH_BYTES];
    char key[128];
    cipher_params params;
    cipher_ctx *ctx = NULL;

    if (keyFile[0] != '\0') {
        ctx = encdyn_mo_load("EncDyn.Cipher.Context", keyFile, CIPHER_KEY_SECRET,
                             diagnose ? CIPHER_DIAGNOSE : 0u, capacity);
        if (ctx == NULL) {
            return NULL; /* reported; ModelicaFormatError does not return */
        }
        /* As the native key holders: the model's cipher and resolution must say what the file holds. */
        const char *scheme = cipher_scheme_name(ctx);
        double delta = cipher_resolution(ctx);
        if (strcmp(scheme, cipherName) != 0 || delta != resolution) {
            snprintf(key, sizeof key, "%s", scheme);
            cipher_free(ctx);
            ModelicaFormatError("EncDyn.Cipher.Context: keyFile %s holds a %s key at resolution %.17g, but "
                                "cipher = \"%s\" and resolution = %.17g: set them as in the key file",
                                keyFile, key, delta, cipherName, resolution);
            return NULL;
        }
        return ctx;
    }
    if (seed < -1) {
        ModelicaFormatError("EncDyn.Cipher.Context: parameter seed = %d, expected -1 (OS entropy) or >= 0",
                            seed);
        return NULL;
    }
    memset(&params, 0, sizeof params);
    params.lambda = lambda;
    params.rho = rho;
    params.rho_prime = rhoPrime;
    params.resolution = resolution;
    params.has_seed = seed >= 0;
    params.seed = seed >= 0 ? (uint64_t)seed : 0u;
    params.flags = diagnose ? CIPHER_DIAGNOSE : 0u;
    err[0] = '\0';
    const char *backend = encdyn_mo_backend(cipherName, path, sizeof path);
    int rc = cipher_create(&ctx, backend, &params, err, errlen);
    if (rc != CIPHER_OK) {
        ModelicaFormatError("EncDyn.Cipher.Context: cipher \"%s\" (lambda=%d, rho=%d, rhoPrime=%d, "
                            "resolution=%g): %s (%s)",
                            cipherName, lambda, rho, rhoPrime, resolution, err, cipher_strerror(rc));
        return NULL;
    }
    snprintf(key, sizeof key, "cipher \"%.40s\" with lambda=%d, rhoPrime=%d", cipherName, lambda, rhoPrime);
    return encdyn_mo_fits(ctx, "EncDyn.Cipher.Context", key, capacity);
}

/* Constructor of EncDyn.Cipher.PublicContext: only the public key file, so
 * the context can add and multiply but never decrypt. Shadows of diagnostic
 * ciphertexts are carried through (CIPHER_DIAGNOSE), so the key holder's
 * diagnosis works across the split; ciphertexts without one stay without. */
static inline void *encdyn_mo_public(const char *publicFile, int capacity)
{
    if (publicFile[0] == '\0') {
        ModelicaFormatError("EncDyn.Cipher.Evaluator.PublicContext: publicFile is empty: the evaluator needs "
                            "the public key file (KEY.pub of encdyn cipher keygen)");
        return NULL;
    }
    return encdyn_mo_load("EncDyn.Cipher.Evaluator.PublicContext", publicFile, CIPHER_KEY_PUBLIC,
                          CIPHER_DIAGNOSE, capacity);
}

/* Destructor of EncDyn.Cipher.Context. */
static inline void encdyn_mo_free(void *ctx)
{
    cipher_free((cipher_ctx *)ctx);
}

/* Reports a failed cipher_* call; does not return. */
static inline void encdyn_mo_fail(void *ctx, const char *function, int rc)
{
    ModelicaFormatError("EncDyn.Cipher.%s: %s (%s)", function, cipher_last_error((cipher_ctx *)ctx),
                        cipher_strerror(rc));
}

static inline void encdyn_mo_encrypt(void *ctx, double x, int scale, int *ct, int n)
{
    int rc = cipher_encrypt((cipher_ctx *)ctx, x, scale, (int32_t *)ct, n);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "encrypt", rc);
    }
}

static inline double encdyn_mo_decrypt(void *ctx, const int *ct, int n, int *verdict)
{
    double x = 0.0;
    int rc = cipher_decrypt((cipher_ctx *)ctx, (const int32_t *)ct, n, &x, verdict);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "decrypt", rc);
    }
    return x;
}

static inline void encdyn_mo_add(void *ctx, const int *a, const int *b, int *out, int n)
{
    int rc = cipher_add((cipher_ctx *)ctx, (const int32_t *)a, (const int32_t *)b, (int32_t *)out, n);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "add", rc);
    }
}

static inline void encdyn_mo_sub(void *ctx, const int *a, const int *b, int *out, int n)
{
    int rc = cipher_sub((cipher_ctx *)ctx, (const int32_t *)a, (const int32_t *)b, (int32_t *)out, n);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "sub", rc);
    }
}

static inline void encdyn_mo_mul(void *ctx, const int *a, const int *b, int *out, int n)
{
    int rc = cipher_mul((cipher_ctx *)ctx, (const int32_t *)a, (const int32_t *)b, (int32_t *)out, n);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "mul", rc);
    }
}

static inline void encdyn_mo_mul_int(void *ctx, const int *a, int v, int *out, int n)
{
    int rc = cipher_mul_int((cipher_ctx *)ctx, (const int32_t *)a, (int64_t)v, (int32_t *)out, n);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "mulInt", rc);
    }
}

/* A ciphertext to its wire form: the n-limb array of EncDyn.Cipher to the
 * wn-limb Integer array that crosses an FMU boundary (name[1]..name[wn]). */
static inline void encdyn_mo_pack(void *ctx, const int *ct, int n, int *wire, int wn)
{
    int rc = cipher_pack((cipher_ctx *)ctx, (const int32_t *)ct, n, (int32_t *)wire, wn);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "pack", rc);
    }
}

/* A wire array received from another FMU back to a ciphertext; the library
 * checks its header (scheme, key fingerprint), lengths and range. */
static inline void encdyn_mo_unpack(void *ctx, const int *wire, int wn, int *ct, int n)
{
    int rc = cipher_unpack((cipher_ctx *)ctx, (const int32_t *)wire, wn, (int32_t *)ct, n);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "unpack", rc);
    }
}

/* Calls a public context refused (CIPHER_STAT_REFUSED), clamped to int: the
 * refusedCalls output of the split evaluators. */
static inline int encdyn_mo_refused(void *ctx)
{
    const int which = CIPHER_STAT_REFUSED;
    int64_t v = cipher_stat((const cipher_ctx *)ctx, which);
    return v > INT_MAX ? INT_MAX : (int)v;
}

/* The first 32 bits (8 hex digits) of a key or secret id as a signed Integer. */
static inline int encdyn_mo_first_32_bits(const char *hex)
{
    char first[9];
    memcpy(first, hex, 8);
    first[8] = '\0';
    return (int)(int32_t)(uint32_t)strtoul(first, NULL, 16);
}

/* The first 32 bits of the key id as a signed Integer: the keyId output by
 * which the FMUs of one split system show that they hold the same key. */
static inline int encdyn_mo_key_id(void *ctx)
{
    char buf[CIPHER_KEY_ID_CHARS + 1];
    const size_t buflen = sizeof buf;
    int rc = cipher_key_id((const cipher_ctx *)ctx, buf, buflen);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "keyId", rc);
        return 0;
    }
    return encdyn_mo_first_32_bits(buf);
}

/* The first 32 bits of the secret id: the secretId output by which the key
 * holders of one system show that their secrets agree, not only their keyId. */
static inline int encdyn_mo_secret_id(void *ctx)
{
    char buf[CIPHER_KEY_ID_CHARS + 1];
    const size_t buflen = sizeof buf;
    int rc = cipher_secret_id((const cipher_ctx *)ctx, buf, buflen);
    if (rc != CIPHER_OK) {
        encdyn_mo_fail(ctx, "secretId", rc);
        return 0;
    }
    return encdyn_mo_first_32_bits(buf);
}

/* Statistics are int64_t in C and Integer (int) in Modelica: clamped. */
static inline int encdyn_mo_stat(void *ctx, int which)
{
    if (which < 0 || which >= CIPHER_STAT_COUNT) {
        ModelicaFormatError("EncDyn.Cipher.stat: which = %d, expected 0 .. %d", which, CIPHER_STAT_COUNT - 1);
        return 0;
    }
    int64_t v = cipher_stat((const cipher_ctx *)ctx, which);
    return v > INT_MAX ? INT_MAX : v < INT_MIN ? INT_MIN : (int)v;
}

#endif
