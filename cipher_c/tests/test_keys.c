/* Key generation: exact sizes, probable primes, N = p q, seeded
 * reproducibility pinned by a golden value, parameter validation. */
#include "check_gmp.h"

static void test_dyer_key(int lambda, int rho, int rho_prime, uint64_t seed)
{
    cipher_ctx *ctx = test_ctx("dyer", test_params(lambda, rho, rho_prime, 0.01, 1, seed,
                                                   CIPHER_EXPOSE_KEY));
    int nu = rho_prime - rho, eta = lambda * lambda / rho_prime - lambda;
    mpz_t p, kappa, q, N, pq;
    mpz_inits(p, kappa, q, N, pq, NULL);
    key_value(ctx, "p", 1, p);
    key_value(ctx, "kappa", 1, kappa);
    key_value(ctx, "q", 1, q);
    key_value(ctx, "N", 0, N);
    CHECK(mpz_sizeinbase(p, 2) == (size_t)lambda);
    CHECK(mpz_sizeinbase(kappa, 2) == (size_t)nu);
    CHECK(mpz_sizeinbase(q, 2) == (size_t)eta);
    CHECK(mpz_probab_prime_p(p, 30) > 0);
    CHECK(mpz_probab_prime_p(kappa, 30) > 0);
    CHECK(mpz_probab_prime_p(q, 30) > 0);
    CHECK(mpz_cmp(p, q) != 0);
    mpz_mul(pq, p, q);
    CHECK(mpz_cmp(pq, N) == 0);
    CHECK(cipher_key_bits(ctx, "p") == lambda);
    CHECK(cipher_key_bits(ctx, "kappa") == nu);
    CHECK(cipher_key_bits(ctx, "q") == eta);
    CHECK(cipher_key_bits(ctx, "N") == (int)mpz_sizeinbase(N, 2));
    CHECK(cipher_key_bits(ctx, "modulus") == (int)mpz_sizeinbase(N, 2));
    CHECK(cipher_key_bits(ctx, "nonsense") == -1);
    int V = ((int)mpz_sizeinbase(N, 2) + 31) / 32;
    CHECK(cipher_value_limbs(ctx) == V);
    CHECK(cipher_ct_limbs(ctx) == CIPHER_HEADER_LIMBS + 1 + 2 * V);
    CHECK(cipher_decimal_bytes(ctx) >= (int)mpz_sizeinbase(N, 10) + 2);
    CHECK(strcmp(cipher_scheme_name(ctx), "dyer") == 0);
    CHECK(cipher_capabilities(ctx) & CIPHER_CAP_ENCRYPTED);
    CHECK(cipher_capabilities(ctx) & CIPHER_CAP_MUL);
    mpz_clears(p, kappa, q, N, pq, NULL);
    cipher_free(ctx);
}

/* First ciphertext of `x` from a fresh context, into ct (n limbs). */
static void first_ct(const char *backend, cipher_params p, double x, int32_t *ct, int n,
                     char *N, size_t Nlen)
{
    cipher_ctx *ctx = test_ctx(backend, p);
    CHECK(cipher_ct_limbs(ctx) <= n);
    memset(ct, 0, sizeof(int32_t) * (size_t)n);
    CHECK_OK(ctx, cipher_encrypt(ctx, x, 1, ct, n));
    CHECK_OK(ctx, cipher_public_export(ctx, "N", N, Nlen));
    cipher_free(ctx);
}

