/* Encoding and the homomorphic operations of plain and dyer against integer
 * arithmetic done here in int64 (the reference). */
#include <math.h>

#include "check.h"

#define N_MAX 400

/* Decrypt ct and compare with the expected integer m at scale k. */
static void expect_plain(cipher_ctx *ctx, const int32_t *ct, long long m, int k)
{
    char buf[64], want[64];
    int scale = -1, verdict = -1;
    CHECK_OK(ctx, cipher_decrypt_integer(ctx, ct, N_MAX, buf, sizeof buf, &scale, &verdict));
    snprintf(want, sizeof want, "%lld", m);
    if (strcmp(buf, want) != 0) {
        fprintf(stderr, "%s: decrypted %s, expected %s\n", cipher_scheme_name(ctx), buf, want);
        check_failures++;
    }
    CHECK(scale == k);
    double x = NAN;
    CHECK_OK(ctx, cipher_decrypt(ctx, ct, N_MAX, &x, NULL));
    CHECK(x == (double)m * pow(cipher_resolution(ctx), k));
}

static void test_encoding(const char *backend, cipher_params p)
{
    static const double xs[] = {0.0, 1.25, -1.25, 3.14159, -2.0, 100.0, -0.001};
    cipher_ctx *ctx = test_ctx(backend, p);
    int32_t ct[N_MAX];
    for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++)
        for (int k = 0; k <= 3; k++) {
            CHECK_OK(ctx, cipher_encrypt(ctx, xs[i], k, ct, N_MAX));
            expect_plain(ctx, ct, llround(xs[i] / pow(p.resolution, k)), k);
        }
    /* ties round away from zero: 0.25 / 0.5 = 0.5 exactly */
    CHECK_OK(ctx, cipher_restart(ctx, 0.5));
    CHECK_OK(ctx, cipher_encrypt(ctx, 0.25, 1, ct, N_MAX));
    expect_plain(ctx, ct, 1, 1);
    CHECK_OK(ctx, cipher_encrypt(ctx, -0.25, 1, ct, N_MAX));
    expect_plain(ctx, ct, -1, 1);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-123456789", 2, ct, N_MAX));
    expect_plain(ctx, ct, -123456789, 2);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "+42", 0, ct, N_MAX));
    expect_plain(ctx, ct, 42, 0);

    CHECK_FAILS(ctx, cipher_encrypt(ctx, NAN, 1, ct, N_MAX), CIPHER_E_RANGE, "x");
    CHECK_FAILS(ctx, cipher_encrypt(ctx, INFINITY, 1, ct, N_MAX), CIPHER_E_RANGE, "x");
    CHECK_FAILS(ctx, cipher_encrypt(ctx, 1.0, -1, ct, N_MAX), CIPHER_E_PARAM, "scale");
    CHECK_FAILS(ctx, cipher_encrypt_integer(ctx, "12a", 0, ct, N_MAX), CIPHER_E_PARAM, "m");
    CHECK_FAILS(ctx, cipher_encrypt_integer(ctx, "-", 0, ct, N_MAX), CIPHER_E_PARAM, "m");
    CHECK_FAILS(ctx, cipher_encrypt(ctx, 1.0, 1, ct, 4), CIPHER_E_BUFFER, "n = 4");
    char small[2];
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-1234", 0, ct, N_MAX));
    CHECK_FAILS(ctx, cipher_decrypt_integer(ctx, ct, N_MAX, small, sizeof small, NULL, NULL),
                CIPHER_E_BUFFER, "buflen");
    cipher_free(ctx);
}

