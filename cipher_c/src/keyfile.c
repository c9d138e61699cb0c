/* keyfile.c - keys as versioned text: export, and contexts made from a key
 * text or file (a key holder's from a secret one, a public context from a
 * public one). Format in docs/split.md, "Key files". */
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <sodium.h>

#include "internal.h"

#define KEY_MAGIC "encdyn-key"
#define KEY_MAX_VALUES 16
static const char check_label[] = "encdyn/cipher/v1/key-check\n";
static const char secret_label[] = "encdyn/cipher/v2/secret-id\n";

/* ---- writing -------------------------------------------------------------- */

typedef struct {
    char *buf;
    size_t len, cap;
    int failed;
} text_out;

static void put(text_out *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(text_out *t, const char *fmt, ...)
{
    if (t->failed)
        return;
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(t->buf + t->len, t->cap - t->len, fmt, ap);
    va_end(ap);
    if (w < 0 || (size_t)w >= t->cap - t->len)
        t->failed = 1;
    else
        t->len += (size_t)w;
}

static void put_value(text_out *t, const char *name, mpz_srcptr z)
{
    put(t, "%s ", name);
    if (t->failed || mpz_sizeinbase(z, 10) + 2 > t->cap - t->len) {
        t->failed = 1;
        return;
    }
    mpz_get_str(t->buf + t->len, 10, z);
    t->len += strlen(t->buf + t->len);
    put(t, "\n");
}

static size_t count_names(const char *const *names)
{
    size_t n = 0;
    while (names && names[n])
        n++;
    return n;
}

/* Bytes of the blob value `name` as a key-file line, 0 when the state does not hold it. */
static size_t blob_line_bytes(cipher_ctx *ctx, const char *name)
{
    const unsigned char *data = NULL;
    size_t len = 0;
    if (ctx->be->blob_value(ctx->state, name, &data, &len) != CIPHER_OK)
        return 0;
    return strlen(name) + 2 + sodium_base64_ENCODED_LEN(len, sodium_base64_VARIANT_ORIGINAL);
}

int cipher_key_text_bytes(const cipher_ctx *ctx)
{
    if (!ctx)
        return -1;
    size_t n = count_names(ctx->be->public_names) + count_names(ctx->be->secret_names);
    size_t bytes = 1024 + n * ((size_t)ctx->dec_bytes + 16);
    const char *const *lists[] = {ctx->be->public_blob_names, ctx->be->secret_blob_names};
    for (int l = 0; l < 2 && ctx->be->blob_value; l++)
        for (const char *const *b = lists[l]; b && *b; b++)
            bytes += blob_line_bytes((cipher_ctx *)ctx, *b);
    return bytes > CIPHER_KEY_MAX_BYTES ? CIPHER_KEY_MAX_BYTES : (int)bytes;
}

/* The blob values of `names` as "name base64" lines; a value the state lacks fails the text. */
static void put_blobs(text_out *t, cipher_ctx *ctx, const char *const *names)
{
    for (; names && *names && !t->failed; names++) {
        const unsigned char *data = NULL;
        size_t len = 0;
        if (ctx->be->blob_value(ctx->state, *names, &data, &len) != CIPHER_OK) {
            t->failed = 1;
            return;
        }
        size_t need = sodium_base64_ENCODED_LEN(len, sodium_base64_VARIANT_ORIGINAL);
        put(t, "%s ", *names);
        if (t->failed || need + 1 > t->cap - t->len) {
            t->failed = 1;
            return;
        }
        sodium_bin2base64(t->buf + t->len, need, data, len, sodium_base64_VARIANT_ORIGINAL);
        t->len += need - 1;
        put(t, "\n");
    }
}

static void put_public(text_out *t, cipher_ctx *ctx)
{
    const cipher_params *p = &ctx->params;
    put(t, "scheme %s\nlambda %d\nrho %d\nrho_prime %d\nresolution %.17g\nlimbs %d\n",
        ctx->be->name, p->lambda, p->rho, p->rho_prime, p->resolution,
        CIPHER_HEADER_LIMBS + ctx->V);
    for (const char *const *n = ctx->be->public_names; n && *n; n++)
        put_value(t, *n, ctx->be->key_value(ctx->state, *n, 0));
}

/* The secret values' lines and (SEAL) the secret key blobs. */
static void put_secret(text_out *t, cipher_ctx *ctx)
{
    for (const char *const *n = ctx->be->secret_names; n && *n; n++)
        put_value(t, *n, ctx->be->key_value(ctx->state, *n, 1));
    if (ctx->be->blob_value)
        put_blobs(t, ctx, ctx->be->secret_blob_names);
}

int make_secret_id(cipher_ctx *ctx)
{
    ctx->secret_id[0] = '\0';
    if (ctx->is_public)
        return CIPHER_OK; /* a scheme without secret values (plain) hashes its key id alone */
    text_out t = {NULL, 0, (size_t)cipher_key_text_bytes(ctx), 0};
    t.buf = malloc(t.cap);
    if (!t.buf)
        return CIPHER_E_NOMEM;
    put(&t, "key_id %s\n", ctx->key_id);
    put_secret(&t, ctx);
    if (!t.failed)
        labelled_hash(secret_label, t.buf, t.len, ctx->secret_id);
    sodium_memzero(t.buf, t.cap);
    free(t.buf);
    return t.failed ? CIPHER_E_NOMEM : CIPHER_OK;
}

int public_text(cipher_ctx *ctx, char **out, size_t *len)
{
    text_out t = {NULL, 0, (size_t)cipher_key_text_bytes(ctx), 0};
    t.buf = malloc(t.cap);
    if (!t.buf)
        return CIPHER_E_NOMEM;
    put_public(&t, ctx);
    if (t.failed) {
        free(t.buf);
        return CIPHER_E_NOMEM;
    }
    *out = t.buf;
    *len = t.len;
    return CIPHER_OK;
}

void labelled_hash(const char *label, const char *text, size_t len, char hex[CIPHER_KEY_ID_CHARS + 1])
{
    unsigned char h[CIPHER_KEY_ID_CHARS / 2];
    crypto_generichash_state st;
    crypto_generichash_init(&st, NULL, 0, sizeof h);
    crypto_generichash_update(&st, (const unsigned char *)label, strlen(label));
    crypto_generichash_update(&st, (const unsigned char *)text, len);
    crypto_generichash_final(&st, h, sizeof h);
    sodium_bin2hex(hex, CIPHER_KEY_ID_CHARS + 1, h, sizeof h);
}

static void checksum(const char *text, size_t len, char hex[CIPHER_KEY_ID_CHARS + 1])
{
    labelled_hash(check_label, text, len, hex);
}

int cipher_key_export(cipher_ctx *ctx, int kind, char *buf, size_t buflen)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (kind != CIPHER_KEY_PUBLIC && kind != CIPHER_KEY_SECRET)
        return fail(ctx, CIPHER_E_PARAM, "kind = %d: CIPHER_KEY_PUBLIC or CIPHER_KEY_SECRET", kind);
    if (kind == CIPHER_KEY_SECRET && ctx->is_public)
        return refuse(ctx, "key_export (secret)");
    if (kind == CIPHER_KEY_SECRET && !(ctx->params.flags & CIPHER_EXPOSE_KEY))
        return fail(ctx, CIPHER_E_STATE,
                    "key_export: a secret key only from a context created with CIPHER_EXPOSE_KEY");
    if (!buf)
        return fail(ctx, CIPHER_E_PARAM, "buf: NULL buffer");
    text_out t = {buf, 0, buflen, 0};
    put(&t, "%s %d\nkind %s\n", KEY_MAGIC, CIPHER_KEY_VERSION,
        kind == CIPHER_KEY_SECRET ? "secret" : "public");
    put_public(&t, ctx);
    if (ctx->be->blob_value)
        put_blobs(&t, ctx, ctx->be->public_blob_names);
    put(&t, "key_id %s\n", ctx->key_id);
    if (kind == CIPHER_KEY_SECRET) {
        put_secret(&t, ctx);
        put(&t, "secret_id %s\n", ctx->secret_id);
    }
    char sum[CIPHER_KEY_ID_CHARS + 1];
    if (!t.failed)
        checksum(buf, t.len, sum);
    put(&t, "check %s\n", t.failed ? "" : sum);
    if (t.failed) {
        sodium_memzero(buf, buflen);
        return fail(ctx, CIPHER_E_BUFFER, "buf: buflen = %zu bytes is too small "
                    "(cipher_key_text_bytes)", buflen);
    }
    return CIPHER_OK;
}

