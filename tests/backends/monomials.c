/* monomials.c - a test backend that counts monomials instead of encrypting:
 * the plain backend (its code, included below) except that every fresh
 * ciphertext holds B = MONOMIAL_BASE whatever it encodes, sub adds and mul_int
 * ignores its plaintext factor. A decrypted output m is then its polynomial in
 * fresh ciphertexts evaluated at B for every one of them, so while fewer than B
 * monomials share a degree, base-B digit d of m counts the monomials of degree
 * d of its expansion, with multiplicity (a - b has those of a and those of b,
 * as the noise bound terms x kappa^(2 degree) counts them): their sum is the
 * `terms` of the EncryptedOutputs annotation (docs/fmu_contract.md), the
 * highest nonzero digit its `degree`; the output itself is m resolution^scale.
 * It hides nothing and ships in no FMU: tests/test_fmu_validation.py builds it
 * (-I cipher_c/backends) and puts it on ENCDYN_CIPHER_PATH. */
#include <threads.h>

/* plain's entry point under another name: the loader looks up only ours */
#define encdyn_cipher_backend plain_entry
#include "plain.c"
#undef encdyn_cipher_backend

#define MONOMIAL_BASE 256

/* one monomial of degree 1, whatever m is */
static int count_encrypt(void *state, mpz_ptr c, mpz_srcptr m, cipher_rng *noise_rng)
{
    (void)state;
    (void)m;
    (void)noise_rng;
    mpz_set_ui(c, MONOMIAL_BASE);
    return CIPHER_OK;
}

/* a plaintext factor scales each monomial: it adds none and raises no degree */
static int count_mul_int(void *state, mpz_ptr out, mpz_srcptr a, int64_t v)
{
    (void)state;
    (void)v;
    mpz_set(out, a);
    return CIPHER_OK;
}

static cipher_backend count_backend; /* written once, by fill_table, then only read */
static once_flag count_filled = ONCE_FLAG_INIT;

static void fill_table(void)
{
    count_backend = plain_backend;
    count_backend.name = "monomials";
    count_backend.scheme_tag = 0x7E57;
    count_backend.encrypt = count_encrypt;
    count_backend.sub = plain_add;
    count_backend.mul_int = count_mul_int;
}

CIPHER_API const cipher_backend *encdyn_cipher_backend(void)
{
    call_once(&count_filled, fill_table);
    return &count_backend;
}
