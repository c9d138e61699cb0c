/* encrypted.c - cipher context life cycle and helpers for the encrypted models. */
#define _GNU_SOURCE
#include "encrypted.h"

#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* A bare backend name resolves to libcipher_<name>.so in this FMU's own
 * binaries directory when that file exists (found with dladdr on one of our
 * own symbols); anything else goes to cipher_create unchanged. */
static void resolve_backend(const char *cipher, char *out, size_t outlen) {
    snprintf(out, outlen, "%s", cipher);
    if (strchr(cipher, '/') != NULL) return;
    Dl_info info;
    if (dladdr((void *)&resolve_backend, &info) == 0 || info.dli_fname == NULL) return;
    const char *slash = strrchr(info.dli_fname, '/');
    if (slash == NULL) return;
    char path[4096];
    int n = snprintf(path, sizeof path, "%.*s/libcipher_%s.so", (int)(slash - info.dli_fname), info.dli_fname,
                     cipher);
    if (n > 0 && (size_t)n < sizeof path && access(path, R_OK) == 0) snprintf(out, outlen, "%s", path);
}

static int same_key(const EncCipher *e, const EncParams *p, const char *backend) {
    /* a context from a key file has no backend string and is never reused for a seed */
    return e->ctx != NULL && e->backend != NULL && p->seed >= 0 && strcmp(e->backend, backend) == 0 && e->key.lambda == p->lambda &&
           e->key.rho == p->rho && e->key.rho_prime == p->rho_prime && e->key.seed == p->seed &&
           e->key.diagnose == p->diagnose;
}

static char *copy(FmuInstance *fmu, const char *s) {
    size_t n = strlen(s) + 1;
    char *d = fmu_calloc(fmu, n, 1);
    if (d != NULL) memcpy(d, s, n);
    return d;
}

static void drop_context(FmuInstance *fmu, EncCipher *e) {
    cipher_free(e->ctx);
    e->ctx = NULL;
    fmu_free(fmu, e->backend);
    e->backend = NULL;
}

static fmi2Status start_error(FmuInstance *fmu, const EncParams *p, const char *msg) {
    fmu_log(fmu, fmi2Error,
            "fmi2ExitInitializationMode: cipher parameters (cipher = '%s', lambda = %d, rho = %d, rhoPrime = %d, "
            "resolution = %g, seed = %d): %s",
            p->cipher, p->lambda, p->rho, p->rho_prime, p->resolution, p->seed, msg);
    return fmi2Error;
}

fmi2Status enc_start(FmuInstance *fmu, EncCipher *e, const EncParams *p, int n_buffers) {
    char backend[4096];
    resolve_backend(p->cipher, backend, sizeof backend);
    if (same_key(e, p, backend)) {
        int rc = cipher_restart(e->ctx, p->resolution);
        if (rc != CIPHER_OK) return start_error(fmu, p, cipher_last_error(e->ctx));
    } else {
        drop_context(fmu, e);
        cipher_params cp = {.lambda = p->lambda,
                            .rho = p->rho,
                            .rho_prime = p->rho_prime,
                            .resolution = p->resolution,
                            .has_seed = p->seed >= 0,
                            .seed = p->seed >= 0 ? (uint64_t)p->seed : 0,
                            .flags = p->diagnose ? CIPHER_DIAGNOSE : 0u};
        char err[CIPHER_ERROR_BYTES];
        err[0] = '\0';
        if (cipher_create(&e->ctx, backend, &cp, err, sizeof err) != CIPHER_OK) {
            e->ctx = NULL;
            return start_error(fmu, p, err);
        }
        e->backend = copy(fmu, backend);
        if (e->backend == NULL) {
            drop_context(fmu, e);
            return start_error(fmu, p, "out of memory");
        }
        e->key = *p;
        e->key.cipher = NULL;
    }
    if (!(cipher_capabilities(e->ctx) & CIPHER_CAP_MUL)) {
        char msg[256];
        snprintf(msg, sizeof msg, "parameter cipher: the scheme '%s' cannot multiply ciphertexts, which %s needs",
                 cipher_scheme_name(e->ctx), fmu->model->name);
        drop_context(fmu, e);
        return start_error(fmu, p, msg);
    }
    if (enc_pool(fmu, e, n_buffers) != fmi2OK) {
        drop_context(fmu, e);
        return start_error(fmu, p, "out of memory for ciphertexts");
    }
    return fmi2OK;
}

fmi2Status enc_pool(FmuInstance *fmu, EncCipher *e, int n_buffers) {
    int limbs = cipher_ct_limbs(e->ctx);
    if (e->pool == NULL || limbs != e->limbs || n_buffers != e->n_buffers) {
        fmu_free(fmu, e->pool);
        e->pool = fmu_calloc(fmu, (size_t)limbs * (size_t)n_buffers, sizeof(int32_t));
        if (e->pool == NULL) return fmi2Error;
        e->limbs = limbs;
        e->n_buffers = n_buffers;
    }
    return fmi2OK;
}

void enc_drop(FmuInstance *fmu, EncCipher *e) { drop_context(fmu, e); }

int32_t *enc_buf(EncCipher *e, int i) { return e->pool + (size_t)i * (size_t)e->limbs; }

fmi2Status enc_fail(FmuInstance *fmu, const EncCipher *e, const char *what, int rc) {
    fmu_log(fmu, fmi2Error, "%s failed (%s): %s", what, cipher_strerror(rc), cipher_last_error(e->ctx));
    return fmi2Error;
}