/* ---- reading -------------------------------------------------------------- */

typedef struct {
    const char *text, *pos, *end;
    int line;
    const char *source;
    char *err;
    size_t errlen;
} text_in;

static int bad(text_in *in, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int bad(text_in *in, const char *fmt, ...)
{
    char msg[CIPHER_ERROR_BYTES];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    write_err(in->err, in->errlen, "%s: %s", in->source, msg);
    return CIPHER_E_KEYFILE;
}

/* The next line, which must be "name value"; *value is NUL-free and ends at *vend. */
static int field(text_in *in, const char *name, const char **value, const char **vend)
{
    if (in->pos >= in->end)
        return bad(in, "truncated: the text ends before '%s' (line %d)", name, in->line + 1);
    const char *nl = memchr(in->pos, '\n', (size_t)(in->end - in->pos));
    if (!nl)
        return bad(in, "truncated: line %d ('%s') has no end of line", in->line + 1, name);
    in->line++;
    size_t n = strlen(name);
    const char *p = in->pos;
    if ((size_t)(nl - p) <= n || memcmp(p, name, n) != 0 || p[n] != ' ') {
        /* only the name found: the value may be a secret */
        const char *sp = memchr(p, ' ', (size_t)(nl - p));
        int shown = (int)((sp ? sp : nl) - p);
        return bad(in, "line %d: expected '%s', found '%.*s'", in->line, name, shown > 24 ? 24 : shown, p);
    }
    *value = p + n + 1;
    *vend = nl;
    in->pos = nl + 1;
    return CIPHER_OK;
}

static int int_field(text_in *in, const char *name, long lo, long hi, long *out)
{
    const char *v = NULL, *e = NULL;
    int rc = field(in, name, &v, &e);
    if (rc != CIPHER_OK)
        return rc;
    char buf[32];
    size_t n = (size_t)(e - v);
    char *stop = NULL;
    if (n == 0 || n >= sizeof buf)
        return bad(in, "line %d: '%s' is not an integer", in->line, name);
    memcpy(buf, v, n);
    buf[n] = '\0';
    errno = 0;
    long x = strtol(buf, &stop, 10);
    if (errno || *stop || x < lo || x > hi)
        return bad(in, "line %d: '%s' = '%s' is not an integer in [%ld, %ld]", in->line, name, buf,
                   lo, hi);
    *out = x;
    return CIPHER_OK;
}

static int word_field(text_in *in, const char *name, char *buf, size_t buflen)
{
    const char *v = NULL, *e = NULL;
    int rc = field(in, name, &v, &e);
    if (rc != CIPHER_OK)
        return rc;
    if ((size_t)(e - v) >= buflen || e == v)
        return bad(in, "line %d: '%s' is empty or longer than %zu characters", in->line, name,
                   buflen - 1);
    memcpy(buf, v, (size_t)(e - v));
    buf[e - v] = '\0';
    return CIPHER_OK;
}

static int mpz_field(text_in *in, const char *name, mpz_ptr z)
{
    const char *v = NULL, *e = NULL;
    int rc = field(in, name, &v, &e);
    if (rc != CIPHER_OK)
        return rc;
    for (const char *p = v; p < e; p++)
        if (*p < '0' || *p > '9')
            return bad(in, "line %d: '%s' is not a decimal integer", in->line, name);
    char *tmp = malloc((size_t)(e - v) + 1);
    if (!tmp)
        return bad(in, "out of memory");
    memcpy(tmp, v, (size_t)(e - v));
    tmp[e - v] = '\0';
    rc = e == v || mpz_set_str(z, tmp, 10) != 0;
    sodium_memzero(tmp, (size_t)(e - v) + 1);
    free(tmp);
    return rc ? bad(in, "line %d: '%s' is not a decimal integer", in->line, name) : CIPHER_OK;
}

typedef struct {
    char scheme[64], kind[16], key_id[CIPHER_KEY_ID_CHARS + 2], check[CIPHER_KEY_ID_CHARS + 2];
    char secret_id[CIPHER_KEY_ID_CHARS + 2]; /* version 2 secret files; "" in version 1 */
    long version, lambda, rho, rho_prime, limbs;
    double resolution;
    mpz_t values[KEY_MAX_VALUES];
    size_t n_values;
    unsigned char *blobs[KEY_MAX_VALUES];
    size_t blob_lens[KEY_MAX_VALUES], n_blobs;
} parsed_key;

static int parse_resolution(text_in *in, double *out)
{
    char buf[64];
    int rc = word_field(in, "resolution", buf, sizeof buf);
    if (rc != CIPHER_OK)
        return rc;
    char *stop = NULL;
    *out = strtod(buf, &stop);
    char why[CIPHER_ERROR_BYTES];
    if (*stop || check_resolution(*out, why, sizeof why) != CIPHER_OK)
        return bad(in, "line %d: resolution = '%s' is not a finite number > 0", in->line, buf);
    return CIPHER_OK;
}

static int parse_values(text_in *in, const char *const *names, parsed_key *k)
{
    for (; names && *names; names++) {
        if (k->n_values >= KEY_MAX_VALUES)
            return bad(in, "too many key values");
        int rc = mpz_field(in, *names, k->values[k->n_values]);
        k->n_values++;
        if (rc != CIPHER_OK)
            return rc;
    }
    return CIPHER_OK;
}

/* "name base64" lines of `names` into k->blobs. */
static int parse_blobs(text_in *in, const char *const *names, parsed_key *k)
{
    for (; names && *names; names++) {
        if (k->n_blobs >= KEY_MAX_VALUES)
            return bad(in, "too many key values");
        const char *v = NULL, *e = NULL;
        int rc = field(in, *names, &v, &e);
        if (rc != CIPHER_OK)
            return rc;
        size_t cap = (size_t)(e - v) / 4 * 3 + 3, len = 0;
        unsigned char *buf = malloc(cap);
        if (!buf)
            return bad(in, "out of memory");
        k->blobs[k->n_blobs] = buf;
        k->blob_lens[k->n_blobs] = cap; /* what to wipe */
        k->n_blobs++;
        const char *stop = NULL;
        if (sodium_base642bin(buf, cap, v, (size_t)(e - v), NULL, &len, &stop,
                              sodium_base64_VARIANT_ORIGINAL) != 0 || stop != e)
            return bad(in, "line %d: '%s' is not base64", in->line, *names);
        k->blob_lens[k->n_blobs - 1] = len;
    }
    return CIPHER_OK;
}

static int parse_head(text_in *in, parsed_key *k, int want)
{
    int rc = int_field(in, KEY_MAGIC, 0, 1L << 30, &k->version);
    if (rc != CIPHER_OK)
        return in->line <= 1 && in->pos < in->end
                   ? bad(in, "not an EncDyn key file (its first line must be '%s %d')",
                         KEY_MAGIC, CIPHER_KEY_VERSION)
                   : rc;
    if (k->version < 1 || k->version > CIPHER_KEY_VERSION)
        return bad(in, "key format version %ld; this library reads versions 1 to %d", k->version,
                   CIPHER_KEY_VERSION);
    rc = word_field(in, "kind", k->kind, sizeof k->kind);
    if (rc != CIPHER_OK)
        return rc;
    int secret = strcmp(k->kind, "secret") == 0;
    if (!secret && strcmp(k->kind, "public") != 0)
        return bad(in, "line 2: kind '%s' is neither 'public' nor 'secret'", k->kind);
    if (want == CIPHER_KEY_SECRET && !secret)
        return bad(in, "a public key file, but the secret key file is needed here");
    if (want == CIPHER_KEY_PUBLIC && secret)
        return bad(in, "a secret key file, but only the public file (KEY.pub) may be given here");
    rc = word_field(in, "scheme", k->scheme, sizeof k->scheme);
    if (rc == CIPHER_OK && !valid_name(k->scheme))
        return bad(in, "line 3: scheme '%s' is not a backend name", k->scheme);
    if (rc == CIPHER_OK)
        rc = int_field(in, "lambda", 0, 1L << 20, &k->lambda);
    if (rc == CIPHER_OK)
        rc = int_field(in, "rho", 0, 1L << 20, &k->rho);
    if (rc == CIPHER_OK)
        rc = int_field(in, "rho_prime", 0, 1L << 20, &k->rho_prime);
    if (rc == CIPHER_OK)
        rc = parse_resolution(in, &k->resolution);
    if (rc == CIPHER_OK)
        rc = int_field(in, "limbs", 1, 1L << 20, &k->limbs);
    return rc;
}

static int parse_rest(text_in *in, parsed_key *k, const cipher_backend *be, int secret)
{
    int rc = parse_values(in, be->public_names, k);
    if (rc == CIPHER_OK)
        rc = parse_blobs(in, be->public_blob_names, k);
    if (rc == CIPHER_OK)
        rc = word_field(in, "key_id", k->key_id, sizeof k->key_id);
    if (rc == CIPHER_OK && secret)
        rc = parse_values(in, be->secret_names, k);
    if (rc == CIPHER_OK && secret)
        rc = parse_blobs(in, be->secret_blob_names, k);
    if (rc == CIPHER_OK && secret && k->version >= 2) /* version 1 secret files have no secret id */
        rc = word_field(in, "secret_id", k->secret_id, sizeof k->secret_id);
    if (rc != CIPHER_OK)
        return rc;
    size_t checked = (size_t)(in->pos - in->text);
    rc = word_field(in, "check", k->check, sizeof k->check);
    if (rc != CIPHER_OK)
        return rc;
    if (in->pos != in->end)
        return bad(in, "unexpected text after the 'check' line (line %d)", in->line + 1);
    char sum[CIPHER_KEY_ID_CHARS + 1];
    checksum(in->text, checked, sum);
    if (strcmp(sum, k->check) != 0)
        return bad(in, "checksum mismatch: the file was changed after it was written (tampered "
                   "or corrupted)");
    return CIPHER_OK;
}

/* The context for a parsed key, or an error naming the source. */
static int key_context(text_in *in, parsed_key *k, int secret, unsigned flags, cipher_ctx *ctx)
{
    ctx->params = (cipher_params){(int)k->lambda, (int)k->rho, (int)k->rho_prime, k->resolution,
                                  0, 0, flags};
    int rc = rng_init(&ctx->noise_rng, "encdyn/cipher/v1/noise", 0, 0);
    if (rc != CIPHER_OK)
        return bad(in, "random source failed");
    mpz_srcptr vals[KEY_MAX_VALUES];
    for (size_t i = 0; i < k->n_values; i++)
        vals[i] = k->values[i];
    char msg[CIPHER_ERROR_BYTES] = "";
    if (!ctx->be->load && !ctx->be->load_blobs)
        return bad(in, "backend %s cannot load keys", ctx->be->name);
    if (ctx->be->load_blobs)
        rc = ctx->be->load_blobs(&ctx->state, &ctx->params, &cipher_services_table, vals,
                                 (const unsigned char *const *)k->blobs, k->blob_lens, secret,
                                 msg, sizeof msg);
    else
        rc = ctx->be->load(&ctx->state, &ctx->params, &cipher_services_table, vals, secret, msg,
                           sizeof msg);
    if (rc != CIPHER_OK) {
        ctx->state = NULL;
        return bad(in, "not a valid %s key: %s", ctx->be->name, msg[0] ? msg : cipher_strerror(rc));
    }
    ctx->is_public = !secret;
    char why[CIPHER_ERROR_BYTES];
    rc = ctx_finish(ctx, why, sizeof why);
    if (rc != CIPHER_OK)
        return bad(in, "%s", why);
    if (strcmp(ctx->key_id, k->key_id) != 0)
        return bad(in, "key id %.32s does not match the key's public part (%s): a foreign or "
                   "edited key", k->key_id, ctx->key_id);
    if (k->secret_id[0] && strcmp(ctx->secret_id, k->secret_id) != 0)
        return bad(in, "secret id %.32s does not match the key's secret part (%s): an edited key",
                   k->secret_id, ctx->secret_id);
    if (k->limbs != CIPHER_HEADER_LIMBS + ctx->V)
        return bad(in, "limbs %ld, but this key's ciphertexts need %d", k->limbs,
                   CIPHER_HEADER_LIMBS + ctx->V);
    return CIPHER_OK;
}

static int key_load(cipher_ctx **out, const char *text, size_t len, int want, unsigned flags,
                    const char *source, int mode, char *err, size_t errlen)
{
    if (!out) {
        write_err(err, errlen, "ctx: NULL output pointer");
        return CIPHER_E_PARAM;
    }
    *out = NULL;
    text_in in = {text, text, text ? text + len : NULL, 0, source ? source : "key", err, errlen};
    if (!text)
        return bad(&in, "NULL key text");
    if (len > CIPHER_KEY_MAX_BYTES)
        return bad(&in, "%zu bytes, more than a key file has (%d)", len, CIPHER_KEY_MAX_BYTES);
    if (memchr(text, '\0', len))
        return bad(&in, "contains a NUL byte: not a key file");
    if (want != 0 && want != CIPHER_KEY_PUBLIC && want != CIPHER_KEY_SECRET)
        return bad(&in, "want = %d: 0, CIPHER_KEY_PUBLIC or CIPHER_KEY_SECRET", want);
    if (flags & ~(unsigned)(CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY))
        return bad(&in, "flags = 0x%x: only CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY are known", flags);
    if (sodium_init() < 0)
        return bad(&in, "libsodium failed to initialise");
    parsed_key k;
    memset(&k, 0, sizeof k);
    for (int i = 0; i < KEY_MAX_VALUES; i++)
        mpz_init(k.values[i]);
    cipher_ctx *ctx = NULL;
    int rc = parse_head(&in, &k, want);
    int secret = strcmp(k.kind, "secret") == 0;
    if (rc == CIPHER_OK && secret && mode >= 0 && (mode & 077))
        rc = bad(&in, "mode %04o: a secret key file must be readable by its owner only "
                 "(chmod 600 %s)", (unsigned)mode & 07777u, in.source);
    if (rc == CIPHER_OK) {
        ctx = calloc(1, sizeof *ctx);
        rc = ctx ? CIPHER_OK : bad(&in, "out of memory");
    }
    if (rc == CIPHER_OK) {
        char why[CIPHER_ERROR_BYTES] = "";
        rc = open_backend(k.scheme, NULL, &ctx->dl, &ctx->be, why, sizeof why);
        if (rc != CIPHER_OK)
            rc = bad(&in, "%s", why);
    }
    if (rc == CIPHER_OK)
        rc = parse_rest(&in, &k, ctx->be, secret);
    if (rc == CIPHER_OK)
        rc = key_context(&in, &k, secret, flags, ctx);
    if (rc == CIPHER_OK) {
        *out = ctx;
        ctx = NULL;
    }
    if (ctx && ctx->wire_tmp)
        cipher_free(ctx); /* finished: operands and scratch exist */
    else if (ctx)
        ctx_abort(ctx);
    for (int i = 0; i < KEY_MAX_VALUES; i++) {
        mpz_set_ui(k.values[i], 0);
        mpz_clear(k.values[i]);
    }
    for (size_t i = 0; i < k.n_blobs; i++) {
        sodium_memzero(k.blobs[i], k.blob_lens[i]);
        free(k.blobs[i]);
    }
    return rc;
}

int cipher_key_load(cipher_ctx **out, const char *text, size_t len, int want, unsigned flags,
                    const char *source, char *err, size_t errlen)
{
    return key_load(out, text, len, want, flags, source, -1, err, errlen);
}

int cipher_key_load_file(cipher_ctx **out, const char *path, int want, unsigned flags, char *err,
                         size_t errlen)
{
    if (out)
        *out = NULL;
    if (!path || !*path) {
        write_err(err, errlen, "key file: empty path");
        return CIPHER_E_PARAM;
    }
    /* O_NONBLOCK: opening a FIFO waits for a writer, so it is refused below by fstat rather than
     * blocking the caller (an FMU's fmi2EnterInitializationMode); regular files read as usual */
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (fd < 0) {
        write_err(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return CIPHER_E_KEYFILE;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        write_err(err, errlen, "%s: not a regular file", path);
        return CIPHER_E_KEYFILE;
    }
    if (st.st_size > CIPHER_KEY_MAX_BYTES) {
        close(fd);
        write_err(err, errlen, "%s: %lld bytes, more than a key file has (%d)", path,
                  (long long)st.st_size, CIPHER_KEY_MAX_BYTES);
        return CIPHER_E_KEYFILE;
    }
    size_t cap = (size_t)st.st_size + 1, len = 0;
    char *text = malloc(cap);
    if (!text) {
        close(fd);
        write_err(err, errlen, "%s: out of memory", path);
        return CIPHER_E_NOMEM;
    }
    for (;;) {
        ssize_t r = read(fd, text + len, cap - len);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            break;
        len += (size_t)r;
        if (len == cap)
            break; /* grew while being read: the parser refuses what follows */
    }
    close(fd);
    int rc = key_load(out, text, len, want, flags, path, (int)(st.st_mode & 07777), err, errlen);
    sodium_memzero(text, cap);
    free(text);
    return rc;
}