static void test_operations(const char *backend, cipher_params p)
{
    cipher_ctx *ctx = test_ctx(backend, p);
    int32_t a[N_MAX], b[N_MAX], c[N_MAX], r[N_MAX];
    CHECK_OK(ctx, cipher_encrypt(ctx, 1.5, 1, a, N_MAX));   /* 150 */
    CHECK_OK(ctx, cipher_encrypt(ctx, -0.25, 1, b, N_MAX)); /* -25 */
    CHECK_OK(ctx, cipher_encrypt(ctx, 0.07, 2, c, N_MAX));  /* 700 */
    CHECK_OK(ctx, cipher_add(ctx, a, b, r, N_MAX));
    expect_plain(ctx, r, 125, 1);
    CHECK_OK(ctx, cipher_sub(ctx, a, b, r, N_MAX));
    expect_plain(ctx, r, 175, 1);
    CHECK_OK(ctx, cipher_sub(ctx, b, a, r, N_MAX));
    expect_plain(ctx, r, -175, 1);
    CHECK_OK(ctx, cipher_mul(ctx, a, b, r, N_MAX));
    expect_plain(ctx, r, -3750, 2);
    CHECK_OK(ctx, cipher_add(ctx, r, c, r, N_MAX)); /* out aliases a */
    expect_plain(ctx, r, -3050, 2);
    CHECK_OK(ctx, cipher_mul_int(ctx, a, -3, r, N_MAX));
    expect_plain(ctx, r, -450, 1);
    CHECK_OK(ctx, cipher_mul_int(ctx, b, 0, r, N_MAX));
    expect_plain(ctx, r, 0, 1);
    CHECK_OK(ctx, cipher_mul(ctx, a, a, a, N_MAX)); /* out aliases both */
    expect_plain(ctx, a, 22500, 2);
    CHECK_FAILS(ctx, cipher_add(ctx, a, b, r, N_MAX), CIPHER_E_SCALE, "scale");
    CHECK_FAILS(ctx, cipher_sub(ctx, b, c, r, N_MAX), CIPHER_E_SCALE, "scale 2");

    /* a small polynomial of many inputs against int64 */
    unsigned long long lcg = 12345;
    for (int trial = 0; trial < 40; trial++) {
        long long m[4];
        int32_t e[4][N_MAX];
        for (int i = 0; i < 4; i++) {
            lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
            m[i] = (long long)((lcg >> 33) % 2001) - 1000;
            char dec[24];
            snprintf(dec, sizeof dec, "%lld", m[i]);
            CHECK_OK(ctx, cipher_encrypt_integer(ctx, dec, 1, e[i], N_MAX));
        }
        /* m0*m1 + m2*m3 - 7*m0*m0 + m1*m2 */
        CHECK_OK(ctx, cipher_mul(ctx, e[0], e[1], r, N_MAX));
        CHECK_OK(ctx, cipher_mul(ctx, e[2], e[3], c, N_MAX));
        CHECK_OK(ctx, cipher_add(ctx, r, c, r, N_MAX));
        CHECK_OK(ctx, cipher_mul(ctx, e[0], e[0], c, N_MAX));
        CHECK_OK(ctx, cipher_mul_int(ctx, c, 7, c, N_MAX));
        CHECK_OK(ctx, cipher_sub(ctx, r, c, r, N_MAX));
        CHECK_OK(ctx, cipher_mul(ctx, e[1], e[2], c, N_MAX));
        CHECK_OK(ctx, cipher_add(ctx, r, c, r, N_MAX));
        expect_plain(ctx, r, m[0] * m[1] + m[2] * m[3] - 7 * m[0] * m[0] + m[1] * m[2], 2);
    }
    CHECK(cipher_stat(ctx, CIPHER_STAT_ENCRYPTIONS) == 3 + 160);
    CHECK(cipher_stat(ctx, CIPHER_STAT_MULTIPLICATIONS) == 2 + 160);
    CHECK(cipher_stat(ctx, CIPHER_STAT_INT_MULTIPLICATIONS) == 2 + 40);
    CHECK(cipher_stat(ctx, CIPHER_STAT_ADDITIONS) == 4 + 120);
    CHECK(cipher_stat(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS) > 0);
    CHECK(cipher_stat(ctx, CIPHER_STAT_COUNT) == -1);
    cipher_stats_reset(ctx);
    CHECK(cipher_stat(ctx, CIPHER_STAT_ENCRYPTIONS) == 0);
    cipher_free(ctx);
}

