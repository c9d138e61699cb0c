/* dyer.c - Dyer's somewhat homomorphic scheme exactly as the seed's appendix:
 *   nu = rho' - rho, eta = floor(lambda^2 / rho') - lambda;
 *   p a lambda-bit prime, kappa a nu-bit prime, q an eta-bit prime != p
 *   (and != kappa, except at eta = 2 where 3 is the only odd 2-bit prime);
 *   N = p q; Enc(m) = m + s kappa + r p mod N, s in [0, kappa), r in [0, q);
 *   Dec(c) = centred(centred(c mod p) mod kappa); add, sub, mul mod N. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cipher_backend.h"

#define DYER_MIN_LAMBDA 16
#define DYER_MAX_LAMBDA 4096
#define DYER_MAX_ETA 8192

typedef struct dyer {
    const cipher_services *svc;
    mpz_t p, kappa, q, N;
    mpz_t half_p, half_kappa; /* (p-1)/2, floor(kappa/2): centring thresholds */
    mpz_t s, r, t;            /* scratch */
    int has_secret;           /* 0: made from a public file, only N is known */
} dyer;

static void dyer_destroy(void *state)
{
    dyer *d = state;
    if (!d)
        return;
    mpz_clears(d->p, d->kappa, d->q, d->N, d->half_p, d->half_kappa, d->s, d->r, d->t, NULL);
    free(d);
}

static dyer *dyer_new(const cipher_services *svc)
{
    dyer *d = calloc(1, sizeof *d);
    if (!d)
        return NULL;
    mpz_inits(d->p, d->kappa, d->q, d->N, d->half_p, d->half_kappa, d->s, d->r, d->t, NULL);
    d->svc = svc;
    return d;
}

static int check_params(const cipher_params *pr, int *nu, int *eta, char *err, size_t errlen)
{
    if (pr->lambda < DYER_MIN_LAMBDA || pr->lambda > DYER_MAX_LAMBDA) {
        snprintf(err, errlen, "lambda = %d outside [%d, %d]", pr->lambda, DYER_MIN_LAMBDA,
                 DYER_MAX_LAMBDA);
        return CIPHER_E_PARAM;
    }
    if (pr->rho < 0) {
        snprintf(err, errlen, "rho = %d must be >= 0", pr->rho);
        return CIPHER_E_PARAM;
    }
    if (pr->rho_prime <= 0 || pr->rho_prime >= pr->lambda) {
        snprintf(err, errlen, "rho' = %d outside [1, lambda - 1 = %d]", pr->rho_prime,
                 pr->lambda - 1);
        return CIPHER_E_PARAM;
    }
    *nu = pr->rho_prime - pr->rho;
    if (*nu < 2) {
        snprintf(err, errlen, "nu = rho' - rho = %d - %d = %d must be >= 2", pr->rho_prime,
                 pr->rho, *nu);
        return CIPHER_E_PARAM;
    }
    long e = (long)pr->lambda * pr->lambda / pr->rho_prime - pr->lambda;
    if (e < 2) {
        snprintf(err, errlen, "eta = floor(lambda^2 / rho') - lambda = %ld must be >= 2 "
                 "(lower rho' = %d)", e, pr->rho_prime);
        return CIPHER_E_PARAM;
    }
    if (e > DYER_MAX_ETA) {
        snprintf(err, errlen, "eta = floor(lambda^2 / rho') - lambda = %ld exceeds %d bits "
                 "(raise rho' = %d)", e, DYER_MAX_ETA, pr->rho_prime);
        return CIPHER_E_PARAM;
    }
    *eta = (int)e;
    return CIPHER_OK;
}

