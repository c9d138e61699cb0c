/* Exact overflow diagnosis: constructed cases on both sides of eq. (1),
 * checked against the key (CIPHER_EXPOSE_KEY) and arithmetic done here. */
#include "check_gmp.h"

#define N_MAX 200

/* r = x reduced into (-m/2, m/2]. */
static void centred(mpz_t r, const mpz_t x, const mpz_t m)
{
    mpz_t h;
    mpz_init(h);
    mpz_fdiv_r(r, x, m);
    mpz_fdiv_q_2exp(h, m, 1);
    if (mpz_cmp(r, h) > 0)
        mpz_sub(r, r, m);
    mpz_clear(h);
}

static void value_of(cipher_ctx *ctx, const int32_t *ct, mpz_t v)
{
    int V = cipher_value_limbs(ctx);
    uint32_t limbs[N_MAX];
    for (int i = 0; i < V; i++)
        limbs[i] = (uint32_t)ct[4 + i];
    mpz_import(v, (size_t)V, -1, sizeof limbs[0], 0, 0, limbs);
}

static int verdict_of(cipher_ctx *ctx, const int32_t *ct, char *dec, size_t len)
{
    int verdict = -1;
    CHECK_OK(ctx, cipher_decrypt_integer(ctx, ct, N_MAX, dec, len, NULL, &verdict));
    return verdict;
}

static void test_shadow_layout(void)
{
    cipher_ctx *ctx = test_ctx("dyer", test_params(128, 1, 32, 0.01, 1, 3, CIPHER_DIAGNOSE));
    int V = cipher_value_limbs(ctx);
    int32_t ct[N_MAX];
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-5", 2, ct, N_MAX));
    CHECK((ct[3] & 0xFF) == CIPHER_CT_SHADOW);
    CHECK(ct[4 + V] == -1 && ct[5 + V] == 5 && ct[6 + V] == 0);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "4294967296", 2, ct, N_MAX)); /* 2^32 */
    CHECK(ct[4 + V] == 2 && ct[5 + V] == 0 && ct[6 + V] == 1);
    cipher_free(ctx);

    /* diagnosis off: no shadow, verdict unknown, plaintext bits from the decoded value */
    ctx = test_ctx("dyer", test_params(128, 1, 32, 0.01, 1, 3, 0));
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-1000", 0, ct, N_MAX));
    CHECK((ct[3] & 0xFF) == 0 && ct[4 + V] == 0);
    char dec[64];
    CHECK(verdict_of(ctx, ct, dec, sizeof dec) == CIPHER_VERDICT_UNKNOWN);
    CHECK(strcmp(dec, "-1000") == 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS) == 10);
    CHECK(cipher_stat(ctx, CIPHER_STAT_EXACT) == 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_UNCLASSIFIED) == 1);
    /* the same key with diagnosis on accepts it, but cannot classify it */
    cipher_ctx *diag = test_ctx("dyer", test_params(128, 1, 32, 0.01, 1, 3, CIPHER_DIAGNOSE));
    CHECK(verdict_of(diag, ct, dec, sizeof dec) == CIPHER_VERDICT_UNKNOWN);
    CHECK(cipher_stat(diag, CIPHER_STAT_UNCLASSIFIED) == 1);
    cipher_free(diag);
    cipher_free(ctx);
}

