/* cipher.c - the dispatcher behind cipher.h: loads a backend, checks and
 * converts every ciphertext, tracks scales, shadows, verdicts and statistics.
 * The backend only sees mpz values that passed these checks. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <sodium.h>

#include "internal.h"

/* ---- small helpers -------------------------------------------------------- */

int fail(cipher_ctx *ctx, int code, const char *fmt, ...)
{
    int off = snprintf(ctx->err, sizeof ctx->err, "%s: ", ctx->be->name);
    if (off < 0 || (size_t)off >= sizeof ctx->err)
        off = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(ctx->err + off, sizeof ctx->err - (size_t)off, fmt, ap);
    va_end(ap);
    return code;
}

int backend_fail(cipher_ctx *ctx, int rc, const char *op)
{
    const char *why = ctx->be->message ? ctx->be->message(ctx->state) : NULL;
    return fail(ctx, rc, "%s: %s", op, why && *why ? why : cipher_strerror(rc));
}

void write_err(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || errlen == 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

int bits_of(mpz_srcptr z)
{
    return mpz_sgn(z) == 0 ? 0 : (int)mpz_sizeinbase(z, 2);
}

void note_max(cipher_ctx *ctx, int which, int64_t v)
{
    if (v > ctx->stats[which])
        ctx->stats[which] = v;
}

/* ---- encoding ------------------------------------------------------------- */

/* Delta^k exactly: out = M^k and the return value E k, where Delta = M 2^E
 * with M odd (every finite double is such a product). For the scales where
 * pow(Delta, k) leaves the normal double range. */
static long exact_power(const cipher_ctx *ctx, int scale, mpz_ptr out)
{
    int ed = 0;
    double fd = frexp(ctx->params.resolution, &ed);
    mpz_set_d(out, ldexp(fd, DBL_MANT_DIG)); /* an integer: fd has DBL_MANT_DIG bits */
    long E = (long)ed - DBL_MANT_DIG;
    mp_bitcnt_t tz = mpz_scan1(out, 0);
    mpz_fdiv_q_2exp(out, out, tz);
    E += (long)tz;
    mpz_pow_ui(out, out, (unsigned long)scale);
    return E * scale;
}

/* m = round(x / Delta^k) exactly, ties away from zero, for the scales where
 * pow(Delta, k) is not a normal double. x = Mx 2^Ex, Delta^k = P 2^F, so
 * x / Delta^k = (Mx 2^s) / P with s = Ex - F, shifted into whichever side
 * keeps both integers. |m| may reach the larger of the fast path's bound
 * (2^DBL_MAX_EXP) and the context's modulus or capacity; far past that it is
 * refused before the big shift, just past it once m is known exactly. */
static int encode_exact(cipher_ctx *ctx, double x, int scale, mpz_ptr m)
{
    mpz_t num, den, rem;
    mpz_inits(num, den, rem, NULL);
    int ex = 0;
    double fx = frexp(fabs(x), &ex);
    mpz_set_d(num, ldexp(fx, DBL_MANT_DIG));
    long s = (long)ex - DBL_MANT_DIG - exact_power(ctx, scale, den);
    /* log2 |x / Delta^k| lies in (diff - 1, diff + 1) */
    long diff = (long)mpz_sizeinbase(num, 2) + s - (long)mpz_sizeinbase(den, 2);
    int rc = CIPHER_OK;
    if (x == 0.0 || diff < -1) {
        mpz_set_ui(m, 0); /* |x / Delta^k| < 1/2 */
    } else if (diff > (ctx->mod_bits > DBL_MAX_EXP ? ctx->mod_bits : DBL_MAX_EXP)) {
        rc = fail(ctx, CIPHER_E_RANGE,
                  "x / resolution^k is about 2^%ld, too large to encode with this key (x = %g, "
                  "resolution = %g, k = %d)", diff, x, ctx->params.resolution, scale);
    } else {
        if (s >= 0)
            mpz_mul_2exp(num, num, (mp_bitcnt_t)s);
        else
            mpz_mul_2exp(den, den, (mp_bitcnt_t)-s);
        mpz_tdiv_qr(m, rem, num, den);
        mpz_mul_2exp(rem, rem, 1);
        if (mpz_cmp(rem, den) >= 0)
            mpz_add_ui(m, m, 1);
        if (x < 0)
            mpz_neg(m, m);
        /* the estimate above is within one bit: decide on the exact m */
        if (bits_of(m) > DBL_MAX_EXP &&
            (ctx->modulus ? mpz_cmpabs(m, ctx->modulus) >= 0 : bits_of(m) > ctx->mod_bits))
            rc = fail(ctx, CIPHER_E_RANGE,
                      "x / resolution^k has %d bits, too large to encode with this key (x = %g, "
                      "resolution = %g, k = %d)", bits_of(m), x, ctx->params.resolution, scale);
    }
    mpz_clears(num, den, rem, NULL);
    return rc;
}

static int encode(cipher_ctx *ctx, double x, int scale, mpz_ptr m)
{
    if (scale < 0 || scale > CIPHER_MAX_SCALE)
        return fail(ctx, CIPHER_E_PARAM, "scale = %d outside [0, %d]", scale, CIPHER_MAX_SCALE);
    if (!isfinite(x))
        return fail(ctx, CIPHER_E_RANGE, "x = %g is not a finite number", x);
    /* fast path, the one every FMU's quantisation relies on bit for bit */
    double d = pow(ctx->params.resolution, scale);
    double y = x / d;
    if (isnormal(d) && isfinite(y)) {
        mpz_set_d(m, round(y));
        return CIPHER_OK;
    }
    return encode_exact(ctx, x, scale, m);
}

/* *x = m Delta^k. Fast path while pow(Delta, k) is a normal double and the
 * product stays normal; otherwise m Delta^k is formed exactly (m M^k 2^(E k))
 * and converted once, so the value is right to double precision (truncated
 * beyond 53 bits, like mpz_get_d), or CIPHER_E_RANGE if it has no double. */
static int decode(cipher_ctx *ctx, mpz_srcptr m, int scale, double *x)
{
    long e = 0;
    double d = mpz_get_d_2exp(&e, m);
    double p = pow(ctx->params.resolution, scale);
    if (mpz_sgn(m) == 0) {
        *x = 0.0;
        return CIPHER_OK;
    }
    if (isnormal(p) && isnormal(d * p) && e < DBL_MAX_EXP - DBL_MIN_EXP) {
        double r = ldexp(d * p, (int)e);
        if (isnormal(r)) {
            *x = r;
            return CIPHER_OK;
        }
    }
    mpz_t prod;
    mpz_init(prod);
    long t = exact_power(ctx, scale, prod);
    mpz_mul(prod, prod, m);
    d = mpz_get_d_2exp(&e, prod); /* prod = d 2^e, 0.5 <= |d| < 1 */
    mpz_clear(prod);
    t += e;
    if (t > DBL_MAX_EXP)
        return fail(ctx, CIPHER_E_RANGE,
                    "m * resolution^k is about 2^%ld, beyond the largest double (k = %d, "
                    "resolution = %g)", t, scale, ctx->params.resolution);
    double r = t < DBL_MIN_EXP - DBL_MANT_DIG - 1 ? 0.0 : ldexp(d, (int)t);
    if (r == 0.0 || !isfinite(r))
        return fail(ctx, CIPHER_E_RANGE,
                    "m * resolution^k is about 2^%ld, %s the double range (k = %d, "
                    "resolution = %g)", t, r == 0.0 ? "below" : "beyond", scale,
                    ctx->params.resolution);
    *x = r;
    return CIPHER_OK;
}

/* ---- context -------------------------------------------------------------- */

static void operand_init(operand *op)
{
    mpz_init(op->v);
    mpz_init(op->m);
}

static void operand_clear(operand *op)
{
    mpz_clear(op->v);
    mpz_clear(op->m);
}

static uint32_t fingerprint_of(const cipher_backend *be, mpz_srcptr modulus)
{
    crypto_generichash_state st;
    unsigned char h[16];
    unsigned char tag[2] = {(unsigned char)(be->scheme_tag >> 8), (unsigned char)be->scheme_tag};
    static const char label[] = "encdyn/cipher/v1/fingerprint";
    crypto_generichash_init(&st, NULL, 0, sizeof h);
    crypto_generichash_update(&st, (const unsigned char *)label, sizeof label - 1);
    crypto_generichash_update(&st, tag, sizeof tag);
    if (modulus) {
        size_t count = 0;
        unsigned char *bytes = mpz_export(NULL, &count, 1, 1, 0, 0, modulus);
        crypto_generichash_update(&st, bytes, count);
        void (*freefunc)(void *, size_t);
        mp_get_memory_functions(NULL, NULL, &freefunc);
        freefunc(bytes, count);
    }
    crypto_generichash_final(&st, h, sizeof h);
    return (uint32_t)h[0] | ((uint32_t)h[1] << 8) | ((uint32_t)h[2] << 16);
}

/* The first 24 bits of a hex string of at least 6 digits. */
static uint32_t hex24(const char *hex)
{
    char six[7];
    memcpy(six, hex, 6);
    six[6] = '\0';
    return (uint32_t)strtoul(six, NULL, 16);
}

/* The key id: BLAKE2b-128 of the public text, in hex. */
static int make_key_id(cipher_ctx *ctx)
{
    char *text = NULL;
    size_t len = 0;
    int rc = public_text(ctx, &text, &len);
    if (rc != CIPHER_OK)
        return rc;
    labelled_hash("encdyn/cipher/v1/key-id\n", text, len, ctx->key_id);
    free(text);
    return CIPHER_OK;
}

int check_resolution(double r, char *err, size_t errlen)
{
    if (!(isfinite(r) && r > 0.0)) {
        write_err(err, errlen, "resolution = %g: must be a finite number > 0", r);
        return CIPHER_E_PARAM;
    }
    return CIPHER_OK;
}

void ctx_abort(cipher_ctx *ctx)
{
    if (ctx->state)
        ctx->be->destroy(ctx->state);
    rng_wipe(&ctx->key_rng);
    rng_wipe(&ctx->noise_rng);
    if (ctx->dl)
        dlclose(ctx->dl);
    free(ctx);
}

int ctx_finish(cipher_ctx *ctx, char *err, size_t errlen)
{
    ctx->diag = (ctx->params.flags & CIPHER_DIAGNOSE) != 0;
    ctx->blob = ctx->be->blob_limbs != NULL;
    ctx->modulus = ctx->blob ? NULL : ctx->be->modulus(ctx->state);
    ctx->ptmod = ctx->be->plaintext_modulus(ctx->state);
    if (ctx->blob) {
        /* blob values: V from the backend; m is bounded by the shadow's capacity */
        ctx->V = ctx->be->blob_limbs(ctx->state);
        ctx->S = CIPHER_BLOB_SHADOW_LIMBS;
        ctx->mod_bits = 32 * ctx->S;
        if (ctx->V < 1 || ctx->V > (INT_MAX - 64) / 2 || !ctx->ptmod) {
            write_err(err, errlen, "%s: backend gives %d blob limbs%s", ctx->be->name, ctx->V,
                      ctx->ptmod ? "" : " and no plaintext modulus");
            return CIPHER_E_BACKEND;
        }
    } else {
        ctx->mod_bits = ctx->modulus ? bits_of(ctx->modulus) : ctx->be->signed_capacity_bits;
        if ((ctx->modulus == NULL) == (ctx->be->signed_capacity_bits == 0) || ctx->mod_bits < 2) {
            write_err(err, errlen, "%s: backend gives %s modulus and signed capacity %d bits",
                      ctx->be->name, ctx->modulus ? "a" : "no", ctx->be->signed_capacity_bits);
            return CIPHER_E_BACKEND;
        }
        ctx->V = (ctx->mod_bits + 31) / 32;
        ctx->S = ctx->V;
    }
    ctx->nlimbs = CIPHER_HEADER_LIMBS + 1 + ctx->V + ctx->S;
    ctx->dec_bytes = ctx->mod_bits / 3 + 3;
    ctx->caps = ctx->be->capabilities | CIPHER_CAP_DIAGNOSE;
    ctx->wire_tmp = calloc((size_t)ctx->nlimbs, sizeof(int32_t));
    ctx->blob_tmp = ctx->blob ? calloc((size_t)ctx->V, sizeof(int32_t)) : NULL;
    if (!ctx->wire_tmp || (ctx->blob && !ctx->blob_tmp) || make_key_id(ctx) != CIPHER_OK ||
        make_secret_id(ctx) != CIPHER_OK) {
        free(ctx->wire_tmp);
        free(ctx->blob_tmp);
        ctx->wire_tmp = ctx->blob_tmp = NULL;
        write_err(err, errlen, "out of memory");
        return CIPHER_E_NOMEM;
    }
    /* a blob key's fingerprint: from its key id, which covers its public values */
    ctx->fingerprint = ctx->blob ? hex24(ctx->key_id) : fingerprint_of(ctx->be, ctx->modulus);
    operand_init(&ctx->a);
    operand_init(&ctx->b);
    operand_init(&ctx->r);
    return CIPHER_OK;
}

int cipher_create(cipher_ctx **out, const char *backend, const cipher_params *params, char *err,
                  size_t errlen)
{
    if (!out) {
        write_err(err, errlen, "ctx: NULL output pointer");
        return CIPHER_E_PARAM;
    }
    const void *caller = __builtin_return_address(0); /* see open_backend */
    *out = NULL;
    if (!backend || !params) {
        write_err(err, errlen, "%s: NULL argument", !backend ? "backend" : "params");
        return CIPHER_E_PARAM;
    }
    int rc = check_resolution(params->resolution, err, errlen);
    if (rc != CIPHER_OK)
        return rc;
    if (params->flags & ~(unsigned)(CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY | CIPHER_INSECURE)) {
        write_err(err, errlen, "flags = 0x%x: only CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY | "
                  "CIPHER_INSECURE are known",
                  params->flags);
        return CIPHER_E_PARAM;
    }
    if (sodium_init() < 0) {
        write_err(err, errlen, "libsodium failed to initialise");
        return CIPHER_E_RANDOM;
    }
    cipher_ctx *ctx = calloc(1, sizeof *ctx);
    if (!ctx) {
        write_err(err, errlen, "out of memory");
        return CIPHER_E_NOMEM;
    }
    rc = open_backend(backend, caller, &ctx->dl, &ctx->be, err, errlen);
    if (rc != CIPHER_OK) {
        free(ctx);
        return rc;
    }
    ctx->params = *params;
    rc = rng_init(&ctx->key_rng, "encdyn/cipher/v1/keygen", params->has_seed, params->seed);
    if (rc == CIPHER_OK)
        rc = rng_init(&ctx->noise_rng, "encdyn/cipher/v1/noise", params->has_seed, params->seed);
    if (rc != CIPHER_OK) {
        write_err(err, errlen, "random source failed");
        ctx_abort(ctx);
        return rc;
    }
    char msg[CIPHER_ERROR_BYTES] = "";
    rc = ctx->be->create(&ctx->state, params, &cipher_services_table, &ctx->key_rng, msg,
                         sizeof msg);
    rng_wipe(&ctx->key_rng); /* the key is made; its stream is no longer needed */
    if (rc != CIPHER_OK) {
        write_err(err, errlen, "%s: %s", ctx->be->name, msg[0] ? msg : cipher_strerror(rc));
        ctx->state = NULL;
        ctx_abort(ctx);
        return rc;
    }
    rc = ctx_finish(ctx, err, errlen);
    if (rc != CIPHER_OK) {
        ctx_abort(ctx);
        return rc;
    }
    *out = ctx;
    return CIPHER_OK;
}

void cipher_free(cipher_ctx *ctx)
{
    if (!ctx)
        return;
    ctx->be->destroy(ctx->state);
    operand_clear(&ctx->a);
    operand_clear(&ctx->b);
    operand_clear(&ctx->r);
    free(ctx->wire_tmp);
    free(ctx->blob_tmp);
    void *dl = ctx->dl;
    sodium_memzero(ctx, sizeof *ctx);
    free(ctx);
    dlclose(dl);
}

int cipher_restart(cipher_ctx *ctx, double resolution)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    char msg[CIPHER_ERROR_BYTES];
    int rc = check_resolution(resolution, msg, sizeof msg);
    if (rc != CIPHER_OK)
        return fail(ctx, rc, "%s", msg);
    rng_wipe(&ctx->noise_rng);
    rc = rng_init_stream(&ctx->noise_rng, "encdyn/cipher/v1/noise", ctx->noise_stream,
                         ctx->params.has_seed, ctx->params.seed);
    if (rc != CIPHER_OK)
        return fail(ctx, rc, "random source failed");
    ctx->params.resolution = resolution;
    cipher_stats_reset(ctx);
    return CIPHER_OK;
}

