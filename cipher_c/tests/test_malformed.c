/* Every malformed input returns its documented code with a message, leaves
 * the output untouched, and is read only within n limbs (buffers here are
 * heap blocks of exactly n limbs, so AddressSanitizer sees any overrun). */
#include <gmp.h>

#include "check.h"

static cipher_ctx *ctx;
static int n;

static int32_t *fresh(double x, int scale)
{
    int32_t *ct = malloc(sizeof(int32_t) * (size_t)n);
    CHECK_OK(ctx, cipher_encrypt(ctx, x, scale, ct, n));
    return ct;
}

static int32_t *copy_of(const int32_t *ct)
{
    int32_t *c = malloc(sizeof(int32_t) * (size_t)n);
    memcpy(c, ct, sizeof(int32_t) * (size_t)n);
    return c;
}

/* rc must be `code`, with a message naming the operand and containing word. */
static void expect(int rc, int code, const char *operand, const char *word)
{
    const char *msg = cipher_last_error(ctx);
    if (rc != code || !strstr(msg, operand) || !strstr(msg, word)) {
        fprintf(stderr, "got %d '%s', expected %d naming '%s' and '%s'\n", rc, msg, code,
                operand, word);
        check_failures++;
    }
}

/* The malformed ciphertext bad must fail with `code` and a message containing
 * `word` in every entry point, as first and as second operand. */
static void expect_rejected(const int32_t *bad, int code, const char *word)
{
    int32_t *good = fresh(1.0, 1);
    int32_t *out = fresh(2.0, 1);
    int32_t *before = copy_of(out);
    double x = 0;
    char buf[512];
    expect(cipher_decrypt(ctx, bad, n, &x, NULL), code, "ct: ", word);
    expect(cipher_decrypt_integer(ctx, bad, n, buf, sizeof buf, NULL, NULL), code, "ct: ", word);
    expect(cipher_add(ctx, bad, good, out, n), code, "a: ", word);
    expect(cipher_add(ctx, good, bad, out, n), code, "b: ", word);
    expect(cipher_sub(ctx, good, bad, out, n), code, "b: ", word);
    expect(cipher_mul(ctx, bad, good, out, n), code, "a: ", word);
    expect(cipher_mul_int(ctx, bad, 3, out, n), code, "a: ", word);
    CHECK(memcmp(out, before, sizeof(int32_t) * (size_t)n) == 0);
    free(good);
    free(out);
    free(before);
}

static void test_headers(void)
{
    int V = cipher_value_limbs(ctx);
    int32_t *ok = fresh(1.25, 1);
    int32_t *bad = copy_of(ok);

    bad[0] ^= 0x10000;
    expect_rejected(bad, CIPHER_E_HEADER, "magic");
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    bad[0] = (int32_t)((CIPHER_MAGIC << 16) | 3);
    expect_rejected(bad, CIPHER_E_HEADER, "scheme tag");
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    bad[1] = -1;
    expect_rejected(bad, CIPHER_E_HEADER, "scale");
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    bad[2] = V + 1;
    expect_rejected(bad, CIPHER_E_HEADER, "used length");
    bad[2] = -1;
    expect_rejected(bad, CIPHER_E_HEADER, "used length");
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    bad[3] ^= 0x100; /* one fingerprint bit */
    expect_rejected(bad, CIPHER_E_HEADER, "fingerprint");
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    bad[3] |= 0x80;
    expect_rejected(bad, CIPHER_E_HEADER, "flags");
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    bad[3] |= CIPHER_CT_NEGATIVE;
    expect_rejected(bad, CIPHER_E_HEADER, "negative");
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    bad[3] = (bad[3] & ~0xFF) | CIPHER_CT_SHADOW_SATURATED;
    expect_rejected(bad, CIPHER_E_HEADER, "saturated");
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    bad[4 + V] = V + 1; /* shadow length beyond V */
    expect_rejected(bad, CIPHER_E_HEADER, "shadow length");

    /* value >= N: N itself, and all ones */
    char dec[1024];
    CHECK_OK(ctx, cipher_public_export(ctx, "N", dec, sizeof dec));
    mpz_t N;
    mpz_init_set_str(N, dec, 10);
    memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
    size_t cnt = 0;
    uint32_t limbs[64] = {0};
    mpz_export(limbs, &cnt, -1, sizeof limbs[0], 0, 0, N);
    for (int i = 0; i < V; i++)
        bad[4 + i] = (int32_t)limbs[i];
    bad[2] = (int32_t)cnt;
    expect_rejected(bad, CIPHER_E_RANGE, "modulus");
    for (int i = 0; i < V; i++)
        bad[4 + i] = -1;
    bad[2] = V;
    expect_rejected(bad, CIPHER_E_RANGE, "modulus");
    mpz_clear(N);

    /* a plain ciphertext is foreign to dyer */
    cipher_ctx *plain = test_ctx("plain", test_params(0, 0, 0, 0.01, 0, 0, 0));
    int np = cipher_ct_limbs(plain);
    int32_t *pc = malloc(sizeof(int32_t) * (size_t)np);
    CHECK_OK(plain, cipher_encrypt(plain, 1.0, 1, pc, np));
    double x;
    CHECK_FAILS(ctx, cipher_decrypt(ctx, pc, np, &x, NULL), CIPHER_E_HEADER, "scheme tag");
    free(pc);
    cipher_free(plain);

    /* a ciphertext of another key of the same scheme */
    cipher_ctx *other = test_ctx("dyer", test_params(128, 1, 32, 0.01, 1, 99, 0));
    CHECK(cipher_ct_limbs(other) == n);
    int32_t *oc = malloc(sizeof(int32_t) * (size_t)n);
    CHECK_OK(other, cipher_encrypt(other, 1.0, 1, oc, n));
    expect_rejected(oc, CIPHER_E_HEADER, "fingerprint");
    free(oc);
    cipher_free(other);
    free(ok);
    free(bad);
}

