/* Key texts and files, public contexts and the wire form: round trips, the
 * refusals of a public context (counted), and malformed texts named. */
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"

#define N_MAX 400

static char text[1 << 16];

static cipher_ctx *loaded(const char *t, size_t len, int want, const char *what)
{
    cipher_ctx *ctx = NULL;
    char err[CIPHER_ERROR_BYTES];
    int rc = cipher_key_load(&ctx, t, len, want, CIPHER_DIAGNOSE, what, err, sizeof err);
    if (rc != CIPHER_OK) {
        fprintf(stderr, "cipher_key_load(%s) failed: %d %s\n", what, rc, err);
        exit(2);
    }
    return ctx;
}

/* Loading t must fail with code, the message naming `source` and `word`. */
static void expect_refused(const char *t, size_t len, int want, int code, const char *word)
{
    cipher_ctx *ctx = (cipher_ctx *)1;
    char err[CIPHER_ERROR_BYTES] = "";
    int rc = cipher_key_load(&ctx, t, len, want, 0, "K.key", err, sizeof err);
    CHECK(rc == code);
    CHECK(ctx == NULL);
    if (!strstr(err, "K.key") || !strstr(err, word)) {
        fprintf(stderr, "message '%s' does not name K.key and '%s'\n", err, word);
        check_failures++;
    }
}

static void test_round_trip(const char *backend, int lambda, int rho_prime)
{
    cipher_params p = test_params(lambda, 1, rho_prime, 0.005, 1, 11,
                                  CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY);
    cipher_ctx *gen = test_ctx(backend, p);
    char pub[1 << 16];
    CHECK(cipher_key_text_bytes(gen) <= (int)sizeof pub);
    CHECK_OK(gen, cipher_key_export(gen, CIPHER_KEY_PUBLIC, pub, sizeof pub));
    CHECK_OK(gen, cipher_key_export(gen, CIPHER_KEY_SECRET, text, sizeof text));
    CHECK(strstr(pub, "kind public\n") && strstr(text, "kind secret\n"));
    cipher_ctx *holder = loaded(text, strlen(text), CIPHER_KEY_SECRET, "secret");
    cipher_ctx *eval = loaded(pub, strlen(pub), CIPHER_KEY_PUBLIC, "public");
    CHECK(cipher_is_public(holder) == 0 && cipher_is_public(eval) == 1);
    char id0[CIPHER_KEY_ID_CHARS + 1], id1[CIPHER_KEY_ID_CHARS + 1], id2[CIPHER_KEY_ID_CHARS + 1];
    CHECK_OK(gen, cipher_key_id(gen, id0, sizeof id0));
    CHECK_OK(holder, cipher_key_id(holder, id1, sizeof id1));
    CHECK_OK(eval, cipher_key_id(eval, id2, sizeof id2));
    CHECK(strcmp(id0, id1) == 0 && strcmp(id0, id2) == 0 && strlen(id0) == CIPHER_KEY_ID_CHARS);
    CHECK(cipher_key_bits(holder, "modulus") == cipher_key_bits(gen, "modulus"));

    /* the holder decrypts what the generator encrypted, and the evaluator's
     * arithmetic gives the same values as the generator's (deterministic ops) */
    int32_t a[N_MAX], b[N_MAX], r1[N_MAX], r2[N_MAX];
    CHECK_OK(gen, cipher_encrypt(gen, 1.25, 1, a, N_MAX));
    CHECK_OK(gen, cipher_encrypt(gen, -0.5, 1, b, N_MAX));
    CHECK_OK(gen, cipher_add(gen, a, b, r1, N_MAX));
    CHECK_OK(eval, cipher_add(eval, a, b, r2, N_MAX));
    CHECK(memcmp(r1, r2, sizeof r1) == 0);
    CHECK_OK(eval, cipher_mul_int(eval, a, -3, r2, N_MAX));
    double x = 0;
    int verdict = -1;
    CHECK_OK(holder, cipher_decrypt(holder, r2, N_MAX, &x, &verdict));
    CHECK(x == -3 * 250 * 0.005 && verdict == CIPHER_VERDICT_EXACT);

    /* refusals, counted */
    CHECK_FAILS(eval, cipher_decrypt(eval, a, N_MAX, &x, NULL), CIPHER_E_KEY, "decrypt");
    CHECK_FAILS(eval, cipher_key_export(eval, CIPHER_KEY_SECRET, text, sizeof text), CIPHER_E_KEY,
                "key_export");
    int64_t refused = 2;
    if (cipher_capabilities(eval) & CIPHER_CAP_PUBLIC_ENCRYPT) {
        CHECK_OK(eval, cipher_encrypt(eval, 0.75, 1, r2, N_MAX));
        CHECK_OK(holder, cipher_decrypt(holder, r2, N_MAX, &x, NULL));
        CHECK(x == 150 * 0.005);
    } else {
        CHECK_FAILS(eval, cipher_encrypt(eval, 0.75, 1, r2, N_MAX), CIPHER_E_KEY, "encrypt");
        refused++;
    }
    CHECK(cipher_stat(eval, CIPHER_STAT_REFUSED) == refused);
    CHECK(cipher_stat(holder, CIPHER_STAT_REFUSED) == 0);
    /* a secret export needs CIPHER_EXPOSE_KEY, which the holder was not given */
    CHECK_FAILS(holder, cipher_key_export(holder, CIPHER_KEY_SECRET, text, sizeof text),
                CIPHER_E_STATE, "EXPOSE_KEY");
    cipher_free(eval);
    cipher_free(holder);
    cipher_free(gen);
}