int cipher_noise_stream(cipher_ctx *ctx, const char *stream)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!stream || strlen(stream) > CIPHER_NOISE_STREAM_MAX)
        return fail(ctx, CIPHER_E_PARAM, "noise stream name: NULL or longer than %d bytes",
                    CIPHER_NOISE_STREAM_MAX);
    snprintf(ctx->noise_stream, sizeof ctx->noise_stream, "%s", stream);
    rng_wipe(&ctx->noise_rng);
    int rc = rng_init_stream(&ctx->noise_rng, "encdyn/cipher/v1/noise", ctx->noise_stream,
                             ctx->params.has_seed, ctx->params.seed);
    if (rc != CIPHER_OK)
        return fail(ctx, rc, "random source failed");
    return CIPHER_OK;
}

/* ---- queries -------------------------------------------------------------- */

const char *cipher_strerror(int code)
{
    switch (code) {
    case CIPHER_OK: return "ok";
    case CIPHER_E_PARAM: return "parameter out of range";
    case CIPHER_E_BACKEND: return "backend not found, not loadable, or wrong ABI";
    case CIPHER_E_BUFFER: return "buffer too small";
    case CIPHER_E_HEADER: return "malformed ciphertext header";
    case CIPHER_E_RANGE: return "value out of range";
    case CIPHER_E_SCALE: return "operands carry different scales";
    case CIPHER_E_UNSUPPORTED: return "operation not supported by this scheme";
    case CIPHER_E_NOMEM: return "out of memory";
    case CIPHER_E_RANDOM: return "random source failed";
    case CIPHER_E_STATE: return "key material not exportable from this context";
    case CIPHER_E_KEY: return "needs the secret key: this is a public context";
    case CIPHER_E_KEYFILE: return "malformed key file";
    case CIPHER_E_DEPTH: return "out of multiplicative depth";
    default: return "unknown error code";
    }
}

