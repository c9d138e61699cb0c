/* paillier.c - Paillier's additively homomorphic scheme over GMP, with
 * g = N + 1: Enc(m) = (1 + m N) r^N mod N^2; add = product mod N^2;
 * sub through the inverse; mul_int = c^v mod N^2; decryption centred so
 * negatives decode. ct x ct is not possible (CIPHER_E_UNSUPPORTED). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cipher_backend.h"

#define PAILLIER_MIN_BITS 64
#define PAILLIER_MAX_BITS 4096

typedef struct paillier {
    const cipher_services *svc;
    mpz_t p, q, N, N2, lambda, mu, half_N;
    mpz_t r, t; /* scratch */
} paillier;

static void paillier_destroy(void *state)
{
    paillier *k = state;
    if (!k)
        return;
    mpz_clears(k->p, k->q, k->N, k->N2, k->lambda, k->mu, k->half_N, k->r, k->t, NULL);
    free(k);
}

/* Two distinct primes of lambda/2 bits whose product has exactly lambda bits
 * and gcd(N, (p-1)(q-1)) = 1; lambda = lcm(p-1, q-1), mu = lambda^-1 mod N. */
static int paillier_keygen(paillier *k, int bits, cipher_rng *rng)
{
    for (int attempt = 0; attempt < 100; attempt++) {
        int rc = k->svc->random_prime(rng, k->p, bits / 2);
        if (rc == CIPHER_OK)
            rc = k->svc->random_prime(rng, k->q, bits / 2);
        if (rc != CIPHER_OK)
            return rc;
        if (mpz_cmp(k->p, k->q) == 0)
            continue;
        mpz_mul(k->N, k->p, k->q);
        if (mpz_sizeinbase(k->N, 2) != (size_t)bits)
            continue;
        mpz_sub_ui(k->r, k->p, 1);
        mpz_sub_ui(k->t, k->q, 1);
        mpz_lcm(k->lambda, k->r, k->t);
        mpz_mul(k->r, k->r, k->t);
        mpz_gcd(k->t, k->N, k->r);
        if (mpz_cmp_ui(k->t, 1) != 0)
            continue;
        if (!mpz_invert(k->mu, k->lambda, k->N))
            continue;
        mpz_mul(k->N2, k->N, k->N);
        mpz_fdiv_q_2exp(k->half_N, k->N, 1);
        return CIPHER_OK;
    }
    return CIPHER_E_RANDOM;
}

static int paillier_create(void **state, const cipher_params *params, const cipher_services *svc,
                           cipher_rng *key_rng, char *err, size_t errlen)
{
    int bits = params->lambda;
    if (bits < PAILLIER_MIN_BITS || bits > PAILLIER_MAX_BITS || bits % 2) {
        snprintf(err, errlen, "lambda = %d (bits of N) must be even and in [%d, %d]", bits,
                 PAILLIER_MIN_BITS, PAILLIER_MAX_BITS);
        return CIPHER_E_PARAM;
    }
    paillier *k = calloc(1, sizeof *k);
    if (!k)
        return CIPHER_E_NOMEM;
    mpz_inits(k->p, k->q, k->N, k->N2, k->lambda, k->mu, k->half_N, k->r, k->t, NULL);
    k->svc = svc;
    int rc = paillier_keygen(k, bits, key_rng);
    if (rc != CIPHER_OK) {
        snprintf(err, errlen, "key generation failed");
        paillier_destroy(k);
        return rc;
    }
    *state = k;
    return CIPHER_OK;
}

static mpz_srcptr paillier_modulus(void *state) { return ((paillier *)state)->N2; }
static mpz_srcptr paillier_plaintext_modulus(void *state) { return ((paillier *)state)->N; }

static int paillier_encrypt(void *state, mpz_ptr c, mpz_srcptr m, cipher_rng *noise_rng)
{
    paillier *k = state;
    /* r uniform in Z*_N */
    do {
        int rc = k->svc->random_below(noise_rng, k->r, k->N);
        if (rc != CIPHER_OK)
            return rc;
        mpz_gcd(k->t, k->r, k->N);
    } while (mpz_sgn(k->r) == 0 || mpz_cmp_ui(k->t, 1) != 0);
    mpz_powm(k->r, k->r, k->N, k->N2);
    mpz_mod(k->t, m, k->N);
    mpz_mul(k->t, k->t, k->N);
    mpz_add_ui(k->t, k->t, 1); /* (1 + m N) < N^2 */
    mpz_mul(k->t, k->t, k->r);
    mpz_mod(c, k->t, k->N2);
    return CIPHER_OK;
}