static void test_plain_capacity(void)
{
    cipher_ctx *ctx = test_ctx("plain", test_params(0, 0, 0, 0.01, 0, 0, 0));
    int32_t a[N_MAX], r[N_MAX];
    char big[1300];
    /* 10^1234 - 1 > 2^4096: a 1234-digit number of 9s exceeds 4096 bits */
    memset(big, '9', 1234);
    big[1234] = '\0';
    CHECK_FAILS(ctx, cipher_encrypt_integer(ctx, big, 0, a, N_MAX), CIPHER_E_RANGE, "capacity");
    memset(big, '9', 700); /* ~2326 bits: fits, but its square does not */
    big[700] = '\0';
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, big, 0, a, N_MAX));
    CHECK_FAILS(ctx, cipher_mul(ctx, a, a, r, N_MAX), CIPHER_E_RANGE, "capacity");
    char back[1300];
    CHECK_OK(ctx, cipher_decrypt_integer(ctx, a, N_MAX, back, sizeof back, NULL, NULL));
    CHECK(strcmp(back, big) == 0);
    /* about 2^2325 has no double: an error naming the bound, x and verdict untouched */
    int verdict = -1;
    double x = 42.0;
    CHECK_FAILS(ctx, cipher_decrypt(ctx, a, N_MAX, &x, &verdict), CIPHER_E_RANGE, "beyond");
    CHECK(verdict == -1 && x == 42.0);

    /* cipher_decimal_bytes holds the longest decimal: -(2^4096 - 1), whose
     * digits are computed here by schoolbook doubling */
    int len = cipher_decimal_bytes(ctx);
    char *dec = malloc((size_t)len);
    char *neg = malloc((size_t)len);
    static unsigned char digits[1300];
    int nd = 1;
    digits[0] = 1;
    for (int i = 0; i < 4096; i++) {
        int carry = 0;
        for (int d = 0; d < nd; d++) {
            int v = digits[d] * 2 + carry;
            digits[d] = (unsigned char)(v % 10);
            carry = v / 10;
        }
        if (carry)
            digits[nd++] = (unsigned char)carry;
    }
    digits[0] -= 1; /* 2^4096 ends in 6: no borrow */
    CHECK(nd + 2 <= len);
    neg[0] = '-';
    for (int d = 0; d < nd; d++)
        neg[1 + d] = (char)('0' + digits[nd - 1 - d]);
    neg[1 + nd] = '\0';
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, neg, 0, a, N_MAX));
    CHECK_OK(ctx, cipher_decrypt_integer(ctx, a, N_MAX, dec, (size_t)len, NULL, NULL));
    CHECK(strcmp(dec, neg) == 0);
    CHECK_FAILS(ctx, cipher_add(ctx, a, a, r, N_MAX), CIPHER_E_RANGE, "capacity");
    free(dec);
    free(neg);
    cipher_free(ctx);
}

/* Scales where pow(resolution, k) is no normal double: the values stay right
 * (200^150 * 0.005^150 is 1 to about 3e-15, 0.005 being a little above 1/200
 * as a double), and a value beyond the double range is an error, not 0/inf. */
static void test_large_scales(void)
{
    cipher_ctx *ctx = test_ctx("plain", test_params(0, 0, 0, 0.005, 0, 0, 0));
    int32_t a[N_MAX], x[N_MAX];
    double y = 0.0;
    int verdict = -1;
    CHECK_OK(ctx, cipher_encrypt(ctx, 1.0, 1, a, N_MAX)); /* m = 200 */
    memcpy(x, a, sizeof x);
    for (int i = 1; i < 150; i++)
        CHECK_OK(ctx, cipher_mul(ctx, x, a, x, N_MAX));
    CHECK(x[1] == 150);
    CHECK_OK(ctx, cipher_decrypt(ctx, x, N_MAX, &y, NULL));
    CHECK(fabs(y - 1.0) < 1e-14);
    CHECK_OK(ctx, cipher_encrypt(ctx, -2.0, 150, x, N_MAX)); /* m about -2 * 200^150 */
    CHECK_OK(ctx, cipher_decrypt(ctx, x, N_MAX, &y, NULL));
    CHECK(fabs(y + 2.0) < 1e-14);
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "1", 150, x, N_MAX)); /* about 7e-346 */
    y = 42.0;
    CHECK_FAILS(ctx, cipher_decrypt(ctx, x, N_MAX, &y, &verdict), CIPHER_E_RANGE, "below");
    CHECK(y == 42.0 && verdict == -1);
    CHECK_FAILS(ctx, cipher_encrypt(ctx, 1.0, CIPHER_MAX_SCALE, x, N_MAX), CIPHER_E_RANGE,
                "resolution");
    CHECK_OK(ctx, cipher_restart(ctx, 1e10));
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "1", 31, x, N_MAX)); /* 1e310 */
    CHECK_FAILS(ctx, cipher_decrypt(ctx, x, N_MAX, &y, NULL), CIPHER_E_RANGE, "beyond");
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "0", 200, x, N_MAX));
    CHECK_OK(ctx, cipher_decrypt(ctx, x, N_MAX, &y, NULL));
    CHECK(y == 0.0);
    cipher_free(ctx);
}