static void test_seeds(void)
{
    enum { n = 200 };
    int32_t a[n], b[n], c[n], d[n];
    char Na[1024], Nb[1024], Nc[1024], Nd[1024];
    cipher_params p1 = test_params(128, 1, 32, 0.01, 1, 1, 0);
    cipher_params p2 = test_params(128, 1, 32, 0.01, 1, 2, 0);
    cipher_params os = test_params(128, 1, 32, 0.01, 0, 0, 0);
    first_ct("dyer", p1, 1.5, a, n, Na, sizeof Na);
    first_ct("dyer", p1, 1.5, b, n, Nb, sizeof Nb);
    first_ct("dyer", p2, 1.5, c, n, Nc, sizeof Nc);
    CHECK(strcmp(Na, Nb) == 0);
    CHECK(memcmp(a, b, sizeof a) == 0);
    CHECK(strcmp(Na, Nc) != 0);
    CHECK(memcmp(a + 4, c + 4, 16 * sizeof(int32_t)) != 0);
    first_ct("dyer", os, 1.5, c, n, Nc, sizeof Nc);
    first_ct("dyer", os, 1.5, d, n, Nd, sizeof Nd);
    CHECK(strcmp(Nc, Nd) != 0);

    /* same context: two encryptions of one value differ, and decrypt alike */
    cipher_ctx *ctx = test_ctx("dyer", p1);
    int nl = cipher_ct_limbs(ctx);
    CHECK_OK(ctx, cipher_encrypt(ctx, 1.5, 1, c, n));
    CHECK_OK(ctx, cipher_encrypt(ctx, 1.5, 1, d, n));
    CHECK(memcmp(c, a, sizeof(int32_t) * (size_t)nl) == 0);
    CHECK(memcmp(c + 4, d + 4, sizeof(int32_t) * (size_t)(nl - 4)) != 0);
    double x = 0, y = 0;
    CHECK_OK(ctx, cipher_decrypt(ctx, c, n, &x, NULL));
    CHECK_OK(ctx, cipher_decrypt(ctx, d, n, &y, NULL));
    CHECK(x == 1.5 && y == 1.5);

    /* restart rewinds the noise stream and clears the statistics */
    CHECK(cipher_stat(ctx, CIPHER_STAT_ENCRYPTIONS) == 2);
    CHECK_OK(ctx, cipher_restart(ctx, 0.01));
    CHECK(cipher_stat(ctx, CIPHER_STAT_ENCRYPTIONS) == 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_DECRYPTIONS) == 0);
    CHECK_OK(ctx, cipher_encrypt(ctx, 1.5, 1, d, n));
    CHECK(memcmp(d, a, sizeof(int32_t) * (size_t)nl) == 0);
    CHECK_FAILS(ctx, cipher_restart(ctx, -1.0), CIPHER_E_PARAM, "resolution");
    cipher_free(ctx);
}

/* Golden values for seed 1, (lambda, rho, rho') = (64, 1, 20): they pin the
 * seeded stream (ChaCha20 keyed by BLAKE2b of label and seed) and the order
 * in which key generation and encryption draw from it. */
#define GOLDEN_KAPPA "328481"
#define GOLDEN_P "12755853300820833913"
#define GOLDEN_CT4 1772862790
#define GOLDEN_CT5 2122341528
#define GOLDEN_CT6 (-1433861583)
static void test_golden(void)
{
    cipher_ctx *ctx = test_ctx("dyer", test_params(64, 1, 20, 0.5, 1, 1, CIPHER_EXPOSE_KEY));
    char buf[256];
    CHECK_OK(ctx, cipher_secret_export(ctx, "kappa", buf, sizeof buf));
    printf("golden kappa %s\n", buf);
    CHECK(strcmp(buf, GOLDEN_KAPPA) == 0);
    CHECK_OK(ctx, cipher_secret_export(ctx, "p", buf, sizeof buf));
    printf("golden p %s\n", buf);
    CHECK(strcmp(buf, GOLDEN_P) == 0);
    int32_t ct[64];
    CHECK_OK(ctx, cipher_encrypt(ctx, 3.0, 1, ct, 64));
    printf("golden ct[4..6] %d %d %d\n", ct[4], ct[5], ct[6]);
    CHECK(ct[4] == GOLDEN_CT4 && ct[5] == GOLDEN_CT5 && ct[6] == GOLDEN_CT6);
    cipher_free(ctx);
}

/* The smallest moduli (nu = eta = 2 at lambda=16, rho=12, rho'=14): every
 * generated prime is odd, so kappa = q = 3, never 2, and the centred
 * decoding is symmetric: +-1 decrypt exactly, 2 = |m| >= kappa/2 overflows
 * to 2 - 3 = -1. An even kappa = 2 would report m = 1 exact. */