int cipher_header_limbs(void) { return CIPHER_HEADER_LIMBS; }
int cipher_error_bytes(void) { return CIPHER_ERROR_BYTES; }

const char *cipher_last_error(const cipher_ctx *ctx)
{
    return ctx ? ctx->err : "ctx: NULL context";
}

const char *cipher_scheme_name(const cipher_ctx *ctx) { return ctx ? ctx->be->name : NULL; }
int cipher_scheme_tag(const cipher_ctx *ctx) { return ctx ? ctx->be->scheme_tag : -1; }
unsigned cipher_capabilities(const cipher_ctx *ctx) { return ctx ? ctx->caps : 0u; }
int cipher_value_limbs(const cipher_ctx *ctx) { return ctx ? ctx->V : -1; }
int cipher_ct_limbs(const cipher_ctx *ctx) { return ctx ? ctx->nlimbs : -1; }
int cipher_decimal_bytes(const cipher_ctx *ctx) { return ctx ? ctx->dec_bytes : -1; }
double cipher_resolution(const cipher_ctx *ctx) { return ctx ? ctx->params.resolution : 0.0; }

int cipher_key_bits(const cipher_ctx *ctx, const char *which)
{
    if (!ctx || !which)
        return -1;
    if (strcmp(which, "modulus") == 0)
        return ctx->mod_bits;
    mpz_srcptr z = ctx->be->key_value ? ctx->be->key_value(ctx->state, which, 1) : NULL;
    return z ? (int)mpz_sizeinbase(z, 2) : -1;
}