fmi2Status enc_encrypt_values(FmuInstance *fmu, EncCipher *e, const EncValue *values, size_t n) {
    for (size_t i = 0; i < n; i++)
        ENC_TRY(fmu, e, cipher_encrypt(e->ctx, values[i].value, 1, enc_buf(e, values[i].buf), e->limbs),
                values[i].what);
    return fmi2OK;
}

int enc_int32_of_decimal(const char *m, int decode, int32_t *out) {
    int negative = *m == '-';
    if (*m == '-' || *m == '+') m++;
    uint32_t low = 0;       /* |m| mod 2^32 (unsigned arithmetic wraps) */
    uint64_t magnitude = 0; /* |m| while it is at most 2^31 */
    int large = 0;
    for (; *m >= '0' && *m <= '9'; m++) {
        unsigned digit = (unsigned)(*m - '0');
        low = low * 10u + digit;
        if (!large) {
            magnitude = magnitude * 10u + digit;
            large = magnitude > (uint64_t)INT32_MAX + 1u;
        }
    }
    if (!large && (negative ? magnitude <= (uint64_t)INT32_MAX + 1u : magnitude <= (uint64_t)INT32_MAX)) {
        *out = negative ? (int32_t)(-(int64_t)magnitude) : (int32_t)magnitude;
        return 1;
    }
    if (decode == ENC_DECODE_INT32_SATURATE) {
        *out = negative ? INT32_MIN : INT32_MAX;
        return 0;
    }
    uint32_t w = negative ? 0u - low : low;
    *out = w <= (uint32_t)INT32_MAX ? (int32_t)w : (int32_t)(w - 2147483648u) - INT32_MAX - 1;
    return 0;
}

fmi2Status enc_check_seed_key(FmuInstance *fmu, const EncParams *p) {
    if (p->rho_prime - p->rho >= ENC_SEED_PRIME_FLOOR && p->lambda >= ENC_SEED_PRIME_FLOOR) return fmi2OK;
    fmu_log(fmu, fmi2Error,
            "seedProfile: nu = rhoPrime - rho = %d and lambda = %d must both be >= %d (the seed code's primes "
            "kappa and p come from a table that starts at %d bits)",
            p->rho_prime - p->rho, p->lambda, ENC_SEED_PRIME_FLOOR, ENC_SEED_PRIME_FLOOR);
    return fmi2Error;
}

fmi2Status enc_check_decode(FmuInstance *fmu, int decode) {
    if (decode >= ENC_DECODE_EXACT && decode <= ENC_DECODE_INT32_WRAP) return fmi2OK;
    fmu_log(fmu, fmi2Error,
            "parameter decode32 = %d: expected 0 (exact), 1 (int32, saturating as the seed code) or 2 (int32, "
            "wrapping)", decode);
    return fmi2Error;
}

fmi2Status enc_decrypt(FmuInstance *fmu, EncCipher *e, int buf, int decode, double *x, const char *what) {
    if (decode == ENC_DECODE_EXACT) {
        ENC_TRY(fmu, e, cipher_decrypt(e->ctx, enc_buf(e, buf), e->limbs, x, NULL), what);
        return fmi2OK;
    }
    size_t bytes = (size_t)cipher_decimal_bytes(e->ctx);
    char *digits = fmu_calloc(fmu, bytes, 1);
    if (digits == NULL) {
        fmu_log(fmu, fmi2Error, "%s: out of memory for the decimal integer", what);
        return fmi2Error;
    }
    int scale = 0;
    int rc = cipher_decrypt_integer(e->ctx, enc_buf(e, buf), e->limbs, digits, bytes, &scale, NULL);
    int32_t m = 0;
    if (rc == CIPHER_OK) enc_int32_of_decimal(digits, decode, &m);
    fmu_free(fmu, digits);
    if (rc != CIPHER_OK) return enc_fail(fmu, e, what, rc);
    /* m d with d = resolution^scale: what cipher_decrypt gives for an m of at most 53 bits */
    *x = (double)m * pow(cipher_resolution(e->ctx), scale);
    return fmi2OK;
}

static int clamp_int(int64_t v) { return v > INT32_MAX ? INT32_MAX : (int)v; }

void enc_diagnostics(const EncCipher *e, int *plaintext, int *noise, int *events, int *max_plain_bits,
                     int *max_noise_bits, int *unclassified) {
    int64_t pl = cipher_stat(e->ctx, CIPHER_STAT_PLAINTEXT_OVERFLOWS);
    int64_t no = cipher_stat(e->ctx, CIPHER_STAT_NOISE_OVERFLOWS);
    *plaintext = clamp_int(pl);
    *noise = clamp_int(no);
    *events = clamp_int(pl + no);
    *max_plain_bits = clamp_int(cipher_stat(e->ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS));
    *max_noise_bits = clamp_int(cipher_stat(e->ctx, CIPHER_STAT_MAX_NOISE_BITS));
    *unclassified = clamp_int(cipher_stat(e->ctx, CIPHER_STAT_UNCLASSIFIED));
}

void enc_release(FmuInstance *fmu, EncCipher *e) {
    drop_context(fmu, e);
    fmu_free(fmu, e->pool);
    e->pool = NULL;
}

void enc_release_private(FmuInstance *fmu) { enc_release(fmu, fmu->priv); }
