/* seal-bfv against the plain backend (the same fixed-point encoding without encryption):
 * every result decrypts to plain's integer exactly while nothing overflows; plaintext
 * overflow (|m| >= t/2) and noise exhaustion are provoked and classified; parameters below
 * 128-bit security are refused with SEAL's reason unless CIPHER_INSECURE is given; foreign
 * and malformed ciphertexts are refused; a seed reproduces keys and noise. */
#include <math.h>

#include "check.h"

static int32_t *buf(cipher_ctx *ctx)
{
    int32_t *b = calloc((size_t)cipher_ct_limbs(ctx), sizeof(int32_t));
    if (!b)
        exit(2);
    return b;
}

static long long dec(cipher_ctx *ctx, const int32_t *ct, int *verdict)
{
    char s[128];
    int k = 0;
    CHECK_OK(ctx, cipher_decrypt_integer(ctx, ct, cipher_ct_limbs(ctx), s, sizeof s, &k, verdict));
    return strtoll(s, NULL, 10);
}

/* (a * b + c) * d - a and a * 7 on both backends: the same integers, the same scales. */
static void test_against_plain(void)
{
    cipher_params p = test_params(128, 30, 218, 0.01, 1, 11, CIPHER_DIAGNOSE);
    cipher_ctx *bfv = test_ctx("seal-bfv", p);
    cipher_ctx *pl = test_ctx("plain", test_params(0, 0, 0, 0.01, 0, 0, CIPHER_DIAGNOSE));
    CHECK(cipher_capabilities(bfv) & CIPHER_CAP_MUL);
    CHECK(cipher_ct_limbs(bfv) > 50000); /* N = 8192: a lattice ciphertext of hundreds of KB */
    static const double xs[][4] = {{1.25, -0.5, 3.0, 0.75}, {-2.0, 0.01, -0.37, 1.0}, {0, 5.5, 0, -1}};
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        cipher_ctx *ctxs[2] = {bfv, pl};
        long long got[2][2];
        double xr[2] = {NAN, NAN};
        for (int c = 0; c < 2; c++) {
            cipher_ctx *ctx = ctxs[c];
            int n = cipher_ct_limbs(ctx);
            int32_t *a = buf(ctx), *b = buf(ctx), *cc = buf(ctx), *d = buf(ctx), *r = buf(ctx);
            CHECK_OK(ctx, cipher_encrypt(ctx, xs[i][0], 1, a, n));
            CHECK_OK(ctx, cipher_encrypt(ctx, xs[i][1], 1, b, n));
            CHECK_OK(ctx, cipher_encrypt(ctx, xs[i][2], 2, cc, n));
            CHECK_OK(ctx, cipher_encrypt(ctx, xs[i][3], 1, d, n));
            CHECK_OK(ctx, cipher_mul(ctx, a, b, r, n));
            CHECK_OK(ctx, cipher_add(ctx, r, cc, r, n));
            CHECK_OK(ctx, cipher_mul(ctx, r, d, r, n));
            CHECK_OK(ctx, cipher_encrypt(ctx, xs[i][0], 3, cc, n));
            CHECK_OK(ctx, cipher_sub(ctx, r, cc, r, n));
            int v = -1;
            got[c][0] = dec(ctx, r, &v);
            CHECK(v == CIPHER_VERDICT_EXACT);
            CHECK_OK(ctx, cipher_mul_int(ctx, a, -7, a, n));
            got[c][1] = dec(ctx, a, &v);
            CHECK(v == CIPHER_VERDICT_EXACT);
            CHECK_OK(ctx, cipher_decrypt(ctx, r, n, &xr[c], NULL));
            free(a); free(b); free(cc); free(d); free(r);
        }
        CHECK(got[0][0] == got[1][0] && got[0][1] == got[1][1]);
        CHECK(xr[0] == xr[1]); /* the same m at the same scale */
    }
    CHECK(cipher_stat(bfv, CIPHER_STAT_PLAINTEXT_OVERFLOWS) == 0);
    CHECK(cipher_stat(bfv, CIPHER_STAT_NOISE_OVERFLOWS) == 0);
    CHECK(cipher_stat(bfv, CIPHER_STAT_MAX_NOISE_BITS) > 0);
    cipher_free(bfv);
    cipher_free(pl);
}

/* t = 2^20: 1100 * 1000 = 1.1e6 >= t/2 = 524288 wraps; the shadow says plaintext overflow. */
static void test_plaintext_overflow(void)
{
    cipher_ctx *ctx = test_ctx("seal-bfv", test_params(128, 20, 218, 1.0, 1, 3, CIPHER_DIAGNOSE));
    int n = cipher_ct_limbs(ctx), v = -1;
    int32_t *a = buf(ctx), *b = buf(ctx);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "1100", 0, a, n));
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "1000", 0, b, n));
    CHECK_OK(ctx, cipher_mul(ctx, a, b, b, n));
    CHECK(dec(ctx, b, &v) == 1100000 - 1048576);
    CHECK(v == CIPHER_VERDICT_PLAINTEXT_OVERFLOW);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-524288", 0, a, n)); /* -t/2: still exact */
    CHECK(dec(ctx, a, &v) == -524288 && v == CIPHER_VERDICT_EXACT);
    CHECK(cipher_stat(ctx, CIPHER_STAT_PLAINTEXT_OVERFLOWS) == 1);
    free(a); free(b);
    cipher_free(ctx);
}