int cipher_is_public(const cipher_ctx *ctx) { return ctx ? ctx->is_public : -1; }

int cipher_key_id(const cipher_ctx *ctx, char *buf, size_t buflen)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!buf || buflen < sizeof ctx->key_id)
        return CIPHER_E_BUFFER;
    memcpy(buf, ctx->key_id, sizeof ctx->key_id);
    return CIPHER_OK;
}

int cipher_secret_id(const cipher_ctx *ctx, char *buf, size_t buflen)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!buf || buflen < sizeof ctx->secret_id)
        return CIPHER_E_BUFFER;
    if (ctx->is_public)
        return CIPHER_E_KEY;
    memcpy(buf, ctx->secret_id, sizeof ctx->secret_id);
    return CIPHER_OK;
}

int refuse(cipher_ctx *ctx, const char *op)
{
    ctx->stats[CIPHER_STAT_REFUSED]++;
    return fail(ctx, CIPHER_E_KEY, "%s: refused, this is a public context (made from a public key "
                "file, key id %.8s...): it holds no secret key", op, ctx->key_id);
}

int64_t cipher_stat(const cipher_ctx *ctx, int which)
{
    if (!ctx || which < 0 || which >= CIPHER_STAT_COUNT)
        return -1;
    return ctx->stats[which];
}

