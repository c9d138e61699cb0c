/* A bounded fuzz of ciphertext parsing, run under AddressSanitizer + UBSan by
 * scripts/test.sh: byte-level random and mutated limb arrays of random lengths
 * (each in a heap block of exactly its length, so any read past it is caught),
 * through every entry point that parses a ciphertext, for each backend. Every
 * call must return CIPHER_OK or a documented negative code, with a message on
 * failure; a fixed number of trials keeps it bounded (no time limit needed). */
#include "check.h"

#define TRIALS 4000

static unsigned long long state = 0x9E3779B97F4A7C15ULL;

static unsigned next(void)
{
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return (unsigned)(state >> 11);
}

static int known(int rc) { return rc <= CIPHER_OK && rc >= CIPHER_E_STATE; }

/* A candidate ciphertext of len limbs: a valid one mutated, or noise. */
static int32_t *candidate(cipher_ctx *ctx, int n, int len)
{
    int32_t *ct = malloc(sizeof(int32_t) * (size_t)(len > 0 ? len : 1));
    int32_t *valid = malloc(sizeof(int32_t) * (size_t)n);
    CHECK_OK(ctx, cipher_encrypt(ctx, (double)(int)(next() % 200) - 100.0, 1 + (int)(next() % 2), valid, n));
    for (int i = 0; i < len; i++)
        ct[i] = i < n ? valid[i] : (int32_t)next();
    int flips = (int)(next() % 4);
    for (int k = 0; k < flips && len > 0; k++) {
        int at = (int)(next() % (unsigned)(next() % 2 ? (len < 4 ? len : 4) : len));
        switch (next() % 4) {
        case 0: ct[at] = (int32_t)next(); break;
        case 1: ct[at] ^= (int32_t)(1u << (next() % 32)); break;
        case 2: ct[at] = (int32_t)0x80000000u; break;
        default: ct[at] = -1; break;
        }
    }
    free(valid);
    return ct;
}

static void fuzz(const char *backend, cipher_params p)
{
    cipher_ctx *ctx = test_ctx(backend, p);
    int n = cipher_ct_limbs(ctx);
    int rejected = 0;
    for (int trial = 0; trial < TRIALS; trial++) {
        int len = trial % 5 == 0 ? (int)(next() % (unsigned)(n + 8)) : n;
        int32_t *a = candidate(ctx, n, len);
        int32_t *b = candidate(ctx, n, n);
        int32_t *out = malloc(sizeof(int32_t) * (size_t)(len > 0 ? len : 1));
        double x = 0;
        int verdict = 0, scale = 0;
        char buf[64]; /* often too small for a wide plaintext: CIPHER_E_BUFFER, not an overrun */
        size_t blen = 1 + next() % sizeof buf;
        int rcs[] = {
            cipher_decrypt(ctx, a, len, &x, &verdict),
            cipher_decrypt_integer(ctx, a, len, buf, blen, &scale, &verdict),
            cipher_add(ctx, a, b, out, len),
            cipher_sub(ctx, b, a, out, len),
            (cipher_capabilities(ctx) & CIPHER_CAP_MUL) ? cipher_mul(ctx, a, b, out, len) : CIPHER_OK,
            cipher_mul_int(ctx, a, (int64_t)(int)next(), out, len),
        };
        for (size_t i = 0; i < sizeof rcs / sizeof rcs[0]; i++) {
            CHECK(known(rcs[i]));
            if (rcs[i] < 0)
                CHECK(cipher_last_error(ctx)[0] != '\0');
        }
        rejected += rcs[0] != CIPHER_OK;
        free(a);
        free(b);
        free(out);
    }
    CHECK(rejected > TRIALS / 10); /* the mutations do reach the checks */
    cipher_free(ctx);
}

int main(void)
{
    fuzz("dyer", test_params(128, 1, 32, 0.01, 1, 7, CIPHER_DIAGNOSE));
    fuzz("dyer", test_params(64, 1, 16, 0.01, 1, 8, 0));
    fuzz("paillier", test_params(256, 0, 0, 0.01, 1, 9, 0));
    fuzz("plain", test_params(0, 0, 0, 0.01, 1, 10, 0));
    return check_report("test_fuzz");
}