static void test_lengths(void)
{
    int32_t *a = fresh(1.0, 1);
    int32_t *small = malloc(sizeof(int32_t) * (size_t)(n - 1));
    memcpy(small, a, sizeof(int32_t) * (size_t)(n - 1));
    double x;
    char buf[256];
    CHECK_FAILS(ctx, cipher_decrypt(ctx, small, n - 1, &x, NULL), CIPHER_E_BUFFER, "n =");
    CHECK_FAILS(ctx, cipher_decrypt_integer(ctx, small, n - 1, buf, sizeof buf, NULL, NULL),
                CIPHER_E_BUFFER, "n =");
    CHECK_FAILS(ctx, cipher_encrypt(ctx, 1.0, 1, small, n - 1), CIPHER_E_BUFFER, "out: n =");
    CHECK_FAILS(ctx, cipher_add(ctx, a, a, small, n - 1), CIPHER_E_BUFFER, "n =");
    CHECK_FAILS(ctx, cipher_mul_int(ctx, a, 2, small, n - 1), CIPHER_E_BUFFER, "n =");
    CHECK_FAILS(ctx, cipher_decrypt(ctx, NULL, n, &x, NULL), CIPHER_E_PARAM, "NULL");
    CHECK_FAILS(ctx, cipher_decrypt(ctx, a, n, NULL, NULL), CIPHER_E_PARAM, "NULL");
    CHECK_FAILS(ctx, cipher_add(ctx, a, NULL, a, n), CIPHER_E_PARAM, "b: NULL");
    CHECK_FAILS(ctx, cipher_add(ctx, a, a, NULL, n), CIPHER_E_PARAM, "out: NULL");
    CHECK(cipher_encrypt(NULL, 1.0, 1, a, n) == CIPHER_E_PARAM);
    CHECK(cipher_ct_limbs(NULL) == -1);
    CHECK(strstr(cipher_last_error(NULL), "NULL") != NULL);
    cipher_free(NULL);
    free(a);
    free(small);
}

/* Random corruptions of a valid ciphertext: every call returns OK or a
 * documented error code, and (under ASan) touches nothing outside n limbs. */
static void test_random_corruption(void)
{
    int32_t *ok = fresh(0.5, 1);
    int32_t *bad = malloc(sizeof(int32_t) * (size_t)n);
    int32_t *out = malloc(sizeof(int32_t) * (size_t)n);
    unsigned long long lcg = 99;
    int rejected = 0;
    for (int trial = 0; trial < 3000; trial++) {
        memcpy(bad, ok, sizeof(int32_t) * (size_t)n);
        for (int k = 0; k < 1 + trial % 3; k++) {
            lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
            int at = (int)((lcg >> 33) % (unsigned long long)(trial % 2 ? 8 : n));
            bad[at] = (int32_t)(lcg >> 17);
        }
        double x;
        int rc1 = cipher_decrypt(ctx, bad, n, &x, NULL);
        int rc2 = cipher_mul(ctx, ok, bad, out, n);
        int rc3 = cipher_sub(ctx, bad, ok, out, n);
        CHECK(rc1 <= 0 && rc1 >= CIPHER_E_STATE && rc2 <= 0 && rc2 >= CIPHER_E_STATE &&
              rc3 <= 0 && rc3 >= CIPHER_E_STATE);
        rejected += rc1 != CIPHER_OK;
    }
    CHECK(rejected > 1000);
    free(ok);
    free(bad);
    free(out);
}

int main(void)
{
    ctx = test_ctx("dyer", test_params(128, 1, 32, 0.01, 1, 5, CIPHER_DIAGNOSE));
    n = cipher_ct_limbs(ctx);
    test_headers();
    test_lengths();
    test_random_corruption();
    cipher_free(ctx);
    return check_report("test_malformed");
}
