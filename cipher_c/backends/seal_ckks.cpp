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

const Scheme ckks = {seal::scheme_type::ckks, check, finish};

int create_ckks(void **out, const cipher_params *p, const cipher_services *svc, cipher_rng *key_rng,
                char *err, size_t errlen)
{
    return create(ckks, out, p, svc, key_rng, err, errlen);
}

int load_ckks(void **out, const cipher_params *p, const cipher_services *svc, mpz_srcptr const *values,
              const unsigned char *const *blobs, const size_t *lens, int secret, char *err, size_t errlen)
{
    return load(ckks, out, p, svc, values, blobs, lens, secret, err, errlen);
}

double scale(const State &s)
{
    return std::ldexp(1.0, s.rho);
}

int encrypt(void *state, int32_t *out, int *used, mpz_srcptr, double x, cipher_rng *noise_rng)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        s.encoder->encode(x, scale(s), s.pt);
        return encrypt_pt(s, out, used, noise_rng);
    });
}

int decrypt(void *state, mpz_ptr, double *x, int *noise_bits, const int32_t *in, int used)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, in, used, s.a, true))
            return CIPHER_E_HEADER;
        s.decryptor->decrypt(s.a, s.pt);
        std::vector<double> slots;
        s.encoder->decode(s.pt, slots);
        *x = slots.empty() ? 0.0 : slots[0];
        *noise_bits = 0; /* CKKS's error is measured against the shadow instead */
        return CIPHER_OK;
    });
}

/* Bring a and b to one level (the lower) and, for a sum, one scale. */
void align(State &s, bool same_scale)
{
    auto la = s.context->get_context_data(s.a.parms_id())->chain_index();
    auto lb = s.context->get_context_data(s.b.parms_id())->chain_index();
    if (la > lb)
        s.evaluator->mod_switch_to_inplace(s.a, s.b.parms_id());
    else if (lb > la)
        s.evaluator->mod_switch_to_inplace(s.b, s.a.parms_id());
    if (same_scale)
        s.b.scale() = s.a.scale();
}

int op(void *state, int which, int32_t *out, int *used, const int32_t *a, int la, const int32_t *b,
       int lb)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, a, la, s.a, true) || !load_blob(s, b, lb, s.b, true))
            return CIPHER_E_HEADER;
        align(s, which != 2);
        if (which == 2 && s.context->get_context_data(s.a.parms_id())->chain_index() == 0) {
            s.msg = "out of levels: a product needs a level to rescale, and this operand is at the "
                    "last one (raise rho_prime for more levels, or lower the degree)";
            return CIPHER_E_DEPTH;
        }
        if (which == 0) {
            s.evaluator->add(s.a, s.b, s.r);
        } else if (which == 1) {
            s.evaluator->sub(s.a, s.b, s.r);
        } else {
            s.evaluator->multiply(s.a, s.b, s.r);
            s.evaluator->relinearize_inplace(s.r, s.relin_keys);
            s.evaluator->rescale_to_next_inplace(s.r);
        }
        *used = store_blob(s, s.r, out);
        return CIPHER_OK;
    });
}

/* A product with an integer keeps the scale: v is encoded at scale 1. */
int mul_int(void *state, int32_t *out, int *used, const int32_t *a, int la, int64_t v)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, a, la, s.a, true))
            return CIPHER_E_HEADER;
        s.encoder->encode(double(v), s.a.parms_id(), 1.0, s.pt);
        s.evaluator->multiply_plain(s.a, s.pt, s.r);
        *used = store_blob(s, s.r, out);
        return CIPHER_OK;
    });
}

const cipher_backend table = make_table("seal-ckks", CIPHER_SCHEME_SEAL_CKKS, CIPHER_CAP_APPROXIMATE,
                                        create_ckks, load_ckks, encrypt, decrypt, op, mul_int);

} // namespace

ENCDYN_SEAL_EXPORT(table)