void cipher_stats_reset(cipher_ctx *ctx)
{
    if (ctx)
        memset(ctx->stats, 0, sizeof ctx->stats);
}

static int may_encrypt(cipher_ctx *ctx)
{
    return !ctx->is_public || (ctx->caps & CIPHER_CAP_PUBLIC_ENCRYPT);
}

/* ---- encryption and decryption -------------------------------------------- */

/* Encrypt ctx->r.m (the plaintext) at `scale` into ct. */
static int encrypt_m(cipher_ctx *ctx, int scale, int32_t *ct, int n)
{
    int rc = check_out(ctx, ct, n);
    if (rc != CIPHER_OK)
        return rc;
    operand *r = &ctx->r;
    if (!ctx->modulus && bits_of(r->m) > ctx->mod_bits)
        return fail(ctx, CIPHER_E_RANGE, "m has %d bits, beyond the %d-bit capacity",
                    bits_of(r->m), ctx->mod_bits);
    if (ctx->blob) {
        double x = 0.0;
        if ((ctx->caps & CIPHER_CAP_APPROXIMATE) && (rc = decode(ctx, r->m, scale, &x)) != CIPHER_OK)
            return rc;
        r->blob = ctx->blob_tmp;
        rc = ctx->be->blob_encrypt(ctx->state, ctx->blob_tmp, &r->L, r->m, x, &ctx->noise_rng);
    } else {
        rc = ctx->be->encrypt(ctx->state, r->v, r->m, &ctx->noise_rng);
    }
    if (rc != CIPHER_OK)
        return backend_fail(ctx, rc, "encrypt");
    r->scale = scale;
    r->sh = ctx->diag ? SH_EXACT : SH_NONE;
    rc = store(ctx, r, ct);
    if (rc == CIPHER_OK)
        ctx->stats[CIPHER_STAT_ENCRYPTIONS]++;
    return rc;
}

int cipher_encrypt(cipher_ctx *ctx, double x, int scale, int32_t *ct, int n)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!may_encrypt(ctx))
        return refuse(ctx, "encrypt");
    int rc = encode(ctx, x, scale, ctx->r.m);
    return rc != CIPHER_OK ? rc : encrypt_m(ctx, scale, ct, n);
}

static int parse_decimal(mpz_ptr z, const char *s)
{
    const char *p = s;
    if (*p == '+' || *p == '-')
        p++;
    if (!*p)
        return -1;
    for (const char *q = p; *q; q++)
        if (*q < '0' || *q > '9')
            return -1;
    if (mpz_set_str(z, p, 10) != 0)
        return -1;
    if (*s == '-')
        mpz_neg(z, z);
    return 0;
}