/* |m1 m2| >= kappa/2 while the noise stays far below p/2. */
static void test_plaintext_overflow(void)
{
    cipher_ctx *ctx = test_ctx("dyer", test_params(128, 1, 32, 0.01, 1, 4,
                                                   CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY));
    mpz_t kappa, m, want, got;
    mpz_inits(kappa, m, want, got, NULL);
    key_value(ctx, "kappa", 1, kappa); /* 31 bits */
    int32_t a[N_MAX], b[N_MAX], r[N_MAX];
    char dec[256];
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "1048577", 0, a, N_MAX));  /* 2^20 + 1 */
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-1048579", 0, b, N_MAX)); /* -(2^20 + 3) */
    CHECK(verdict_of(ctx, a, dec, sizeof dec) == CIPHER_VERDICT_EXACT);
    CHECK_OK(ctx, cipher_mul(ctx, a, b, r, N_MAX));
    CHECK(verdict_of(ctx, r, dec, sizeof dec) == CIPHER_VERDICT_PLAINTEXT_OVERFLOW);
    /* it decrypts to the product reduced mod kappa, as the scheme says */
    mpz_set_si(m, -1048577L * 1048579L);
    centred(want, m, kappa);
    mpz_set_str(got, dec, 10);
    CHECK(mpz_cmp(got, want) == 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_PLAINTEXT_OVERFLOWS) == 1);
    CHECK(cipher_stat(ctx, CIPHER_STAT_NOISE_OVERFLOWS) == 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_EXACT) == 1);
    CHECK(cipher_stat(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS) == 41);
    /* a value just inside the bound is exact, one at the bound overflows */
    mpz_fdiv_q_2exp(m, kappa, 1); /* floor(kappa/2) < kappa/2: fits */
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, mpz_get_str(dec, 10, m), 0, a, N_MAX));
    CHECK(verdict_of(ctx, a, dec, sizeof dec) == CIPHER_VERDICT_EXACT);
    mpz_add_ui(m, m, 1);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, mpz_get_str(dec, 10, m), 0, a, N_MAX));
    CHECK(verdict_of(ctx, a, dec, sizeof dec) == CIPHER_VERDICT_PLAINTEXT_OVERFLOW);
    mpz_clears(kappa, m, want, got, NULL);
    cipher_free(ctx);
}

/* Small plaintexts, growing noise: x^1, x^2 stay exact at lambda = 128,
 * x^3 leaves (-p/2, p/2) and fails as a noise overflow. */
static void test_noise_overflow(void)
{
    cipher_ctx *ctx = test_ctx("dyer", test_params(128, 1, 32, 0.01, 1, 6,
                                                   CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY));
    mpz_t p, v, t;
    mpz_inits(p, v, t, NULL);
    key_value(ctx, "p", 1, p);
    int32_t x[N_MAX], r[N_MAX];
    char dec[256];
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "2", 0, x, N_MAX));
    memcpy(r, x, sizeof r);
    int verdicts[4];
    int noise[4];
    for (int power = 1; power <= 3; power++) {
        if (power > 1)
            CHECK_OK(ctx, cipher_mul(ctx, r, x, r, N_MAX));
        cipher_stats_reset(ctx);
        verdicts[power] = verdict_of(ctx, r, dec, sizeof dec);
        noise[power] = (int)cipher_stat(ctx, CIPHER_STAT_MAX_NOISE_BITS);
        /* the reported noise is |centred(c mod p)| computed here from the limbs */
        value_of(ctx, r, v);
        centred(t, v, p);
        CHECK(noise[power] == (mpz_sgn(t) ? (int)mpz_sizeinbase(t, 2) : 0));
    }
    CHECK(verdicts[1] == CIPHER_VERDICT_EXACT);
    CHECK(verdicts[2] == CIPHER_VERDICT_EXACT);
    CHECK(verdicts[3] == CIPHER_VERDICT_NOISE_OVERFLOW);
    CHECK(noise[1] > 40 && noise[1] <= 64);
    CHECK(noise[2] > 100 && noise[2] < 128);
    CHECK(noise[3] >= 120 && noise[3] <= 128);
    CHECK(cipher_stat(ctx, CIPHER_STAT_NOISE_OVERFLOWS) == 1);
    CHECK(cipher_stat(ctx, CIPHER_STAT_PLAINTEXT_OVERFLOWS) == 0);
    mpz_clears(p, v, t, NULL);
    cipher_free(ctx);
}

/* A shadow that outgrows V limbs saturates and stays saturated; the true
 * plaintext is then unknown (x - x cancels it to 0), so its decryptions get
 * no verdict and are counted as unclassified. A multiplication with an
 * exact zero resets it to an exact 0. */
