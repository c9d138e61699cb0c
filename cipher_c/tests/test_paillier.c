/* Paillier: key sizes, homomorphic add/sub/mul_int against int64, centred
 * decoding of negatives, unsupported ct x ct, bounds and verdicts. */
#include "check_gmp.h"

#define N_MAX 600

static void test_key(int bits)
{
    cipher_ctx *ctx = test_ctx("paillier", test_params(bits, 0, 0, 0.01, 1, 31,
                                                       CIPHER_EXPOSE_KEY));
    mpz_t p, q, N, N2, t, lambda, mu;
    mpz_inits(p, q, N, N2, t, lambda, mu, NULL);
    key_value(ctx, "p", 1, p);
    key_value(ctx, "q", 1, q);
    key_value(ctx, "lambda", 1, lambda);
    key_value(ctx, "mu", 1, mu);
    key_value(ctx, "N", 0, N);
    key_value(ctx, "N2", 0, N2);
    CHECK(mpz_sizeinbase(N, 2) == (size_t)bits);
    CHECK(mpz_sizeinbase(p, 2) == (size_t)bits / 2 && mpz_sizeinbase(q, 2) == (size_t)bits / 2);
    CHECK(mpz_probab_prime_p(p, 30) > 0 && mpz_probab_prime_p(q, 30) > 0);
    CHECK(mpz_cmp(p, q) != 0);
    mpz_mul(t, p, q);
    CHECK(mpz_cmp(t, N) == 0);
    mpz_mul(t, N, N);
    CHECK(mpz_cmp(t, N2) == 0);
    /* lambda = lcm(p-1, q-1) and mu lambda = 1 mod N */
    mpz_sub_ui(p, p, 1);
    mpz_sub_ui(q, q, 1);
    mpz_lcm(t, p, q);
    CHECK(mpz_cmp(t, lambda) == 0);
    mpz_mul(t, lambda, mu);
    mpz_mod(t, t, N);
    CHECK(mpz_cmp_ui(t, 1) == 0);
    CHECK(cipher_key_bits(ctx, "N") == bits);
    CHECK(cipher_key_bits(ctx, "N2") == (int)mpz_sizeinbase(N2, 2));
    CHECK(cipher_key_bits(ctx, "modulus") == (int)mpz_sizeinbase(N2, 2));
    CHECK(cipher_value_limbs(ctx) == ((int)mpz_sizeinbase(N2, 2) + 31) / 32);
    mpz_clears(p, q, N, N2, t, lambda, mu, NULL);
    cipher_free(ctx);
}

/* Textbook decryption from the exported lambda and mu, reading the
 * ciphertext limbs directly: m = L(c^lambda mod N^2) mu mod N, centred. */
static void textbook_decrypt(cipher_ctx *ctx, const int32_t *ct, mpz_t m)
{
    mpz_t N, N2, lambda, mu, c;
    mpz_inits(N, N2, lambda, mu, c, NULL);
    key_value(ctx, "N", 0, N);
    key_value(ctx, "N2", 0, N2);
    key_value(ctx, "lambda", 1, lambda);
    key_value(ctx, "mu", 1, mu);
    int V = cipher_value_limbs(ctx);
    uint32_t limbs[N_MAX];
    for (int i = 0; i < V; i++)
        limbs[i] = (uint32_t)ct[4 + i];
    mpz_import(c, (size_t)V, -1, sizeof limbs[0], 0, 0, limbs);
    mpz_powm(c, c, lambda, N2);
    mpz_sub_ui(c, c, 1);
    mpz_divexact(c, c, N);
    mpz_mul(c, c, mu);
    mpz_mod(m, c, N);
    mpz_fdiv_q_2exp(c, N, 1);
    if (mpz_cmp(m, c) > 0)
        mpz_sub(m, m, N);
    mpz_clears(N, N2, lambda, mu, c, NULL);
}

static long long dec_int(cipher_ctx *ctx, const int32_t *ct, int *scale, int *verdict)
{
    char buf[1024];
    CHECK_OK(ctx, cipher_decrypt_integer(ctx, ct, N_MAX, buf, sizeof buf, scale, verdict));
    return atoll(buf);
}

