/* plain.c - the "plain" backend: the same fixed-point encoding and ABI with
 * no encryption (value = m), so a study can separate quantization error from
 * cipher error. Values are signed, |m| < 2^CIPHER_PLAIN_CAPACITY_BITS; the
 * dispatcher enforces the capacity and carries the sign. */
#include <stdlib.h>

#include "cipher_backend.h"

static int plain_create(void **state, const cipher_params *params, const cipher_services *svc,
                        cipher_rng *key_rng, char *err, size_t errlen)
{
    (void)params;
    (void)svc;
    (void)key_rng;
    (void)err;
    (void)errlen;
    /* no key: a non-NULL token so the dispatcher can tell success apart */
    static const char token;
    *state = (void *)&token;
    return CIPHER_OK;
}

static void plain_destroy(void *state) { (void)state; }
static mpz_srcptr plain_none(void *state)
{
    (void)state;
    return NULL;
}

static int plain_encrypt(void *state, mpz_ptr c, mpz_srcptr m, cipher_rng *noise_rng)
{
    (void)state;
    (void)noise_rng;
    mpz_set(c, m);
    return CIPHER_OK;
}

static int plain_decrypt(void *state, mpz_ptr m, int *noise_bits, mpz_srcptr c)
{
    (void)state;
    mpz_set(m, c);
    *noise_bits = 0;
    return CIPHER_OK;
}

static int plain_add(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b)
{
    (void)state;
    mpz_add(out, a, b);
    return CIPHER_OK;
}

static int plain_sub(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b)
{
    (void)state;
    mpz_sub(out, a, b);
    return CIPHER_OK;
}

static int plain_mul(void *state, mpz_ptr out, mpz_srcptr a, mpz_srcptr b)
{
    (void)state;
    mpz_mul(out, a, b);
    return CIPHER_OK;
}

static int plain_mul_int(void *state, mpz_ptr out, mpz_srcptr a, int64_t v)
{
    (void)state;
    mpz_t t;
    mpz_init(t);
    cipher_mpz_set_i64(t, v);
    mpz_mul(out, a, t);
    mpz_clear(t);
    return CIPHER_OK;
}

/* No key: a key file holds only the public parameters. */
static int plain_load(void **state, const cipher_params *params, const cipher_services *svc,
                      mpz_srcptr const *values, int secret, char *err, size_t errlen)
{
    (void)values;
    (void)secret;
    return plain_create(state, params, svc, NULL, err, errlen);
}

static const cipher_backend plain_backend = {
    .abi_version = CIPHER_BACKEND_ABI,
    .name = "plain",
    .scheme_tag = CIPHER_SCHEME_PLAIN,
    .capabilities = CIPHER_CAP_ADD | CIPHER_CAP_SUB | CIPHER_CAP_MUL | CIPHER_CAP_MUL_INT,
    .signed_capacity_bits = CIPHER_PLAIN_CAPACITY_BITS,
    .create = plain_create,
    .destroy = plain_destroy,
    .modulus = plain_none,
    .plaintext_modulus = plain_none,
    .encrypt = plain_encrypt,
    .decrypt = plain_decrypt,
    .add = plain_add,
    .sub = plain_sub,
    .mul = plain_mul,
    .mul_int = plain_mul_int,
    .load = plain_load,
};

CIPHER_API const cipher_backend *encdyn_cipher_backend(void) { return &plain_backend; }