/* N = 4096, q of 109 bits: squaring 1 keeps m = 1 while the noise grows until the budget is
 * spent; the first wrong decryption is a noise overflow, announced by the noise bits. */
static void test_noise_overflow(void)
{
    cipher_ctx *ctx = test_ctx("seal-bfv", test_params(128, 16, 109, 1.0, 1, 5, CIPHER_DIAGNOSE));
    int n = cipher_ct_limbs(ctx), v = CIPHER_VERDICT_EXACT, squarings = 0;
    int32_t *a = buf(ctx);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "1", 0, a, n));
    int64_t last_noise = 0;
    while (v == CIPHER_VERDICT_EXACT && squarings < 12) {
        CHECK_OK(ctx, cipher_mul(ctx, a, a, a, n));
        squarings++;
        long long m = dec(ctx, a, &v);
        CHECK(v != CIPHER_VERDICT_EXACT || m == 1);
        CHECK(cipher_stat(ctx, CIPHER_STAT_MAX_NOISE_BITS) >= last_noise);
        last_noise = cipher_stat(ctx, CIPHER_STAT_MAX_NOISE_BITS);
    }
    CHECK(v == CIPHER_VERDICT_NOISE_OVERFLOW);
    CHECK(squarings >= 1 && squarings < 12);
    CHECK(cipher_stat(ctx, CIPHER_STAT_NOISE_OVERFLOWS) == 1);
    free(a);
    cipher_free(ctx);
}

static void expect_refused(cipher_params p, const char *word)
{
    cipher_ctx *ctx = NULL;
    char err[CIPHER_ERROR_BYTES] = "";
    int rc = cipher_create(&ctx, "seal-bfv", &p, err, sizeof err);
    CHECK(rc == CIPHER_E_PARAM && ctx == NULL);
    if (!strstr(err, word)) {
        fprintf(stderr, "message '%s' does not mention '%s'\n", err, word);
        check_failures++;
    }
}

static void test_security(void)
{
    /* below 128 bits: refused unless insecure */
    expect_refused(test_params(100, 20, 109, 1.0, 1, 1, 0), "lambda = 100");
    /* more modulus than any ring admits at 128 bits: SEAL's own check refuses */
    expect_refused(test_params(128, 20, 1000, 1.0, 1, 1, 0), "HomomorphicEncryption.org");
    expect_refused(test_params(128, 1, 109, 1.0, 1, 1, 0), "rho");
    cipher_ctx *ctx = test_ctx("seal-bfv", test_params(100, 16, 60, 1.0, 1, 1, CIPHER_INSECURE));
    int n = cipher_ct_limbs(ctx);
    int32_t *a = buf(ctx);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-77", 0, a, n));
    CHECK(dec(ctx, a, NULL) == -77);
    free(a);
    cipher_free(ctx);
    /* the ring grows with the modulus: 109 bits fit N = 4096, 218 bits N = 8192 at 128 bits */
    cipher_ctx *small = test_ctx("seal-bfv", test_params(128, 20, 109, 1.0, 1, 1, 0));
    cipher_ctx *big = test_ctx("seal-bfv", test_params(128, 20, 218, 1.0, 1, 1, 0));
    CHECK(cipher_ct_limbs(big) > cipher_ct_limbs(small));
    cipher_free(small);
    cipher_free(big);
}

/* A seed reproduces the key and the ciphertexts; two encryptions differ; another key's
 * ciphertext and a corrupted coefficient are refused. */