static void test_operations(void)
{
    cipher_ctx *ctx = test_ctx("paillier", test_params(256, 0, 0, 0.01, 1, 32,
                                                       CIPHER_DIAGNOSE | CIPHER_EXPOSE_KEY));
    unsigned caps = cipher_capabilities(ctx);
    CHECK((caps & CIPHER_CAP_ENCRYPTED) && (caps & CIPHER_CAP_ADD) && (caps & CIPHER_CAP_SUB) &&
          (caps & CIPHER_CAP_MUL_INT) && !(caps & CIPHER_CAP_MUL));
    int32_t a[N_MAX], b[N_MAX], r[N_MAX], r2[N_MAX];
    int scale = -1, verdict = -1;
    CHECK_OK(ctx, cipher_encrypt(ctx, 1.5, 1, a, N_MAX));   /* 150 */
    CHECK_OK(ctx, cipher_encrypt(ctx, -2.75, 1, b, N_MAX)); /* -275 */
    CHECK(dec_int(ctx, b, &scale, &verdict) == -275 && scale == 1);
    mpz_t tb;
    mpz_init(tb);
    textbook_decrypt(ctx, b, tb);
    CHECK(mpz_cmp_si(tb, -275) == 0);
    textbook_decrypt(ctx, a, tb);
    CHECK(mpz_cmp_si(tb, 150) == 0);
    CHECK(verdict == CIPHER_VERDICT_EXACT);
    CHECK_OK(ctx, cipher_add(ctx, a, b, r, N_MAX));
    CHECK(dec_int(ctx, r, NULL, NULL) == -125);
    CHECK_OK(ctx, cipher_sub(ctx, a, b, r, N_MAX));
    CHECK(dec_int(ctx, r, NULL, NULL) == 425);
    CHECK_OK(ctx, cipher_mul_int(ctx, b, -1000003, r, N_MAX));
    CHECK(dec_int(ctx, r, NULL, &verdict) == 275000825LL && verdict == CIPHER_VERDICT_EXACT);
    textbook_decrypt(ctx, r, tb);
    CHECK(mpz_cmp_si(tb, 275000825L) == 0);
    mpz_clear(tb);
    CHECK_OK(ctx, cipher_mul_int(ctx, a, 0, r, N_MAX));
    CHECK(dec_int(ctx, r, NULL, NULL) == 0);
    CHECK_OK(ctx, cipher_mul_int(ctx, a, INT64_MIN, r, N_MAX));
    char buf[256];
    CHECK_OK(ctx, cipher_decrypt_integer(ctx, r, N_MAX, buf, sizeof buf, NULL, &verdict));
    CHECK(strcmp(buf, "-1383505805528216371200") == 0 && verdict == CIPHER_VERDICT_EXACT);
    double x = 0;
    CHECK_OK(ctx, cipher_mul_int(ctx, a, 3, r, N_MAX));
    CHECK_OK(ctx, cipher_add(ctx, r, b, r, N_MAX));
    CHECK_OK(ctx, cipher_decrypt(ctx, r, N_MAX, &x, NULL));
    CHECK(x == 175 * 0.01);
    CHECK_FAILS(ctx, cipher_mul(ctx, a, b, r, N_MAX), CIPHER_E_UNSUPPORTED, "mul");
    CHECK_OK(ctx, cipher_encrypt(ctx, 1.0, 2, r2, N_MAX));
    CHECK_FAILS(ctx, cipher_add(ctx, a, r2, r, N_MAX), CIPHER_E_SCALE, "scale");

    /* two encryptions differ; plaintexts at N/2 overflow */
    CHECK_OK(ctx, cipher_encrypt(ctx, 1.5, 1, r, N_MAX));
    CHECK(memcmp(a, r, sizeof(int32_t) * (size_t)cipher_ct_limbs(ctx)) != 0);
    mpz_t N, m;
    mpz_inits(N, m, NULL);
    key_value(ctx, "N", 0, N);
    mpz_fdiv_q_2exp(m, N, 1); /* (N-1)/2: the largest that fits */
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, mpz_get_str(buf, 10, m), 0, r, N_MAX));
    CHECK(dec_int(ctx, r, NULL, &verdict) != 0 && verdict == CIPHER_VERDICT_EXACT);
    CHECK_OK(ctx, cipher_add(ctx, r, r, r, N_MAX)); /* N - 1 wraps to -1 */
    CHECK(dec_int(ctx, r, NULL, &verdict) == -1 && verdict == CIPHER_VERDICT_PLAINTEXT_OVERFLOW);
    CHECK(cipher_stat(ctx, CIPHER_STAT_PLAINTEXT_OVERFLOWS) == 1);
    CHECK(cipher_stat(ctx, CIPHER_STAT_NOISE_OVERFLOWS) == 0);
    /* value >= N^2 is rejected */
    int V = cipher_value_limbs(ctx);
    for (int i = 0; i < V; i++)
        r[4 + i] = -1;
    r[2] = V;
    CHECK_FAILS(ctx, cipher_decrypt(ctx, r, N_MAX, &x, NULL), CIPHER_E_RANGE, "modulus");
    mpz_clears(N, m, NULL);
    cipher_free(ctx);
}

static void test_params_and_seeds(void)
{
    char err[CIPHER_ERROR_BYTES];
    static const int bad[] = {32, 63, 65, 8192};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        cipher_ctx *ctx = NULL;
        cipher_params p = test_params(bad[i], 0, 0, 0.01, 1, 1, 0);
        CHECK(cipher_create(&ctx, "paillier", &p, err, sizeof err) == CIPHER_E_PARAM);
        CHECK(ctx == NULL && strstr(err, "lambda") != NULL);
    }
    int32_t a[N_MAX], b[N_MAX];
    cipher_ctx *c1 = test_ctx("paillier", test_params(128, 0, 0, 0.01, 1, 5, 0));
    cipher_ctx *c2 = test_ctx("paillier", test_params(128, 0, 0, 0.01, 1, 5, 0));
    int n = cipher_ct_limbs(c1);
    CHECK_OK(c1, cipher_encrypt(c1, -3.0, 0, a, N_MAX));
    CHECK_OK(c2, cipher_encrypt(c2, -3.0, 0, b, N_MAX));
    CHECK(memcmp(a, b, sizeof(int32_t) * (size_t)n) == 0);
    cipher_free(c2);
    c2 = test_ctx("paillier", test_params(128, 0, 0, 0.01, 1, 6, 0));
    CHECK_OK(c2, cipher_encrypt(c2, -3.0, 0, b, N_MAX));
    CHECK(memcmp(a + 4, b + 4, sizeof(int32_t) * (size_t)(n - 4)) != 0);
    CHECK_FAILS(c2, cipher_add(c2, a, b, b, N_MAX), CIPHER_E_HEADER, "fingerprint");
    cipher_free(c1);
    cipher_free(c2);
}

int main(void)
{
    test_key(2048);
    test_key(256);
    test_key(64);
    test_operations();
    test_params_and_seeds();
    return check_report("test_paillier");
}