int cipher_encrypt_integer(cipher_ctx *ctx, const char *m, int scale, int32_t *ct, int n)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!may_encrypt(ctx))
        return refuse(ctx, "encrypt_integer");
    if (!m || parse_decimal(ctx->r.m, m) != 0)
        return fail(ctx, CIPHER_E_PARAM, "m: expected a decimal integer (optional sign, digits)");
    if (scale < 0 || scale > CIPHER_MAX_SCALE)
        return fail(ctx, CIPHER_E_PARAM, "scale = %d outside [0, %d]", scale, CIPHER_MAX_SCALE);
    return encrypt_m(ctx, scale, ct, n);
}

/* An approximate scheme's x' back on the fixed-point grid (ctx->r.v = round(x' / Delta^k)),
 * its precision against the shadow, and the verdict (cipher.h). */
static int approximate_verdict(cipher_ctx *ctx, const operand *a, double approx)
{
    if (encode(ctx, approx, a->scale, ctx->r.v) != CIPHER_OK)
        mpz_set_ui(ctx->r.v, 0); /* no grid point: the comparison below decides */
    if (a->sh != SH_EXACT)
        return CIPHER_VERDICT_UNKNOWN;
    double x = 0.0;
    if (decode(ctx, a->m, a->scale, &x) != CIPHER_OK)
        x = INFINITY;
    double err = fabs(approx - x);
    int bits = err == 0.0 ? 60 : err >= 0.5 ? 1 : (int)floor(-log2(err));
    bits = bits < 1 ? 1 : bits > 60 ? 60 : bits;
    int64_t *min = &ctx->stats[CIPHER_STAT_MIN_PRECISION_BITS];
    if (*min == 0 || bits < *min)
        *min = bits;
    if (mpz_cmp(ctx->r.v, a->m) == 0)
        return CIPHER_VERDICT_EXACT;
    return 2.0 * fabs(x) >= mpz_get_d(ctx->ptmod) ? CIPHER_VERDICT_PLAINTEXT_OVERFLOW
                                                  : CIPHER_VERDICT_NOISE_OVERFLOW;
}

/* Decrypt ct into ctx->r.v (the decoded integer) and classify it. */
static int decrypt_to(cipher_ctx *ctx, const char *decrypt_name, const int32_t *ct, int n, int *scale,
                      int *verdict)
{
    if (ctx->is_public)
        return refuse(ctx, decrypt_name);
    operand *a = &ctx->a;
    int rc = load(ctx, "ct", ct, n, a);
    if (rc != CIPHER_OK)
        return rc;
    int noise_bits = 0;
    double approx = 0.0;
    rc = ctx->blob ? ctx->be->blob_decrypt(ctx->state, ctx->r.v, &approx, &noise_bits, a->blob, a->L)
                   : ctx->be->decrypt(ctx->state, ctx->r.v, &noise_bits, a->v);
    if (rc != CIPHER_OK)
        return backend_fail(ctx, rc, "decrypt");
    mpz_srcptr dec = ctx->r.v;
    int v;
    if (ctx->caps & CIPHER_CAP_APPROXIMATE) {
        v = approximate_verdict(ctx, a, approx);
    } else if (!ctx->ptmod) {
        v = CIPHER_VERDICT_EXACT;
    } else if (a->sh != SH_EXACT) {
        /* no shadow, or a saturated one: m is not known, so nothing is claimed */
        v = CIPHER_VERDICT_UNKNOWN;
    } else if (mpz_cmp(dec, a->m) == 0) {
        v = CIPHER_VERDICT_EXACT;
    } else {
        /* |m| >= B/2  <=>  2|m| >= B */
        mpz_abs(ctx->b.m, a->m);
        mpz_mul_2exp(ctx->b.m, ctx->b.m, 1);
        v = mpz_cmp(ctx->b.m, ctx->ptmod) >= 0 ? CIPHER_VERDICT_PLAINTEXT_OVERFLOW
                                               : CIPHER_VERDICT_NOISE_OVERFLOW;
    }
    ctx->stats[CIPHER_STAT_DECRYPTIONS]++;
    note_max(ctx, CIPHER_STAT_MAX_NOISE_BITS, noise_bits);
    if (a->sh == SH_EXACT)
        note_max(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS, bits_of(a->m));
    else if (a->sh == SH_SATURATED)
        note_max(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS, 32 * (int64_t)ctx->S + 1);
    else
        note_max(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS, bits_of(dec));
    if (v == CIPHER_VERDICT_EXACT)
        ctx->stats[CIPHER_STAT_EXACT]++;
    else if (v == CIPHER_VERDICT_PLAINTEXT_OVERFLOW)
        ctx->stats[CIPHER_STAT_PLAINTEXT_OVERFLOWS]++;
    else if (v == CIPHER_VERDICT_NOISE_OVERFLOW)
        ctx->stats[CIPHER_STAT_NOISE_OVERFLOWS]++;
    else
        ctx->stats[CIPHER_STAT_UNCLASSIFIED]++;
    if (scale)
        *scale = a->scale;
    if (verdict)
        *verdict = v;
    return CIPHER_OK;
}

/* The checks both decrypt entry points share (the context, their output `out`, whose absence
 * `missing` describes), then decrypt_to. */
