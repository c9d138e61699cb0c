/*
 * seal_ckks.cpp - Microsoft SEAL's CKKS behind the cipher ABI (backend "seal-ckks").
 *
 * CKKS encrypts reals approximately: the dispatcher hands over x = m * Delta^k (the
 * fixed-point value), encoded in every slot at scale 2^rho; a product is relinearized and
 * rescaled, which spends one level of the chain (seal_common.hpp, ckks_chain). A product of
 * a ciphertext with no level left is CIPHER_E_DEPTH ("out of levels"), not garbage. Sums of
 * operands at two levels bring the higher one down; their scales, both 2^rho up to the ratio
 * of a prime to 2^rho (a relative 2^-20 or less), are made equal, which is part of the CKKS
 * error the dispatcher measures against the shadow (CIPHER_STAT_MIN_PRECISION_BITS).
 * The plaintext bound B = 2^(e - rho), e the bits of the first prime, bounds |x| < B/2.
 */
#include "seal_common.hpp"

#include <cmath>

using namespace encdyn_seal;

namespace {

bool check(const cipher_params *p, char *e, size_t n)
{
    if (p->rho < 20 || p->rho > kMaxPrimeBits - 8)
        snprintf(e, n, "rho = %d: the CKKS scale 2^rho needs 20 <= rho <= %d", p->rho, kMaxPrimeBits - 8);
    else if (p->rho_prime > 2000)
        snprintf(e, n, "rho_prime = %d: at most 2000 bits of coefficient modulus", p->rho_prime);
    else
        return true;
    return false;
}

void finish(const cipher_params *p, State &s)
{
    int first = s.context->first_context_data()->parms().coeff_modulus().front().bit_count();
    mpz_set_ui(s.t, 1);
    mpz_mul_2exp(s.t, s.t, mp_bitcnt_t(first - p->rho));
}

void encode(State &s, mpz_srcptr, double x)
{
    s.encoder->encode(x, std::ldexp(1.0, s.rho), s.pt);
}

/* A product with an integer keeps the scale: v is encoded at scale 1. */
void encode_int(State &s, int64_t v)
{
    s.encoder->encode(double(v), s.a.parms_id(), 1.0, s.pt);
}

void decode(State &s, mpz_ptr, double *x, int *noise_bits)
{
    std::vector<double> slots;
    s.encoder->decode(s.pt, slots);
    *x = slots.empty() ? 0.0 : slots[0];
    *noise_bits = 0; /* CKKS's error is measured against the shadow instead */
}

/* Bring a and b to one level (the lower) and, for a sum, one scale; a product needs a level
 * left to rescale. */
int prepare(State &s, int which)
{
    auto la = s.context->get_context_data(s.a.parms_id())->chain_index();
    auto lb = s.context->get_context_data(s.b.parms_id())->chain_index();
    if (la > lb)
        s.evaluator->mod_switch_to_inplace(s.a, s.b.parms_id());
    else if (lb > la)
        s.evaluator->mod_switch_to_inplace(s.b, s.a.parms_id());
    if (which != 2) {
        s.b.scale() = s.a.scale();
    } else if (la == 0 || lb == 0) {
        s.msg = "out of levels: a product needs a level to rescale, and this operand is at the "
                "last one (raise rho_prime for more levels, or lower the degree)";
        return CIPHER_E_DEPTH;
    }
    return CIPHER_OK;
}

void rescale(State &s)
{
    s.evaluator->rescale_to_next_inplace(s.r);
}

const Scheme ckks = {seal::scheme_type::ckks, true, check, finish, encode, encode_int, decode, prepare,
                     rescale};
const cipher_backend table = make_table<ckks>("seal-ckks", CIPHER_SCHEME_SEAL_CKKS, CIPHER_CAP_APPROXIMATE);

} // namespace

ENCDYN_SEAL_EXPORT(table)
