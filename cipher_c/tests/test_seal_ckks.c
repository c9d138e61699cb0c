/* seal-ckks against the plain backend: results put back on the fixed-point grid equal plain's
 * while CKKS's error stays below Delta^k / 2 (verdict EXACT, precision measured against the
 * shadow); a product with no level left is CIPHER_E_DEPTH; |x| >= B/2 is a plaintext
 * overflow; sums across levels are brought to one level. */
#include <math.h>

#include "check.h"

static int32_t *buf(cipher_ctx *ctx)
{
    int32_t *b = calloc((size_t)cipher_ct_limbs(ctx), sizeof(int32_t));
    if (!b)
        exit(2);
    return b;
}

static double dec(cipher_ctx *ctx, const int32_t *ct, int *verdict)
{
    double x = NAN;
    CHECK_OK(ctx, cipher_decrypt(ctx, ct, cipher_ct_limbs(ctx), &x, verdict));
    return x;
}

/* N = 8192, chain 59/50/50/59: two levels, values below 2^8. The Duffing-like polynomial
 * Ts * (g * c + d * v) + v at scales 1, 1, 3 (depth 2) equals plain's value. */
static void test_against_plain(void)
{
    cipher_params p = test_params(128, 50, 218, 0.005, 1, 9, CIPHER_DIAGNOSE);
    cipher_ctx *ck = test_ctx("seal-ckks", p);
    cipher_ctx *pl = test_ctx("plain", test_params(0, 0, 0, 0.005, 0, 0, CIPHER_DIAGNOSE));
    CHECK(cipher_capabilities(ck) & CIPHER_CAP_APPROXIMATE);
    double got[2];
    cipher_ctx *ctxs[2] = {ck, pl};
    for (int c = 0; c < 2; c++) {
        cipher_ctx *ctx = ctxs[c];
        int n = cipher_ct_limbs(ctx);
        int32_t *ts = buf(ctx), *g = buf(ctx), *cs = buf(ctx), *d = buf(ctx), *v = buf(ctx),
                *v3 = buf(ctx), *r = buf(ctx), *t = buf(ctx);
        CHECK_OK(ctx, cipher_encrypt(ctx, 0.01, 1, ts, n));
        CHECK_OK(ctx, cipher_encrypt(ctx, 0.1, 1, g, n));
        CHECK_OK(ctx, cipher_encrypt(ctx, 0.8253, 1, cs, n));
        CHECK_OK(ctx, cipher_encrypt(ctx, -1.0, 1, d, n));
        CHECK_OK(ctx, cipher_encrypt(ctx, 0.4321, 1, v, n));
        CHECK_OK(ctx, cipher_encrypt(ctx, 0.4321, 3, v3, n));
        CHECK_OK(ctx, cipher_mul(ctx, g, cs, r, n));
        CHECK_OK(ctx, cipher_mul(ctx, d, v, t, n));
        CHECK_OK(ctx, cipher_add(ctx, r, t, r, n));
        CHECK_OK(ctx, cipher_mul_int(ctx, r, 3, r, n));
        CHECK_OK(ctx, cipher_mul(ctx, ts, r, r, n));
        CHECK_OK(ctx, cipher_add(ctx, r, v3, r, n)); /* level 0 + a fresh ciphertext */
        int verdict = -1;
        got[c] = dec(ctx, r, &verdict);
        CHECK(verdict == CIPHER_VERDICT_EXACT);
        if (ctx == ck) {
            /* no level left: a third product is a named error */
            CHECK_FAILS(ctx, cipher_mul(ctx, r, g, t, n), CIPHER_E_DEPTH, "out of levels");
            int64_t bits = cipher_stat(ctx, CIPHER_STAT_MIN_PRECISION_BITS);
            CHECK(bits >= 24 && bits <= 60); /* error below 2^-24 << Delta^3 / 2 = 6e-8 */
        }
        free(ts); free(g); free(cs); free(d); free(v); free(v3); free(r); free(t);
    }
    CHECK(got[0] == got[1]);
    CHECK(fabs(got[1] - (0.4321 + 0.01 * 3 * (0.1 * 0.8253 - 0.4321))) < 1e-3);
    cipher_free(ck);
    cipher_free(pl);
}

/* B = 2^(59 - 50) = 512 bounds values at the last level: 300 * 1 * 1 >= B/2 wraps there,
 * 100 * 1 * 1 does not. */
static void test_plaintext_overflow(void)
{
    cipher_ctx *ctx = test_ctx("seal-ckks", test_params(128, 50, 218, 1.0, 1, 4, CIPHER_DIAGNOSE));
    int n = cipher_ct_limbs(ctx), v = -1;
    int32_t *a = buf(ctx), *one = buf(ctx);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "1", 0, one, n));
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "100", 0, a, n));
    CHECK_OK(ctx, cipher_mul(ctx, a, one, a, n));
    CHECK_OK(ctx, cipher_mul(ctx, a, one, a, n));
    CHECK(dec(ctx, a, &v) == 100.0 && v == CIPHER_VERDICT_EXACT);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "300", 0, a, n));
    CHECK(dec(ctx, a, &v) == 300.0 && v == CIPHER_VERDICT_EXACT); /* the top level holds it */
    CHECK_OK(ctx, cipher_mul(ctx, a, one, a, n));
    CHECK_OK(ctx, cipher_mul(ctx, a, one, a, n));
    (void)dec(ctx, a, &v);
    CHECK(v == CIPHER_VERDICT_PLAINTEXT_OVERFLOW);
    free(a);
    free(one);
    cipher_free(ctx);
}

static void test_refusals(void)
{
    cipher_ctx *ctx = NULL;
    char err[CIPHER_ERROR_BYTES] = "";
    cipher_params p = test_params(128, 50, 120, 1.0, 1, 1, 0); /* 120 < 3 * 50 + 16 */
    CHECK(cipher_create(&ctx, "seal-ckks", &p, err, sizeof err) == CIPHER_E_PARAM && !ctx);
    CHECK(strstr(err, "no CKKS chain") != NULL);
    p = test_params(64, 40, 200, 1.0, 1, 1, 0);
    CHECK(cipher_create(&ctx, "seal-ckks", &p, err, sizeof err) == CIPHER_E_PARAM && !ctx);
    CHECK(strstr(err, "lambda = 64") != NULL);
}

int main(void)
{
    test_against_plain();
    test_plaintext_overflow();
    test_refusals();
    return check_report("test_seal_ckks");
}
