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

#include "seal/util/blake2.h"

using namespace encdyn_seal;

namespace {

const char *const public_names[] = {"key_hash", nullptr};

int create(void **out, const cipher_params *p, const cipher_services *svc, cipher_rng *key_rng,
           char *err, size_t errlen)
{
    *out = nullptr;
    if (p->rho < 2 || p->rho > kMaxPrimeBits - 1) {
        snprintf(err, errlen, "rho = %d: the plaintext modulus t = 2^rho needs 2 <= rho <= %d",
                 p->rho, kMaxPrimeBits - 1);
        return CIPHER_E_PARAM;
    }
    if (p->rho_prime < p->rho + 20 || p->rho_prime > 2000) {
        snprintf(err, errlen, "rho_prime = %d: the coefficient modulus needs rho + 20 = %d to 2000 "
                 "bits", p->rho_prime, p->rho + 20);
        return CIPHER_E_PARAM;
    }
    try {
        auto s = std::make_unique<State>();
        int rc = make_context(*s, seal::scheme_type::bfv, p, svc, err, errlen);
        if (rc != CIPHER_OK)
            return rc;
        make_keys(*s, key_rng);
        mpz_set_ui(s->t, 1);
        mpz_mul_2exp(s->t, s->t, mp_bitcnt_t(p->rho));
        /* key_hash: BLAKE2b-128 of the public key's coefficients, so the key id (and the
         * fingerprint in ct[3]) tells one key from another of the same parameters */
        unsigned char h[16];
        const auto &pk = s->public_key.data();
        blake2b(h, sizeof h, pk.data(), pk.dyn_array().size() * sizeof(std::uint64_t),
                            nullptr, 0);
        mpz_import(s->values[0], sizeof h, 1, 1, 0, 0, h);
        *out = s.release();
        return CIPHER_OK;
    } catch (const std::bad_alloc &) {
        snprintf(err, errlen, "out of memory");
        return CIPHER_E_NOMEM;
    } catch (const std::exception &e) {
        snprintf(err, errlen, "SEAL: %s", e.what());
        return CIPHER_E_PARAM;
    }
}

mpz_srcptr plaintext_modulus(void *state)
{
    return static_cast<State *>(state)->t;
}

mpz_srcptr key_value(void *state, const char *which, int)
{
    State *s = static_cast<State *>(state);
    return std::strcmp(which, "key_hash") == 0 ? s->values[0] : nullptr;
}

int blob_limbs(void *state)
{
    return static_cast<State *>(state)->blob_limbs;
}

/* The plaintext m mod t, constant coefficient. */
void set_plain(State &s, mpz_srcptr m)
{
    mpz_t r;
    mpz_init(r);
    mpz_fdiv_r_2exp(r, m, mp_bitcnt_t(s.context->first_context_data()->parms().plain_modulus().bit_count() - 1));
    s.pt.resize(1);
    s.pt[0] = mpz_get_ui(r);
    mpz_clear(r);
}

int encrypt(void *state, int32_t *out, int *used, mpz_srcptr m, double, cipher_rng *noise_rng)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        set_plain(s, m);
        s.factory->rng = noise_rng;
        s.encryptor->encrypt(s.pt, s.r);
        s.factory->rng = nullptr;
        *used = store_blob(s, s.r, out);
        return CIPHER_OK;
    });
}

int decrypt(void *state, mpz_ptr m, double *, int *noise_bits, const int32_t *in, int used)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, in, used, s.a, false))
            return CIPHER_E_HEADER;
        s.decryptor->decrypt(s.a, s.pt);
        std::uint64_t c = s.pt.coeff_count() > 0 ? s.pt[0] : 0;
        mpz_set_ui(m, c);
        mpz_t half;
        mpz_init(half);
        mpz_fdiv_q_2exp(half, s.t, 1);
        if (mpz_cmp(m, half) >= 0)
            mpz_sub(m, m, s.t);
        mpz_clear(half);
        int budget = s.decryptor->invariant_noise_budget(s.a);
        int room = s.data_bits - int(mpz_sizeinbase(s.t, 2) - 1);
        *noise_bits = room - budget;
        return CIPHER_OK;
    });
}

int op(void *state, int which, int32_t *out, int *used, const int32_t *a, int la, const int32_t *b,
       int lb)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, a, la, s.a, false) || !load_blob(s, b, lb, s.b, false))
            return CIPHER_E_HEADER;
        if (which == 0) {
            s.evaluator->add(s.a, s.b, s.r);
        } else if (which == 1) {
            s.evaluator->sub(s.a, s.b, s.r);
        } else {
            s.evaluator->multiply(s.a, s.b, s.r);
            s.evaluator->relinearize_inplace(s.r, s.relin_keys);
        }
        *used = store_blob(s, s.r, out);
        return CIPHER_OK;
    });
}

int mul_int(void *state, int32_t *out, int *used, const int32_t *a, int la, int64_t v)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, a, la, s.a, false))
            return CIPHER_E_HEADER;
        mpz_t z;
        mpz_init(z);
        cipher_mpz_set_i64(z, v);
        set_plain(s, z);
        mpz_clear(z);
        s.evaluator->multiply_plain(s.a, s.pt, s.r);
        *used = store_blob(s, s.r, out);
        return CIPHER_OK;
    });
}

const cipher_backend table = [] {
    cipher_backend t{};
    t.abi_version = CIPHER_BACKEND_ABI;
    t.name = "seal-bfv";
    t.scheme_tag = CIPHER_SCHEME_SEAL_BFV;
    t.capabilities = CIPHER_CAP_ENCRYPTED | CIPHER_CAP_ADD | CIPHER_CAP_SUB | CIPHER_CAP_MUL |
                     CIPHER_CAP_MUL_INT | CIPHER_CAP_PUBLIC_ENCRYPT;
    t.create = create;
    t.destroy = destroy;
    t.plaintext_modulus = plaintext_modulus;
    t.public_names = public_names;
    t.key_value = key_value;
    t.blob_limbs = blob_limbs;
    t.blob_encrypt = encrypt;
    t.blob_decrypt = decrypt;
    t.blob_op = op;
    t.blob_mul_int = mul_int;
    t.message = message;
    return t;
}();

} // namespace

extern "C" __attribute__((visibility("default"))) const cipher_backend *encdyn_cipher_backend(void)
{
    return &table;
}