static void test_saturation(void)
{
    cipher_ctx *ctx = test_ctx("dyer", test_params(64, 1, 20, 0.01, 1, 8, CIPHER_DIAGNOSE));
    int V = cipher_value_limbs(ctx); /* N has about 204 bits: V = 7 */
    int32_t r[N_MAX], z[N_MAX];
    char dec[256];
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "100000", 0, r, N_MAX)); /* ~2^17 */
    int squarings = 0;
    while (!(r[3] & CIPHER_CT_SHADOW_SATURATED) && squarings < 10) {
        CHECK_OK(ctx, cipher_mul(ctx, r, r, r, N_MAX));
        squarings++;
    }
    CHECK(squarings == 4); /* 2^17 -> 2^34 -> 2^68 -> 2^136 -> 2^272 > 32 V = 224 bits */
    CHECK(V == 7);
    CHECK((r[3] & 0xFF) == (CIPHER_CT_SHADOW | CIPHER_CT_SHADOW_SATURATED));
    CHECK(verdict_of(ctx, r, dec, sizeof dec) == CIPHER_VERDICT_UNKNOWN);
    CHECK(cipher_stat(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS) == 32 * V + 1);
    /* x - x: a saturated shadow, while the ciphertext decrypts (correctly) to 0 */
    CHECK_OK(ctx, cipher_sub(ctx, r, r, z, N_MAX));
    CHECK(z[3] & CIPHER_CT_SHADOW_SATURATED);
    CHECK(verdict_of(ctx, z, dec, sizeof dec) == CIPHER_VERDICT_UNKNOWN);
    CHECK(strcmp(dec, "0") == 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_UNCLASSIFIED) == 2);
    CHECK(cipher_stat(ctx, CIPHER_STAT_PLAINTEXT_OVERFLOWS) == 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_EXACT) == 0);
    CHECK_OK(ctx, cipher_add(ctx, r, r, r, N_MAX));
    CHECK(r[3] & CIPHER_CT_SHADOW_SATURATED);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "0", 0, z, N_MAX));
    CHECK_OK(ctx, cipher_mul(ctx, r, z, z, N_MAX));
    CHECK((z[3] & 0xFF) == CIPHER_CT_SHADOW && z[4 + V] == 0);
    /* m = 0 is known again: classified (the huge noisy integer of r times that of
     * Enc(0) may leave (-p/2, p/2), which is then a noise overflow) */
    int v = verdict_of(ctx, z, dec, sizeof dec);
    CHECK(v == (strcmp(dec, "0") == 0 ? CIPHER_VERDICT_EXACT : CIPHER_VERDICT_NOISE_OVERFLOW));
    CHECK_OK(ctx, cipher_mul_int(ctx, r, 0, z, N_MAX));
    CHECK((z[3] & 0xFF) == CIPHER_CT_SHADOW && z[4 + V] == 0);
    CHECK(verdict_of(ctx, z, dec, sizeof dec) == CIPHER_VERDICT_EXACT && strcmp(dec, "0") == 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_UNCLASSIFIED) == 2);
    CHECK(cipher_stat(ctx, CIPHER_STAT_DECRYPTIONS) == 4);
    CHECK(cipher_stat(ctx, CIPHER_STAT_EXACT) + cipher_stat(ctx, CIPHER_STAT_NOISE_OVERFLOWS) == 2);
    cipher_free(ctx);
}

static void test_plain_always_exact(void)
{
    for (int diag = 0; diag <= 1; diag++) {
        cipher_ctx *ctx = test_ctx("plain", test_params(0, 0, 0, 0.01, 0, 0,
                                                        diag ? CIPHER_DIAGNOSE : 0));
        int32_t a[400];
        char dec[64];
        CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-77777777777", 0, a, 400));
        CHECK_OK(ctx, cipher_mul(ctx, a, a, a, 400));
        int verdict = -1;
        CHECK_OK(ctx, cipher_decrypt_integer(ctx, a, 400, dec, sizeof dec, NULL, &verdict));
        CHECK(verdict == CIPHER_VERDICT_EXACT);
        CHECK(strcmp(dec, "6049382715928395061729") == 0);
        CHECK(cipher_stat(ctx, CIPHER_STAT_EXACT) == 1);
        CHECK(cipher_stat(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS) == 73);
        cipher_free(ctx);
    }
}

int main(void)
{
    test_shadow_layout();
    test_plaintext_overflow();
    test_noise_overflow();
    test_saturation();
    test_plain_always_exact();
    return check_report("test_diagnose");
}