/* Bytes round trip (cipher_ct_serialize/deserialize): the same plaintext, shadow and scale back;
 * the byte count is the used wire length; short buffers, odd lengths and trailing garbage fail. */
static void test_bytes(const char *backend, cipher_params p)
{
    cipher_ctx *ctx = test_ctx(backend, p);
    int32_t ct[N_MAX], back[N_MAX];
    uint8_t bytes[4 * N_MAX];
    size_t len = 0;
    CHECK(cipher_ct_max_bytes(ctx) == 4u * (size_t)cipher_ct_limbs(ctx));
    CHECK_OK(ctx, cipher_encrypt_integer(ctx, "-4242", 2, ct, N_MAX));
    CHECK_OK(ctx, cipher_ct_serialize(ctx, ct, N_MAX, bytes, sizeof bytes, &len));
    CHECK(len % 4 == 0 && len >= 4u * (CIPHER_HEADER_LIMBS + 1) && len <= cipher_ct_max_bytes(ctx));
    CHECK(bytes[0] == (uint8_t)cipher_scheme_tag(ctx) && bytes[3] == (CIPHER_MAGIC >> 8));
    CHECK_OK(ctx, cipher_ct_deserialize(ctx, bytes, len, back, N_MAX));
    expect_plain(ctx, back, -4242, 2);
    CHECK(memcmp(back, ct, sizeof(int32_t) * (size_t)cipher_ct_limbs(ctx)) == 0);
    CHECK_FAILS(ctx, cipher_ct_serialize(ctx, ct, N_MAX, bytes, len - 4, &len), CIPHER_E_BUFFER, "buflen");
    CHECK_FAILS(ctx, cipher_ct_deserialize(ctx, bytes, len - 1, back, N_MAX), CIPHER_E_HEADER, "length");
    memset(bytes + len, 0, 4);
    bytes[len] = 1;
    CHECK_FAILS(ctx, cipher_ct_deserialize(ctx, bytes, len + 4, back, N_MAX), CIPHER_E_HEADER, "nonzero");
    cipher_free(ctx);
}

int main(void)
{
    cipher_params plain = test_params(0, 0, 0, 0.01, 0, 0, 0);
    cipher_params dyer = test_params(256, 1, 36, 0.01, 1, 7, 0);
    /* OS-entropy keys, so the polynomial's noise (4 products of ~2 nu-bit noisy
     * integers, times 7) must stay below p/2 for every key: at lambda = 128,
     * nu = 31 it reached 2^127 in about 3 % of runs */
    cipher_params dyer_diag = test_params(256, 1, 36, 0.01, 0, 0, CIPHER_DIAGNOSE);
    test_encoding("plain", plain);
    test_encoding("dyer", dyer);
    test_operations("plain", plain);
    test_operations("dyer", dyer);
    test_operations("dyer", dyer_diag);
    test_plain_capacity();
    test_large_scales();
    test_bytes("plain", plain);
    test_bytes("dyer", dyer);
    test_bytes("dyer", dyer_diag);
    return check_report("test_ops");
}