static int dyer_create(void **state, const cipher_params *params, const cipher_services *svc,
                       cipher_rng *key_rng, char *err, size_t errlen)
{
    int nu = 0, eta = 0;
    int rc = check_params(params, &nu, &eta, err, errlen);
    if (rc != CIPHER_OK)
        return rc;
    dyer *d = dyer_new(svc);
    if (!d)
        return CIPHER_E_NOMEM;
    rc = svc->random_prime(key_rng, d->p, params->lambda);
    if (rc == CIPHER_OK)
        rc = svc->random_prime(key_rng, d->kappa, nu);
    do {
        if (rc == CIPHER_OK)
            rc = svc->random_prime(key_rng, d->q, eta);
    } while (rc == CIPHER_OK &&
             (mpz_cmp(d->q, d->p) == 0 || (eta > 2 && mpz_cmp(d->q, d->kappa) == 0)));
    if (rc != CIPHER_OK) {
        snprintf(err, errlen, "key generation failed");
        dyer_destroy(d);
        return rc;
    }
    mpz_mul(d->N, d->p, d->q);
    mpz_fdiv_q_2exp(d->half_p, d->p, 1);
    mpz_fdiv_q_2exp(d->half_kappa, d->kappa, 1);
    d->has_secret = 1;
    *state = d;
    return CIPHER_OK;
}

static mpz_srcptr dyer_modulus(void *state) { return ((dyer *)state)->N; }
static mpz_srcptr dyer_plaintext_modulus(void *state) { return ((dyer *)state)->kappa; }

static int dyer_encrypt(void *state, mpz_ptr c, mpz_srcptr m, cipher_rng *noise_rng)
{
    dyer *d = state;
    int rc = d->svc->random_below(noise_rng, d->s, d->kappa);
    if (rc == CIPHER_OK)
        rc = d->svc->random_below(noise_rng, d->r, d->q);
    if (rc != CIPHER_OK)
        return rc;
    mpz_mul(d->t, d->s, d->kappa);
    mpz_addmul(d->t, d->r, d->p);
    mpz_add(d->t, d->t, m);
    mpz_mod(c, d->t, d->N);
    return CIPHER_OK;
}

static int dyer_decrypt(void *state, mpz_ptr m, int *noise_bits, mpz_srcptr c)
{
    dyer *d = state;
    mpz_tdiv_r(d->t, c, d->p); /* c >= 0 */
    if (mpz_cmp(d->t, d->half_p) > 0)
        mpz_sub(d->t, d->t, d->p);
    *noise_bits = mpz_sgn(d->t) == 0 ? 0 : (int)mpz_sizeinbase(d->t, 2);
    mpz_fdiv_r(m, d->t, d->kappa);
    if (mpz_cmp(m, d->half_kappa) > 0)
        mpz_sub(m, m, d->kappa);
    return CIPHER_OK;
}

static int dyer_add(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b)
{
    dyer *d = state;
    mpz_add(out, a, b);
    if (mpz_cmp(out, d->N) >= 0)
        mpz_sub(out, out, d->N);
    return CIPHER_OK;
}

static int dyer_sub(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b)
{
    dyer *d = state;
    mpz_sub(out, a, b);
    if (mpz_sgn(out) < 0)
        mpz_add(out, out, d->N);
    return CIPHER_OK;
}

static int dyer_mul(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b)
{
    dyer *d = state;
    mpz_mul(d->t, a, b);
    mpz_tdiv_r(out, d->t, d->N);
    return CIPHER_OK;
}

static int dyer_mul_int(void *state, mpz_ptr out, mpz_srcptr a, int64_t v)
{
    dyer *d = state;
    cipher_mpz_set_i64(d->s, v);
    mpz_mul(d->t, a, d->s);
    mpz_mod(out, d->t, d->N);
    return CIPHER_OK;
}

static mpz_srcptr dyer_key_value(void *state, const char *which, int secret)
{
    dyer *d = state;
    if (strcmp(which, "N") == 0)
        return d->N;
    if (!secret || !d->has_secret)
        return NULL;
    if (strcmp(which, "p") == 0)
        return d->p;
    if (strcmp(which, "kappa") == 0)
        return d->kappa;
    if (strcmp(which, "q") == 0)
        return d->q;
    return NULL;
}

