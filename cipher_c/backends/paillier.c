/* paillier.c - Paillier's additively homomorphic scheme over GMP, with
 * g = N + 1: Enc(m) = (1 + m N) r^N mod N^2; add = product mod N^2;
 * sub through the inverse; mul_int = c^v mod N^2; decryption centred so
 * negatives decode. ct x ct is not possible (CIPHER_E_UNSUPPORTED).
 * The key holder's shortcuts: r^N and decryption are computed modulo p^2
 * and q^2 and recombined by the CRT (same results, several times faster). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cipher_backend.h"

#define PAILLIER_MIN_BITS 64
#define PAILLIER_MAX_BITS 4096

typedef struct paillier {
    const cipher_services *svc;
    mpz_t p, q, N, N2, lambda, mu, half_N;
    /* CRT: p^2, q^2, N mod p(p-1), N mod q(q-1), h_p, h_q, q^-1 mod p, q^-2 mod p^2 */
    mpz_t p2, q2, ep, eq, hp, hq, qinv, q2inv;
    mpz_t r, t, u; /* scratch */
    int has_secret; /* 0: made from a public file, only N (and N^2) known */
} paillier;

static void paillier_destroy(void *state)
{
    paillier *k = state;
    if (!k)
        return;
    mpz_clears(k->p, k->q, k->N, k->N2, k->lambda, k->mu, k->half_N, k->p2, k->q2, k->ep, k->eq,
               k->hp, k->hq, k->qinv, k->q2inv, k->r, k->t, k->u, NULL);
    free(k);
}

/* For a prime factor f: f2 = f^2, e = N mod f(f-1) (r^N = r^e mod f^2 for r
 * prime to f), h = L_f((N+1)^(f-1) mod f^2)^-1 mod f with L_f(x) = (x-1)/f. */
static int crt_setup(paillier *k, mpz_srcptr f, mpz_ptr f2, mpz_ptr e, mpz_ptr h)
{
    mpz_mul(f2, f, f);
    mpz_sub_ui(k->t, f, 1);
    mpz_mul(k->u, k->t, f);
    mpz_mod(e, k->N, k->u);
    mpz_add_ui(k->u, k->N, 1);
    mpz_powm(k->u, k->u, k->t, f2);
    mpz_sub_ui(k->u, k->u, 1);
    mpz_divexact(k->u, k->u, f);
    return mpz_invert(h, k->u, f) != 0;
}

/* From p and q (distinct, N = p q already set): lambda = lcm(p-1, q-1),
 * mu = lambda^-1 mod N, N^2 and the CRT values; 0 if they do not form a key
 * (gcd(N, (p-1)(q-1)) != 1 or an inverse missing). */
static int paillier_derive(paillier *k)
{
    mpz_sub_ui(k->r, k->p, 1);
    mpz_sub_ui(k->t, k->q, 1);
    mpz_lcm(k->lambda, k->r, k->t);
    mpz_mul(k->r, k->r, k->t);
    mpz_gcd(k->t, k->N, k->r);
    if (mpz_cmp_ui(k->t, 1) != 0 || !mpz_invert(k->mu, k->lambda, k->N))
        return 0;
    mpz_mul(k->N2, k->N, k->N);
    mpz_fdiv_q_2exp(k->half_N, k->N, 1);
    return crt_setup(k, k->p, k->p2, k->ep, k->hp) && crt_setup(k, k->q, k->q2, k->eq, k->hq) &&
           mpz_invert(k->qinv, k->q, k->p) && mpz_invert(k->q2inv, k->q2, k->p2);
}

/* Two distinct primes of lambda/2 bits whose product has exactly lambda bits
 * and that form a key (paillier_derive). */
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
        if (mpz_sizeinbase(k->N, 2) == (size_t)bits && paillier_derive(k))
            return CIPHER_OK;
    }
    return CIPHER_E_RANDOM;
}

static int check_bits(int bits, char *err, size_t errlen)
{
    if (bits < PAILLIER_MIN_BITS || bits > PAILLIER_MAX_BITS || bits % 2) {
        snprintf(err, errlen, "lambda = %d (bits of N) must be even and in [%d, %d]", bits,
                 PAILLIER_MIN_BITS, PAILLIER_MAX_BITS);
        return CIPHER_E_PARAM;
    }
    return CIPHER_OK;
}

static paillier *paillier_new(const cipher_services *svc)
{
    paillier *k = calloc(1, sizeof *k);
    if (!k)
        return NULL;
    mpz_inits(k->p, k->q, k->N, k->N2, k->lambda, k->mu, k->half_N, k->p2, k->q2, k->ep, k->eq,
              k->hp, k->hq, k->qinv, k->q2inv, k->r, k->t, k->u, NULL);
    k->svc = svc;
    return k;
}

static int paillier_create(void **state, const cipher_params *params, const cipher_services *svc,
                           cipher_rng *key_rng, char *err, size_t errlen)
{
    int rc = check_bits(params->lambda, err, errlen);
    if (rc != CIPHER_OK)
        return rc;
    paillier *k = paillier_new(svc);
    if (!k)
        return CIPHER_E_NOMEM;
    rc = paillier_keygen(k, params->lambda, key_rng);
    if (rc != CIPHER_OK) {
        snprintf(err, errlen, "key generation failed");
        paillier_destroy(k);
        return rc;
    }
    k->has_secret = 1;
    *state = k;
    return CIPHER_OK;
}