static void test_malformed(void)
{
    cipher_params p = test_params(64, 1, 16, 0.005, 1, 5, CIPHER_EXPOSE_KEY);
    cipher_ctx *gen = test_ctx("dyer", p);
    CHECK_OK(gen, cipher_key_export(gen, CIPHER_KEY_SECRET, text, sizeof text));
    size_t len = strlen(text);
    char copy[sizeof text];
    /* truncated anywhere: at a line end, or mid-line */
    expect_refused(text, len / 2, 0, CIPHER_E_KEYFILE, "truncated");
    const char *kappa = strstr(text, "\nkappa ");
    expect_refused(text, (size_t)(kappa - text) + 1, 0, CIPHER_E_KEYFILE, "truncated");
    /* one digit of p changed: the checksum no longer matches */
    memcpy(copy, text, len + 1);
    char *digit = strstr(copy, "\np ") + 4;
    *digit = *digit == '1' ? '2' : '1';
    expect_refused(copy, len, 0, CIPHER_E_KEYFILE, "checksum");
    /* other versions, kinds and magic */
    memcpy(copy, text, len + 1);
    copy[11] = '7';
    expect_refused(copy, len, 0, CIPHER_E_KEYFILE, "version 7");
    expect_refused("hello\n", 6, 0, CIPHER_E_KEYFILE, "not an EncDyn key file");
    expect_refused(text, len, CIPHER_KEY_PUBLIC, CIPHER_E_KEYFILE, "only the public file");
    cipher_free(gen);
}