static void test_keys_and_checks(void)
{
    cipher_params p = test_params(128, 20, 109, 1.0, 1, 42, 0);
    cipher_ctx *c1 = test_ctx("seal-bfv", p), *c2 = test_ctx("seal-bfv", p);
    p.seed = 43;
    cipher_ctx *other = test_ctx("seal-bfv", p);
    int n = cipher_ct_limbs(c1);
    int32_t *a = buf(c1), *b = buf(c1), *c = buf(c1);
    CHECK_OK(c1, cipher_encrypt_integer(c1, "5", 0, a, n));
    CHECK_OK(c2, cipher_encrypt_integer(c2, "5", 0, b, n));
    CHECK(memcmp(a, b, sizeof(int32_t) * (size_t)n) == 0);
    CHECK_OK(c1, cipher_encrypt_integer(c1, "5", 0, b, n));
    CHECK(memcmp(a, b, sizeof(int32_t) * (size_t)n) != 0);
    CHECK_FAILS(other, cipher_decrypt_integer(other, a, n, (char[64]){0}, 64, NULL, NULL),
                CIPHER_E_HEADER, "fingerprint");
    memcpy(c, a, sizeof(int32_t) * (size_t)n);
    c[CIPHER_HEADER_LIMBS + 6] = -1; /* a coefficient's high half: at or above its prime */
    CHECK_FAILS(c1, cipher_add(c1, a, c, b, n), CIPHER_E_HEADER, "not valid");
    memcpy(c, a, sizeof(int32_t) * (size_t)n);
    c[2] -= 2; /* used length no longer that of two polynomials */
    CHECK_FAILS(c1, cipher_mul(c1, c, a, b, n), CIPHER_E_HEADER, "limbs");
    /* bytes round trip of a lattice ciphertext */
    size_t max = cipher_ct_max_bytes(c1), len = 0;
    uint8_t *bytes = malloc(max);
    CHECK(bytes != NULL);
    CHECK_OK(c1, cipher_ct_serialize(c1, a, n, bytes, max, &len));
    CHECK(len > 4u * 2 * 2 * 4096 * 2 && len <= max); /* N = 4096, two data primes */
    CHECK_OK(c1, cipher_ct_deserialize(c1, bytes, len, c, n));
    CHECK(dec(c1, c, NULL) == 5);
    free(bytes);
    free(a); free(b); free(c);
    cipher_free(c1);
    cipher_free(c2);
    cipher_free(other);
}

/* Key files: the public one (with the relinearization keys) makes a public context that
 * encrypts and multiplies, the secret one a key holder's that decrypts it; the key id is the
 * same in all three; a changed byte is refused. */
static void test_key_files(void)
{
    cipher_ctx *gen = test_ctx("seal-bfv", test_params(128, 20, 109, 1.0, 1, 8, CIPHER_EXPOSE_KEY));
    size_t cap = (size_t)cipher_key_text_bytes(gen);
    char *pub = malloc(cap), *sec = malloc(cap), err[CIPHER_ERROR_BYTES];
    CHECK(pub && sec && cap > 400000); /* the public and relinearization keys in base64 */
    CHECK_OK(gen, cipher_key_export(gen, CIPHER_KEY_PUBLIC, pub, cap));
    CHECK_OK(gen, cipher_key_export(gen, CIPHER_KEY_SECRET, sec, cap));
    CHECK(strstr(pub, "\nrelin_keys ") && !strstr(pub, "secret_key") && strstr(sec, "\nsecret_key "));
    cipher_ctx *pc = NULL, *sc = NULL;
    CHECK(cipher_key_load(&pc, pub, strlen(pub), CIPHER_KEY_PUBLIC, 0, "k.pub", err, sizeof err) ==
          CIPHER_OK);
    CHECK(cipher_key_load(&sc, sec, strlen(sec), CIPHER_KEY_SECRET, 0, "k", err, sizeof err) == CIPHER_OK);
    if (pc && sc) {
        char id[3][CIPHER_KEY_ID_CHARS + 1];
        CHECK_OK(gen, cipher_key_id(gen, id[0], sizeof id[0]));
        CHECK_OK(pc, cipher_key_id(pc, id[1], sizeof id[1]));
        CHECK_OK(sc, cipher_key_id(sc, id[2], sizeof id[2]));
        CHECK(strcmp(id[0], id[1]) == 0 && strcmp(id[0], id[2]) == 0);
        int n = cipher_ct_limbs(pc);
        int32_t *a = buf(pc), *b = buf(pc);
        CHECK_OK(pc, cipher_encrypt_integer(pc, "-3", 0, a, n));
        CHECK_OK(pc, cipher_encrypt_integer(pc, "41", 0, b, n));
        CHECK_OK(pc, cipher_mul(pc, a, b, b, n)); /* relinearized with the file's keys */
        CHECK_FAILS(pc, cipher_decrypt_integer(pc, b, n, (char[64]){0}, 64, NULL, NULL), CIPHER_E_KEY,
                    "public context");
        CHECK(dec(sc, b, NULL) == -123);
        CHECK_OK(gen, cipher_encrypt_integer(gen, "77", 0, a, n));
        CHECK(dec(sc, a, NULL) == 77);
        free(a);
        free(b);
    }
    cipher_free(pc);
    cipher_free(sc);
    char *rk = strstr(pub, "\nrelin_keys ");
    if (rk) {
        rk[100] = rk[100] == 'A' ? 'B' : 'A';
        pc = NULL;
        CHECK(cipher_key_load(&pc, pub, strlen(pub), 0, 0, "k.pub", err, sizeof err) == CIPHER_E_KEYFILE);
        CHECK(pc == NULL && strstr(err, "checksum"));
    }
    free(pub);
    free(sec);
    cipher_free(gen);
}

int main(void)
{
    test_against_plain();
    test_plaintext_overflow();
    test_noise_overflow();
    test_security();
    test_keys_and_checks();
    test_key_files();
    return check_report("test_seal");
}
