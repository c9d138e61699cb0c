/*
 * seal_bfv.cpp - Microsoft SEAL's BFV behind the cipher ABI (backend "seal-bfv").
 *
 * EncDyn's fixed-point semantics carry over exactly: the dispatcher encodes x = m * Delta^k,
 * and m mod t is the constant coefficient of a BFV plaintext (t = 2^rho), so sums and
 * products of ciphertexts are sums and products of the m's mod t. A decryption is wrong for
 * one of two reasons, the two sides of the paper's eq. (1) for a lattice scheme: |m| reached
 * t/2 (plaintext overflow; the dispatcher's shadow knows m), or the invariant noise budget is
 * spent (noise overflow; SEAL reports the budget, given here as noise bits = log2(q/t) minus
 * the budget). Every product is relinearized, so a ciphertext is always two polynomials.
 * Parameters, randomness and the ciphertext layout: seal_common.hpp.
 */
#include "seal_common.hpp"

using namespace encdyn_seal;

namespace {

bool check(const cipher_params *p, char *e, size_t n)
{
    if (p->rho < 2 || p->rho > kMaxPrimeBits - 1)
        snprintf(e, n, "rho = %d: the plaintext modulus t = 2^rho needs 2 <= rho <= %d", p->rho,
                 kMaxPrimeBits - 1);
    else if (p->rho_prime < p->rho + 20 || p->rho_prime > 2000)
        snprintf(e, n, "rho_prime = %d: the coefficient modulus needs rho + 20 = %d to 2000 bits",
                 p->rho_prime, p->rho + 20);
    else
        return true;
    return false;
}

void finish(const cipher_params *p, State &s)
{
    mpz_set_ui(s.t, 1);
    mpz_mul_2exp(s.t, s.t, mp_bitcnt_t(p->rho));
}

/* The plaintext m mod t, constant coefficient. */
void encode(State &s, mpz_srcptr m, double)
{
    mpz_t r;
    mpz_init(r);
    mpz_fdiv_r_2exp(r, m, mp_bitcnt_t(s.rho));
    s.pt.resize(1);
    s.pt[0] = mpz_get_ui(r);
    mpz_clear(r);
}

void encode_int(State &s, int64_t v)
{
    mpz_t z;
    mpz_init(z);
    cipher_mpz_set_i64(z, v);
    encode(s, z, 0.0);
    mpz_clear(z);
}

void decode(State &s, mpz_ptr m, double *, int *noise_bits)
{
    mpz_set_ui(m, s.pt.coeff_count() > 0 ? s.pt[0] : 0);
    if (mpz_sizeinbase(m, 2) >= std::size_t(s.rho)) /* m >= t/2: centre it */
        mpz_sub(m, m, s.t);
    /* the budget costs about a decryption more: only the test bed asks for it */
    *noise_bits = s.diagnose ? s.data_bits - s.rho - s.decryptor->invariant_noise_budget(s.a) : 0;
}

const Scheme bfv = {seal::scheme_type::bfv, false, check, finish, encode, encode_int, decode, nullptr,
                    nullptr};
const cipher_backend table = make_table<bfv>("seal-bfv", CIPHER_SCHEME_SEAL_BFV, 0);

} // namespace

ENCDYN_SEAL_EXPORT(table)