static void test_smallest_key(void)
{
    for (uint64_t seed = 1; seed <= 12; seed++) {
        cipher_ctx *ctx = test_ctx("dyer", test_params(16, 12, 14, 1.0, 1, seed,
                                                       CIPHER_EXPOSE_KEY | CIPHER_DIAGNOSE));
        char buf[64];
        CHECK_OK(ctx, cipher_secret_export(ctx, "kappa", buf, sizeof buf));
        CHECK(strcmp(buf, "3") == 0);
        CHECK_OK(ctx, cipher_secret_export(ctx, "q", buf, sizeof buf));
        CHECK(strcmp(buf, "3") == 0);
        static const char *const ms[] = {"1", "-1", "0", "2"};
        static const char *const want[] = {"1", "-1", "0", "-1"};
        static const int verdicts[] = {CIPHER_VERDICT_EXACT, CIPHER_VERDICT_EXACT,
                                       CIPHER_VERDICT_EXACT, CIPHER_VERDICT_PLAINTEXT_OVERFLOW};
        int32_t ct[64];
        for (int i = 0; i < 4; i++) {
            int v = -1;
            CHECK_OK(ctx, cipher_encrypt_integer(ctx, ms[i], 0, ct, 64));
            CHECK_OK(ctx, cipher_decrypt_integer(ctx, ct, 64, buf, sizeof buf, NULL, &v));
            CHECK(strcmp(buf, want[i]) == 0);
            CHECK(v == verdicts[i]);
        }
        cipher_free(ctx);
    }
}

static void expect_param_error(const char *backend, cipher_params p, const char *word)
{
    cipher_ctx *ctx = (cipher_ctx *)1;
    char err[CIPHER_ERROR_BYTES] = "";
    int rc = cipher_create(&ctx, backend, &p, err, sizeof err);
    CHECK(rc == CIPHER_E_PARAM);
    CHECK(ctx == NULL);
    if (!strstr(err, word)) {
        fprintf(stderr, "message '%s' does not name '%s'\n", err, word);
        check_failures++;
    }
}

static void test_bad_params(void)
{
    expect_param_error("dyer", test_params(128, 31, 32, 0.01, 1, 1, 0), "nu");
    expect_param_error("dyer", test_params(16, 1, 15, 0.01, 1, 1, 0), "eta");
    expect_param_error("dyer", test_params(8, 1, 4, 0.01, 1, 1, 0), "lambda");
    expect_param_error("dyer", test_params(128, 1, 128, 0.01, 1, 1, 0), "rho'");
    expect_param_error("dyer", test_params(128, 1, 0, 0.01, 1, 1, 0), "rho'");
    expect_param_error("dyer", test_params(128, -1, 32, 0.01, 1, 1, 0), "rho");
    expect_param_error("dyer", test_params(1024, 1, 3, 0.01, 1, 1, 0), "eta");
    expect_param_error("dyer", test_params(128, 1, 32, 0.0, 1, 1, 0), "resolution");
    expect_param_error("dyer", test_params(128, 1, 32, -0.5, 1, 1, 0), "resolution");
    expect_param_error("plain", test_params(0, 0, 0, 0.0 / 0.0, 0, 0, 0), "resolution");
    expect_param_error("plain", test_params(0, 0, 0, 0.1, 0, 0, 0x80), "flags");

    cipher_ctx *ctx = test_ctx("dyer", test_params(64, 1, 20, 0.01, 1, 1, 0));
    char buf[256];
    CHECK_FAILS(ctx, cipher_secret_export(ctx, "p", buf, sizeof buf), CIPHER_E_STATE,
                "EXPOSE_KEY");
    CHECK_FAILS(ctx, cipher_public_export(ctx, "p", buf, sizeof buf), CIPHER_E_PARAM, "'p'");
    CHECK_FAILS(ctx, cipher_public_export(ctx, "N", buf, 3), CIPHER_E_BUFFER, "buflen");
    cipher_free(ctx);
}

static void test_plain_sizes(void)
{
    cipher_ctx *ctx = test_ctx("plain", test_params(0, 0, 0, 0.01, 0, 0, 0));
    CHECK(cipher_key_bits(ctx, "modulus") == CIPHER_PLAIN_CAPACITY_BITS);
    CHECK(cipher_value_limbs(ctx) == CIPHER_PLAIN_CAPACITY_BITS / 32);
    CHECK(!(cipher_capabilities(ctx) & CIPHER_CAP_ENCRYPTED));
    CHECK(cipher_capabilities(ctx) & CIPHER_CAP_MUL);
    CHECK(cipher_scheme_tag(ctx) == 1);
    cipher_free(ctx);
}

int main(void)
{
    test_dyer_key(128, 1, 32, 11);
    test_dyer_key(256, 1, 36, 12);
    test_dyer_key(64, 1, 20, 13);
    test_dyer_key(32, 2, 8, 14);
    test_seeds();
    test_golden();
    test_smallest_key();
    test_bad_params();
    test_plain_sizes();
    return check_report("test_keys");
}