/* values: N, then (secret) p, q. */
static int paillier_load(void **state, const cipher_params *params, const cipher_services *svc,
                         mpz_srcptr const *values, int secret, char *err, size_t errlen)
{
    int rc = check_bits(params->lambda, err, errlen);
    if (rc != CIPHER_OK)
        return rc;
    if (mpz_sgn(values[0]) <= 0 || mpz_sizeinbase(values[0], 2) != (size_t)params->lambda ||
        mpz_even_p(values[0])) {
        snprintf(err, errlen, "N must be odd and have lambda = %d bits", params->lambda);
        return CIPHER_E_PARAM;
    }
    paillier *k = paillier_new(svc);
    if (!k)
        return CIPHER_E_NOMEM;
    mpz_set(k->N, values[0]);
    mpz_mul(k->N2, k->N, k->N);
    mpz_fdiv_q_2exp(k->half_N, k->N, 1);
    if (secret) {
        mpz_set(k->p, values[1]);
        mpz_set(k->q, values[2]);
        mpz_mul(k->t, k->p, k->q);
        if (mpz_cmp(k->t, k->N) != 0 || mpz_cmp(k->p, k->q) == 0 ||
            !mpz_probab_prime_p(k->p, 25) || !mpz_probab_prime_p(k->q, 25) ||
            !paillier_derive(k)) {
            snprintf(err, errlen, "p and q are not two distinct primes with N = p q that form a "
                     "Paillier key");
            paillier_destroy(k);
            return CIPHER_E_PARAM;
        }
        k->has_secret = 1;
    }
    *state = k;
    return CIPHER_OK;
}

static mpz_srcptr paillier_modulus(void *state) { return ((paillier *)state)->N2; }
static mpz_srcptr paillier_plaintext_modulus(void *state) { return ((paillier *)state)->N; }

/* k->r = r^N mod N^2: by the CRT from mod p^2 and mod q^2 when the factors
 * are known, directly for a public key. */
static void r_pow_n(paillier *k)
{
    if (!k->has_secret) {
        mpz_powm(k->r, k->r, k->N, k->N2);
        return;
    }
    mpz_mod(k->t, k->r, k->p2);
    mpz_powm(k->t, k->t, k->ep, k->p2);
    mpz_mod(k->u, k->r, k->q2);
    mpz_powm(k->u, k->u, k->eq, k->q2);
    mpz_sub(k->t, k->t, k->u);
    mpz_mul(k->t, k->t, k->q2inv);
    mpz_mod(k->t, k->t, k->p2);
    mpz_mul(k->t, k->t, k->q2);
    mpz_add(k->r, k->t, k->u);
}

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
    r_pow_n(k);
    mpz_mod(k->t, m, k->N);
    mpz_mul(k->t, k->t, k->N);
    mpz_add_ui(k->t, k->t, 1); /* (1 + m N) < N^2 */
    mpz_mul(k->t, k->t, k->r);
    mpz_mod(c, k->t, k->N2);
    return CIPHER_OK;
}

static void crt_part(paillier *k, mpz_ptr out, mpz_srcptr c, mpz_srcptr f, mpz_srcptr f2,
                     mpz_srcptr h)
{
    mpz_sub_ui(k->t, f, 1);
    mpz_mod(out, c, f2);
    mpz_powm(out, out, k->t, f2);
    mpz_sub_ui(out, out, 1);
    mpz_divexact(out, out, f);
    mpz_mul(out, out, h);
    mpz_mod(out, out, f);
}

static int paillier_decrypt(void *state, mpz_ptr m, int *noise_bits, mpz_srcptr c)
{
    paillier *k = state;
    mpz_gcd(k->t, c, k->N);
    if (mpz_cmp_ui(k->t, 1) != 0)
        return CIPHER_E_RANGE; /* not a unit mod N^2: no ciphertext */
    /* m_f = L_f(c^(f-1) mod f^2) h_f mod f for f = p, q; then the CRT */
    crt_part(k, k->r, c, k->p, k->p2, k->hp);
    crt_part(k, k->u, c, k->q, k->q2, k->hq);
    mpz_sub(k->t, k->r, k->u);
    mpz_mul(k->t, k->t, k->qinv);
    mpz_mod(k->t, k->t, k->p);
    mpz_mul(k->t, k->t, k->q);
    mpz_add(m, k->t, k->u);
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

static mpz_srcptr paillier_key_value(void *state, const char *which, int secret)
{
    paillier *k = state;
    if (strcmp(which, "N") == 0)
        return k->N;
    if (strcmp(which, "N2") == 0)
        return k->N2;
    if (!secret || !k->has_secret)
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

static const char *const paillier_public_names[] = {"N", NULL};
static const char *const paillier_secret_names[] = {"p", "q", NULL};

static const cipher_backend paillier_backend = {
    .abi_version = CIPHER_BACKEND_ABI,
    .name = "paillier",
    .scheme_tag = CIPHER_SCHEME_PAILLIER,
    .capabilities = CIPHER_CAP_ENCRYPTED | CIPHER_CAP_ADD | CIPHER_CAP_SUB | CIPHER_CAP_MUL_INT |
                    CIPHER_CAP_PUBLIC_ENCRYPT,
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
    .public_names = paillier_public_names,
    .secret_names = paillier_secret_names,
    .key_value = paillier_key_value,
    .load = paillier_load,
};

CIPHER_API const cipher_backend *encdyn_cipher_backend(void) { return &paillier_backend; }