static int paillier_decrypt(void *state, mpz_ptr m, int *noise_bits, mpz_srcptr c)
{
    paillier *k = state;
    mpz_gcd(k->t, c, k->N);
    if (mpz_cmp_ui(k->t, 1) != 0)
        return CIPHER_E_RANGE; /* not a unit mod N^2: no ciphertext */
    mpz_powm(k->t, c, k->lambda, k->N2);
    mpz_sub_ui(k->t, k->t, 1);
    mpz_divexact(k->t, k->t, k->N); /* L(u) = (u - 1) / N */
    mpz_mul(k->t, k->t, k->mu);
    mpz_mod(m, k->t, k->N);
    if (mpz_cmp(m, k->half_N) > 0)
        mpz_sub(m, m, k->N);
    *noise_bits = 0;
    return CIPHER_OK;
}

static int paillier_add(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b)
{
    paillier *k = state;
    mpz_mul(k->t, a, b);
    mpz_mod(out, k->t, k->N2);
    return CIPHER_OK;
}

static int paillier_sub(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b)
{
    paillier *k = state;
    if (!mpz_invert(k->r, b, k->N2))
        return CIPHER_E_RANGE;
    mpz_mul(k->t, a, k->r);
    mpz_mod(out, k->t, k->N2);
    return CIPHER_OK;
}

static int paillier_mul_int(void *state, mpz_ptr out, mpz_srcptr a, int64_t v)
{
    paillier *k = state;
    if (v < 0 && !mpz_invert(k->t, a, k->N2))
        return CIPHER_E_RANGE;
    if (v >= 0)
        mpz_set(k->t, a);
    uint64_t mag = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    mpz_import(k->r, 1, 1, sizeof mag, 0, 0, &mag);
    mpz_powm(out, k->t, k->r, k->N2);
    return CIPHER_OK;
}

static mpz_srcptr paillier_named(paillier *k, const char *which, int secret)
{
    if (strcmp(which, "N") == 0)
        return k->N;
    if (strcmp(which, "N2") == 0)
        return k->N2;
    if (!secret)
        return NULL;
    if (strcmp(which, "p") == 0)
        return k->p;
    if (strcmp(which, "q") == 0)
        return k->q;
    if (strcmp(which, "lambda") == 0)
        return k->lambda;
    if (strcmp(which, "mu") == 0)
        return k->mu;
    return NULL;
}

static int paillier_key_bits(void *state, const char *which)
{
    mpz_srcptr z = paillier_named(state, which, 1);
    return z ? (int)mpz_sizeinbase(z, 2) : -1;
}

static int paillier_export(void *state, const char *which, mpz_ptr out, int secret)
{
    mpz_srcptr z = paillier_named(state, which, secret);
    if (!z)
        return CIPHER_E_PARAM;
    mpz_set(out, z);
    return CIPHER_OK;
}

static int paillier_public_export(void *state, const char *which, mpz_ptr out)
{
    return paillier_export(state, which, out, 0);
}

static int paillier_secret_export(void *state, const char *which, mpz_ptr out)
{
    return paillier_export(state, which, out, 1);
}

static const cipher_backend paillier_backend = {
    .abi_version = CIPHER_BACKEND_ABI,
    .name = "paillier",
    .scheme_tag = CIPHER_SCHEME_PAILLIER,
    .capabilities = CIPHER_CAP_ENCRYPTED | CIPHER_CAP_ADD | CIPHER_CAP_SUB | CIPHER_CAP_MUL_INT,
    .signed_capacity_bits = 0,
    .create = paillier_create,
    .destroy = paillier_destroy,
    .modulus = paillier_modulus,
    .plaintext_modulus = paillier_plaintext_modulus,
    .encrypt = paillier_encrypt,
    .decrypt = paillier_decrypt,
    .add = paillier_add,
    .sub = paillier_sub,
    .mul = NULL,
    .mul_int = paillier_mul_int,
    .key_bits = paillier_key_bits,
    .public_export = paillier_public_export,
    .secret_export = paillier_secret_export,
};

CIPHER_API const cipher_backend *encdyn_cipher_backend(void) { return &paillier_backend; }