static int checked_decrypt(cipher_ctx *ctx, const char *name, const void *out, const char *missing,
                           const int32_t *ct, int n, int *scale, int *verdict)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!out)
        return fail(ctx, CIPHER_E_PARAM, "%s", missing);
    return decrypt_to(ctx, name, ct, n, scale, verdict);
}

int cipher_decrypt(cipher_ctx *ctx, const int32_t *ct, int n, double *x, int *verdict)
{
    int scale = 0, v = 0;
    int rc = checked_decrypt(ctx, "decrypt", x, "x: NULL output pointer", ct, n, &scale, &v);
    if (rc == CIPHER_OK)
        rc = decode(ctx, ctx->r.v, scale, x);
    if (rc == CIPHER_OK && verdict)
        *verdict = v;
    return rc;
}

int write_decimal(cipher_ctx *ctx, const char *what, mpz_srcptr z, char *buf, size_t buflen)
{
    if (!buf)
        return fail(ctx, CIPHER_E_PARAM, "%s: NULL buffer", what);
    size_t need = mpz_sizeinbase(z, 10) + 2; /* may overestimate by one */
    if (buflen >= need) {
        mpz_get_str(buf, 10, z);
        return CIPHER_OK;
    }
    char *tmp = malloc(need);
    if (!tmp)
        return fail(ctx, CIPHER_E_NOMEM, "out of memory");
    mpz_get_str(tmp, 10, z);
    size_t len = strlen(tmp) + 1;
    if (len <= buflen)
        memcpy(buf, tmp, len);
    sodium_memzero(tmp, need);
    free(tmp);
    if (len > buflen)
        return fail(ctx, CIPHER_E_BUFFER, "%s: buflen = %zu bytes, needs %zu (cipher_decimal_bytes)",
                    what, buflen, len);
    return CIPHER_OK;
}

int cipher_decrypt_integer(cipher_ctx *ctx, const int32_t *ct, int n, char *buf, size_t buflen,
                           int *scale, int *verdict)
{
    int k = 0, v = 0;
    int rc = checked_decrypt(ctx, "decrypt_integer", buf, "buf: NULL buffer", ct, n, &k, &v);
    if (rc != CIPHER_OK)
        return rc;
    rc = write_decimal(ctx, "buf", ctx->r.v, buf, buflen);
    if (rc != CIPHER_OK)
        return rc;
    if (scale)
        *scale = k;
    if (verdict)
        *verdict = v;
    return CIPHER_OK;
}

/* ---- homomorphic operations ----------------------------------------------- */

enum binop { OP_ADD, OP_SUB, OP_MUL };

/* Shadow of a result from the operand shadows: an exact zero factor gives an
 * exact zero; otherwise unknown dominates saturated, saturated dominates exact. */
static void shadow_combine(cipher_ctx *ctx, enum binop op, const operand *a, const operand *b)
{
    operand *r = &ctx->r;
    if (!ctx->diag) {
        r->sh = SH_NONE;
        return;
    }
    if (op == OP_MUL && ((a->sh == SH_EXACT && mpz_sgn(a->m) == 0) ||
                         (b->sh == SH_EXACT && mpz_sgn(b->m) == 0))) {
        r->sh = SH_EXACT;
        mpz_set_ui(r->m, 0);
        return;
    }
    if (a->sh == SH_NONE || b->sh == SH_NONE) {
        r->sh = SH_NONE;
        return;
    }
    if (a->sh == SH_SATURATED || b->sh == SH_SATURATED) {
        r->sh = SH_SATURATED;
        return;
    }
    r->sh = SH_EXACT;
    if (op == OP_ADD)
        mpz_add(r->m, a->m, b->m);
    else if (op == OP_SUB)
        mpz_sub(r->m, a->m, b->m);
    else
        mpz_mul(r->m, a->m, b->m);
}