static int bits_are(mpz_srcptr z, int bits, const char *name, char *err, size_t errlen)
{
    if (mpz_sgn(z) > 0 && mpz_sizeinbase(z, 2) == (size_t)bits)
        return 1;
    snprintf(err, errlen, "%s has %d bits, the parameters give %d", name,
             mpz_sgn(z) > 0 ? (int)mpz_sizeinbase(z, 2) : 0, bits);
    return 0;
}

static int is_prime(mpz_srcptr z, const char *name, char *err, size_t errlen)
{
    if (mpz_probab_prime_p(z, 25))
        return 1;
    snprintf(err, errlen, "%s is not a prime", name);
    return 0;
}

/* values: N, then (secret) p, kappa, q. */
static int dyer_load(void **state, const cipher_params *params, const cipher_services *svc,
                     mpz_srcptr const *values, int secret, char *err, size_t errlen)
{
    int nu = 0, eta = 0;
    int rc = check_params(params, &nu, &eta, err, errlen);
    if (rc != CIPHER_OK)
        return rc;
    size_t nbits = mpz_sgn(values[0]) > 0 ? mpz_sizeinbase(values[0], 2) : 0;
    if (nbits + 1 < (size_t)(params->lambda + eta) || nbits > (size_t)(params->lambda + eta)) {
        snprintf(err, errlen, "N has %zu bits, lambda + eta = %d", nbits, params->lambda + eta);
        return CIPHER_E_PARAM;
    }
    if (secret && !(bits_are(values[1], params->lambda, "p", err, errlen) &&
                    bits_are(values[2], nu, "kappa", err, errlen) &&
                    bits_are(values[3], eta, "q", err, errlen) &&
                    is_prime(values[1], "p", err, errlen) &&
                    is_prime(values[2], "kappa", err, errlen) &&
                    is_prime(values[3], "q", err, errlen)))
        return CIPHER_E_PARAM;
    dyer *d = dyer_new(svc);
    if (!d)
        return CIPHER_E_NOMEM;
    mpz_set(d->N, values[0]);
    if (secret) {
        mpz_set(d->p, values[1]);
        mpz_set(d->kappa, values[2]);
        mpz_set(d->q, values[3]);
        mpz_mul(d->t, d->p, d->q);
        if (mpz_cmp(d->t, d->N) != 0) {
            snprintf(err, errlen, "N is not p q");
            dyer_destroy(d);
            return CIPHER_E_PARAM;
        }
        mpz_fdiv_q_2exp(d->half_p, d->p, 1);
        mpz_fdiv_q_2exp(d->half_kappa, d->kappa, 1);
        d->has_secret = 1;
    }
    *state = d;
    return CIPHER_OK;
}

static const char *const dyer_public_names[] = {"N", NULL};
static const char *const dyer_secret_names[] = {"p", "kappa", "q", NULL};

static const cipher_backend dyer_backend = {
    .abi_version = CIPHER_BACKEND_ABI,
    .name = "dyer",
    .scheme_tag = CIPHER_SCHEME_DYER,
    .capabilities = CIPHER_CAP_ENCRYPTED | CIPHER_CAP_ADD | CIPHER_CAP_SUB | CIPHER_CAP_MUL |
                    CIPHER_CAP_MUL_INT,
    .signed_capacity_bits = 0,
    .create = dyer_create,
    .destroy = dyer_destroy,
    .modulus = dyer_modulus,
    .plaintext_modulus = dyer_plaintext_modulus,
    .encrypt = dyer_encrypt,
    .decrypt = dyer_decrypt,
    .add = dyer_add,
    .sub = dyer_sub,
    .mul = dyer_mul,
    .mul_int = dyer_mul_int,
    .public_names = dyer_public_names,
    .secret_names = dyer_secret_names,
    .key_value = dyer_key_value,
    .load = dyer_load,
};

CIPHER_API const cipher_backend *encdyn_cipher_backend(void) { return &dyer_backend; }