static void test_file_mode(void)
{
    cipher_params p = test_params(64, 1, 16, 0.005, 1, 6, CIPHER_EXPOSE_KEY);
    cipher_ctx *gen = test_ctx("dyer", p);
    CHECK_OK(gen, cipher_key_export(gen, CIPHER_KEY_SECRET, text, sizeof text));
    char path[] = "/tmp/encdyn_keyfile_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0 && write(fd, text, strlen(text)) == (ssize_t)strlen(text));
    close(fd);
    cipher_ctx *ctx = NULL;
    char err[CIPHER_ERROR_BYTES] = "";
    CHECK(cipher_key_load_file(&ctx, path, CIPHER_KEY_SECRET, 0, err, sizeof err) == CIPHER_OK);
    cipher_free(ctx);
    CHECK(chmod(path, 0644) == 0);
    CHECK(cipher_key_load_file(&ctx, path, 0, 0, err, sizeof err) == CIPHER_E_KEYFILE);
    CHECK(ctx == NULL && strstr(err, path) && strstr(err, "mode 0644"));
    unlink(path);
    CHECK(cipher_key_load_file(&ctx, path, 0, 0, err, sizeof err) == CIPHER_E_KEYFILE);
    CHECK(strstr(err, path) && strstr(err, "cannot open"));
    /* a FIFO with no writer: refused at once (a blocking open would hang this test) */
    CHECK(mkfifo(path, 0600) == 0);
    CHECK(cipher_key_load_file(&ctx, path, 0, 0, err, sizeof err) == CIPHER_E_KEYFILE);
    CHECK(ctx == NULL && strstr(err, path) && strstr(err, "not a regular file"));
    unlink(path);
    cipher_free(gen);
}

/* pack and unpack: a round trip, a shadow that does not fit, hostile wires. */
static void test_wire(const char *backend)
{
    cipher_params p = test_params(256, 1, 36, 0.005, 1, 3, CIPHER_DIAGNOSE);
    cipher_ctx *ctx = test_ctx(backend, p);
    int32_t ct[N_MAX], back[N_MAX], wire[N_MAX];
    int wn = 64;
    CHECK_OK(ctx, cipher_encrypt(ctx, -2.5, 1, ct, N_MAX));
    CHECK_OK(ctx, cipher_pack(ctx, ct, N_MAX, wire, wn));
    CHECK(wire[3] & CIPHER_CT_SHADOW);
    CHECK_OK(ctx, cipher_unpack(ctx, wire, wn, back, N_MAX));
    double x = 0;
    int verdict = -1;
    CHECK_OK(ctx, cipher_decrypt(ctx, back, N_MAX, &x, &verdict));
    CHECK(x == -2.5 && verdict == CIPHER_VERDICT_EXACT);
    /* no room for the shadow: sent saturated, the verdict is unknown */
    int tight = 4 + ct[2];
    CHECK_OK(ctx, cipher_pack(ctx, ct, N_MAX, wire, tight));
    CHECK(wire[3] & CIPHER_CT_SHADOW_SATURATED);
    CHECK_OK(ctx, cipher_unpack(ctx, wire, tight, back, N_MAX));
    CHECK_OK(ctx, cipher_decrypt(ctx, back, N_MAX, &x, &verdict));
    /* plain decrypts exactly by construction, whatever the shadow */
    CHECK(x == -2.5 && verdict == (strcmp(backend, "plain") == 0 ? CIPHER_VERDICT_EXACT
                                                                  : CIPHER_VERDICT_UNKNOWN));
    CHECK_FAILS(ctx, cipher_pack(ctx, ct, N_MAX, wire, tight - 1), CIPHER_E_BUFFER, "wn");
    /* hostile wires */
    CHECK_OK(ctx, cipher_pack(ctx, ct, N_MAX, wire, wn));
    wire[wn - 1] = 7;
    CHECK_FAILS(ctx, cipher_unpack(ctx, wire, wn, back, N_MAX), CIPHER_E_HEADER, "nonzero");
    wire[wn - 1] = 0;
    wire[2] = wn;
    CHECK_FAILS(ctx, cipher_unpack(ctx, wire, wn, back, N_MAX), CIPHER_E_HEADER, "used length");
    cipher_free(ctx);
}

int main(void)
{
    test_round_trip("dyer", 64, 16);
    test_round_trip("paillier", 256, 0);
    test_round_trip("plain", 0, 0);
    test_malformed();
    test_file_mode();
    test_wire("dyer");
    test_wire("plain");
    return check_report("test_keyfile");
}