static int binop(cipher_ctx *ctx, enum binop op, const int32_t *pa, const int32_t *pb,
                 int32_t *out, int n)
{
    static const char *const names[] = {"add", "sub", "mul"};
    if (!ctx)
        return CIPHER_E_PARAM;
    const cipher_backend *be = ctx->be;
    int (*fn)(void *, mpz_ptr, mpz_srcptr, mpz_srcptr) =
        op == OP_ADD ? be->add : op == OP_SUB ? be->sub : be->mul;
    static const unsigned caps[] = {CIPHER_CAP_ADD, CIPHER_CAP_SUB, CIPHER_CAP_MUL};
    if (ctx->blob ? !(be->capabilities & caps[op]) : !fn)
        return fail(ctx, CIPHER_E_UNSUPPORTED, "%s: not supported by this scheme", names[op]);
    operand *a = &ctx->a, *b = &ctx->b, *r = &ctx->r;
    int rc = check_out(ctx, out, n);
    if (rc == CIPHER_OK)
        rc = load(ctx, "a", pa, n, a);
    if (rc == CIPHER_OK)
        rc = load(ctx, "b", pb, n, b);
    if (rc != CIPHER_OK)
        return rc;
    if (op == OP_MUL) {
        if (a->scale + b->scale > CIPHER_MAX_SCALE)
            return fail(ctx, CIPHER_E_RANGE, "mul: scale %d + %d exceeds %d", a->scale, b->scale,
                        CIPHER_MAX_SCALE);
        r->scale = a->scale + b->scale;
    } else {
        if (a->scale != b->scale)
            return fail(ctx, CIPHER_E_SCALE,
                        "%s: a has scale %d, b has scale %d (encode a constant at the scale "
                        "of the term it joins)",
                        names[op], a->scale, b->scale);
        r->scale = a->scale;
    }
    if (ctx->blob) {
        r->blob = ctx->blob_tmp;
        rc = be->blob_op(ctx->state, (int)op, ctx->blob_tmp, &r->L, a->blob, a->L, b->blob, b->L);
    } else {
        rc = fn(ctx->state, r->v, a->v, b->v);
    }
    if (rc != CIPHER_OK)
        return backend_fail(ctx, rc, names[op]);
    shadow_combine(ctx, op, a, b);
    rc = store(ctx, r, out);
    if (rc == CIPHER_OK)
        ctx->stats[op == OP_MUL ? CIPHER_STAT_MULTIPLICATIONS : CIPHER_STAT_ADDITIONS]++;
    return rc;
}

int cipher_add(cipher_ctx *ctx, const int32_t *a, const int32_t *b, int32_t *out, int n)
{
    return binop(ctx, OP_ADD, a, b, out, n);
}

int cipher_sub(cipher_ctx *ctx, const int32_t *a, const int32_t *b, int32_t *out, int n)
{
    return binop(ctx, OP_SUB, a, b, out, n);
}

int cipher_mul(cipher_ctx *ctx, const int32_t *a, const int32_t *b, int32_t *out, int n)
{
    return binop(ctx, OP_MUL, a, b, out, n);
}

int cipher_mul_int(cipher_ctx *ctx, const int32_t *pa, int64_t v, int32_t *out, int n)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!(ctx->blob ? ctx->be->blob_mul_int != NULL : ctx->be->mul_int != NULL))
        return fail(ctx, CIPHER_E_UNSUPPORTED, "mul_int: not supported by this scheme");
    operand *a = &ctx->a, *r = &ctx->r;
    int rc = check_out(ctx, out, n);
    if (rc == CIPHER_OK)
        rc = load(ctx, "a", pa, n, a);
    if (rc != CIPHER_OK)
        return rc;
    if (ctx->blob) {
        r->blob = ctx->blob_tmp;
        rc = ctx->be->blob_mul_int(ctx->state, ctx->blob_tmp, &r->L, a->blob, a->L, v);
    } else {
        rc = ctx->be->mul_int(ctx->state, r->v, a->v, v);
    }
    if (rc != CIPHER_OK)
        return backend_fail(ctx, rc, "mul_int");
    r->scale = a->scale;
    if (!ctx->diag) {
        r->sh = SH_NONE;
    } else if (v == 0) {
        r->sh = SH_EXACT;
        mpz_set_ui(r->m, 0);
    } else {
        r->sh = a->sh;
        if (a->sh == SH_EXACT) {
            cipher_mpz_set_i64(ctx->b.m, v);
            mpz_mul(r->m, a->m, ctx->b.m);
        }
    }
    rc = store(ctx, r, out);
    if (rc == CIPHER_OK)
        ctx->stats[CIPHER_STAT_INT_MULTIPLICATIONS]++;
    return rc;
}

/* ---- key material --------------------------------------------------------- */

/* The named key value in decimal; `secret` also admits the secret values. */
static int export_value(cipher_ctx *ctx, const char *which, int secret, char *buf, size_t buflen)
{
    if (!which)
        return fail(ctx, CIPHER_E_PARAM, "which: NULL name");
    mpz_srcptr z = ctx->be->key_value ? ctx->be->key_value(ctx->state, which, secret) : NULL;
    if (!z)
        return fail(ctx, CIPHER_E_PARAM, "%s_export: no %s value named '%s'", secret ? "secret" : "public",
                    secret ? "secret" : "public", which);
    return write_decimal(ctx, "buf", z, buf, buflen);
}

int cipher_public_export(cipher_ctx *ctx, const char *which, char *buf, size_t buflen)
{
    return ctx ? export_value(ctx, which, 0, buf, buflen) : CIPHER_E_PARAM;
}

int cipher_secret_export(cipher_ctx *ctx, const char *which, char *buf, size_t buflen)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (ctx->is_public)
        return refuse(ctx, "secret_export");
    if (!(ctx->params.flags & CIPHER_EXPOSE_KEY))
        return fail(ctx, CIPHER_E_STATE,
                    "secret_export: context was not created with CIPHER_EXPOSE_KEY");
    return export_value(ctx, which, 1, buf, buflen);
}
