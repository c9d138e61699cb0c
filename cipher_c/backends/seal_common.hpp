/*
 * seal_common.hpp - what the SEAL backends (seal_bfv.cpp, seal_ckks.cpp) share: the
 * parameter rule, the random factory on the dispatcher's streams, the blob layout of a
 * SEAL ciphertext, and the state with its keys. Every entry point catches SEAL's
 * exceptions: nothing is thrown across the C ABI.
 *
 * Parameters (cipher_params): lambda = security level (128, 192, 256; anything else only
 * with CIPHER_INSECURE), rho = bits of the plaintext modulus t (BFV) or of the scale
 * (CKKS), rho_prime = bits of the whole coefficient modulus q. The ring dimension N is the
 * smallest power of two in [1024, 32768] whose HomomorphicEncryption.org bound at lambda
 * admits rho_prime bits (SEAL's CoeffModulus::MaxBitCount); SEAL's own check then runs at
 * lambda and its reason is returned when it refuses.
 *
 * Blob layout (limbs of the ciphertext value, cipher_backend.h ABI 3):
 *   [0] chain index of the ciphertext's level   [1] number of polynomials (2)
 *   [2] 1 if in NTT form                          [3..4] SEAL's scale (double, lo, hi)
 *   [5 ..) the coefficients, uint64 each as two limbs (lo, hi), SEAL's order
 */
#ifndef ENCDYN_SEAL_COMMON_HPP
#define ENCDYN_SEAL_COMMON_HPP

#include <cstring>
#include <memory>
#include <string>

#include "seal/seal.h"
#include "seal/util/blake2.h"

#include "cipher_backend.h"

namespace encdyn_seal {

constexpr int kMinLogN = 10, kMaxLogN = 15, kMaxPrimeBits = 60, kBlobHeader = 5;
/* primes of about 50 bits, at least three: for N = 4096 .. 16384 at the bound this is
 * SEAL's own CoeffModulus::BFVDefault (36/36/37, 43/43/44/44/44, 9 x 48-49 bits) */
constexpr int kPrimeBits = 50, kMinPrimes = 3;

/* SEAL's randomness comes from the dispatcher's stream the backend points it at: the key
 * stream while keys are made, the noise stream while encrypting, so a seed reproduces both
 * and every encryption draws fresh noise. */
class StreamFactory : public seal::UniformRandomGeneratorFactory {
public:
    explicit StreamFactory(const cipher_services *svc) : svc_(svc) {}
    cipher_rng *rng = nullptr;

protected:
    auto create_impl(seal::prng_seed_type) -> std::shared_ptr<seal::UniformRandomGenerator> override
    {
        seal::prng_seed_type seed;
        if (!rng || svc_->random_bytes(rng, seed.data(), sizeof seed) != CIPHER_OK)
            throw std::runtime_error("the random source failed");
        return std::make_shared<seal::Blake2xbPRNG>(seed);
    }

private:
    const cipher_services *svc_;
};

/* Public values by name (cipher_public_export, cipher_key_bits): the key hash (in the key id),
 * and what `encdyn cipher info` reports: the security level SEAL checked (0: none), the ring
 * dimension N, bits of the whole coefficient modulus q and of its data part (q without the
 * special prime), the levels (products a fresh ciphertext allows in CKKS; BFV: 0), and the
 * sizes in bytes of SEAL's own serialization of the public, relinearization and secret keys. */
inline const char *const kValueNames[] = {"key_hash", "security", "N", "q_bits", "data_bits",
                                          "levels", "public_key_bytes", "relin_keys_bytes",
                                          "secret_key_bytes"};
constexpr int kValueCount = int(sizeof kValueNames / sizeof kValueNames[0]);

struct State {
    std::shared_ptr<StreamFactory> factory;
    std::unique_ptr<seal::SEALContext> context;
    seal::SecretKey secret_key;
    seal::PublicKey public_key;
    seal::RelinKeys relin_keys;
    std::unique_ptr<seal::Encryptor> encryptor;
    std::unique_ptr<seal::Decryptor> decryptor;
    std::unique_ptr<seal::Evaluator> evaluator;
    std::unique_ptr<seal::CKKSEncoder> encoder; /* CKKS only */
    seal::Ciphertext a, b, r; /* scratch */
    seal::Plaintext pt;
    mpz_t t;       /* BFV: the plaintext modulus; CKKS: the bound the verdicts use */
    mpz_t values[kValueCount]; /* kValueNames' values */
    int log_n = 0, q_bits = 0, data_bits = 0, blob_limbs = 0, security = 0, rho = 0;
    bool has_secret = false, diagnose = false;
    std::string msg;
    std::vector<unsigned char> bytes[3]; /* public_key, relin_keys, secret_key as saved */

    State() { mpz_init(t); for (auto &v : values) mpz_init(v); }
    ~State() { mpz_clear(t); for (auto &v : values) mpz_clear(v); }
};

inline seal::sec_level_type level_of(int lambda)
{
    return lambda == 128 ? seal::sec_level_type::tc128
         : lambda == 192 ? seal::sec_level_type::tc192
         : lambda == 256 ? seal::sec_level_type::tc256
                         : seal::sec_level_type::none;
}

/* The parameter rule of the header comment: N, and the prime sizes of q: as equal as they can
 * be, ceil(rho_prime / 50) of them and at least three (the last is SEAL's special prime for
 * relinearization, the others carry the ciphertext). */
inline int choose_ring(const cipher_params *p, std::vector<int> &primes, char *err, size_t errlen)
{
    seal::sec_level_type level = level_of(p->lambda);
    if (level == seal::sec_level_type::none && !(p->flags & CIPHER_INSECURE)) {
        snprintf(err, errlen, "lambda = %d: SEAL checks 128, 192 or 256 bits of security "
                 "(HomomorphicEncryption.org); anything else only with the insecure flag",
                 p->lambda);
        return -1;
    }
    int log_n = kMaxLogN;
    for (int l = kMinLogN; l <= kMaxLogN; l++) {
        int max_bits = seal::CoeffModulus::MaxBitCount(std::size_t(1) << l,
                           level == seal::sec_level_type::none ? seal::sec_level_type::tc128 : level);
        if (level == seal::sec_level_type::none || p->rho_prime <= max_bits) {
            log_n = l;
            break;
        }
    }
    int k = (p->rho_prime + kPrimeBits - 1) / kPrimeBits;
    if (k < kMinPrimes)
        k = kMinPrimes;
    primes.assign(std::size_t(k), p->rho_prime / k);
    for (int i = 0; i < p->rho_prime % k; i++)
        primes[std::size_t(k - 1 - i)]++;
    return log_n;
}

/* CKKS's chain instead: L primes of rho bits (one per rescaling, so L levels of products)
 * between a first and a special prime of equal size e = (rho_prime - L rho) / 2, as many L as
 * keep e within [rho + 8, 60]: values up to 2^(e - rho - 1) in magnitude. */
inline int ckks_chain(const cipher_params *p, std::vector<int> &primes, char *err, size_t errlen)
{
    int levels = (p->rho_prime - 2 * (p->rho + 8)) / p->rho;
    while (levels > 0 && (p->rho_prime - levels * p->rho) / 2 > kMaxPrimeBits)
        levels++;
    if (levels < 1 || (p->rho_prime - levels * p->rho) / 2 > kMaxPrimeBits) {
        snprintf(err, errlen, "rho_prime = %d, rho = %d: no CKKS chain with a level (needs "
                 "rho_prime >= 3 rho + 16 = %d)", p->rho_prime, p->rho, 3 * p->rho + 16);
        return -1;
    }
    int edge = (p->rho_prime - levels * p->rho) / 2;
    primes.assign(std::size_t(levels + 2), p->rho);
    primes.front() = primes.back() = edge;
    return 0;
}

/* Make the SEAL context for the rule's N and primes, or fail with SEAL's reason. */
inline int make_context(State &s, seal::scheme_type scheme, const cipher_params *p,
                        const cipher_services *svc, char *err, size_t errlen)
{
    std::vector<int> primes;
    int log_n = choose_ring(p, primes, err, errlen);
    if (log_n < 0 || (scheme == seal::scheme_type::ckks && ckks_chain(p, primes, err, errlen) < 0))
        return CIPHER_E_PARAM;
    std::size_t n = std::size_t(1) << log_n;
    seal::EncryptionParameters parms(scheme);
    parms.set_poly_modulus_degree(n);
    try {
        parms.set_coeff_modulus(seal::CoeffModulus::Create(n, primes));
    } catch (const std::exception &e) {
        snprintf(err, errlen, "rho_prime = %d: no coefficient modulus of %zu primes for N = %zu (%s)",
                 p->rho_prime, primes.size(), n, e.what());
        return CIPHER_E_PARAM;
    }
    if (scheme == seal::scheme_type::bfv)
        parms.set_plain_modulus(std::uint64_t(1) << p->rho);
    s.factory = std::make_shared<StreamFactory>(svc);
    parms.set_random_generator(s.factory);
    s.context = std::make_unique<seal::SEALContext>(parms, true, level_of(p->lambda));
    if (!s.context->parameters_set()) {
        snprintf(err, errlen, "lambda = %d, rho = %d, rho_prime = %d (N = %zu): SEAL refuses the "
                 "parameters: %s", p->lambda, p->rho, p->rho_prime, n,
                 s.context->parameter_error_message());
        return CIPHER_E_PARAM;
    }
    auto top = s.context->first_context_data();
    s.log_n = log_n;
    s.q_bits = s.context->key_context_data()->total_coeff_modulus_bit_count();
    s.data_bits = top->total_coeff_modulus_bit_count();
    s.security = p->lambda;
    s.rho = p->rho;
    s.diagnose = (p->flags & CIPHER_DIAGNOSE) != 0;
    s.blob_limbs = kBlobHeader + 2 * 2 * int(n) * int(top->parms().coeff_modulus().size());
    return CIPHER_OK;
}

/* The encryptor, decryptor (a key holder's state only) and evaluator of the keys in s. */
inline void make_tools(State &s)
{
    s.encryptor = std::make_unique<seal::Encryptor>(*s.context, s.public_key);
    if (s.has_secret)
        s.decryptor = std::make_unique<seal::Decryptor>(*s.context, s.secret_key);
    s.evaluator = std::make_unique<seal::Evaluator>(*s.context);
    if (s.context->first_context_data()->parms().scheme() == seal::scheme_type::ckks)
        s.encoder = std::make_unique<seal::CKKSEncoder>(*s.context);
}

/* Keys from the key stream. */
inline void make_keys(State &s, cipher_rng *key_rng)
{
    s.factory->rng = key_rng;
    seal::KeyGenerator keygen(*s.context);
    s.secret_key = keygen.secret_key();
    keygen.create_public_key(s.public_key);
    keygen.create_relin_keys(s.relin_keys);
    s.factory->rng = nullptr;
    s.has_secret = true;
}

/* Key-file byte values: SEAL's own serialization (uncompressed; SEAL's load checks each
 * object against the context). */
inline const char *const public_blob_names[] = {"public_key", "relin_keys", nullptr};
inline const char *const secret_blob_names[] = {"secret_key", nullptr};

template <class T>
void save_bytes(const T &object, std::vector<unsigned char> &out)
{
    auto none = seal::compr_mode_type::none;
    out.resize(std::size_t(object.save_size(none)));
    out.resize(std::size_t(object.save(reinterpret_cast<seal::seal_byte *>(out.data()), out.size(), none)));
}

inline void put_u64(int32_t *dst, std::uint64_t v)
{
    dst[0] = int32_t(std::uint32_t(v));
    dst[1] = int32_t(std::uint32_t(v >> 32));
}

inline std::uint64_t get_u64(const int32_t *src)
{
    return std::uint64_t(std::uint32_t(src[0])) | (std::uint64_t(std::uint32_t(src[1])) << 32);
}

/* ct to blob limbs; returns the limbs used. */
inline int store_blob(const State &s, const seal::Ciphertext &ct, int32_t *out)
{
    auto data = s.context->get_context_data(ct.parms_id());
    out[0] = int32_t(data->chain_index());
    out[1] = int32_t(ct.size());
    out[2] = ct.is_ntt_form() ? 1 : 0;
    std::uint64_t scale_bits;
    double scale = ct.scale();
    std::memcpy(&scale_bits, &scale, sizeof scale_bits);
    put_u64(out + 3, scale_bits);
    std::size_t count = ct.dyn_array().size();
    const std::uint64_t *c = ct.data();
    for (std::size_t i = 0; i < count; i++)
        put_u64(out + kBlobHeader + 2 * i, c[i]);
    return kBlobHeader + 2 * int(count);
}

/* blob limbs to ct, checked: a level of this key, two polynomials, SEAL's own validity
 * check (every coefficient below its prime); false with s.msg set otherwise. */
inline bool load_blob(State &s, const int32_t *in, int used, seal::Ciphertext &ct, bool ntt)
{
    if (used < kBlobHeader) {
        s.msg = "ciphertext blob of " + std::to_string(used) + " limbs is shorter than its header";
        return false;
    }
    auto data = s.context->first_context_data();
    while (data && data->chain_index() != std::size_t(std::uint32_t(in[0])))
        data = data->next_context_data();
    if (!data) {
        s.msg = "ciphertext level " + std::to_string(in[0]) + " is not a level of this key";
        return false;
    }
    std::size_t n = data->parms().poly_modulus_degree(), k = data->parms().coeff_modulus().size();
    if (in[1] != 2 || in[2] != (ntt ? 1 : 0) || std::size_t(used) != kBlobHeader + 2 * 2 * n * k) {
        s.msg = "ciphertext blob: " + std::to_string(in[1]) + " polynomials, ntt flag " +
                std::to_string(in[2]) + ", " + std::to_string(used) + " limbs (expected 2, " +
                std::to_string(ntt ? 1 : 0) + ", " + std::to_string(kBlobHeader + 4 * n * k) + ")";
        return false;
    }
    ct.resize(*s.context, data->parms_id(), 2);
    ct.is_ntt_form() = ntt;
    std::uint64_t scale_bits = get_u64(in + 3);
    std::memcpy(&ct.scale(), &scale_bits, sizeof scale_bits);
    std::uint64_t *c = ct.data();
    for (std::size_t i = 0; i < 2 * n * k; i++)
        c[i] = get_u64(in + kBlobHeader + 2 * i);
    if (!seal::is_valid_for(ct, *s.context)) {
        s.msg = "ciphertext is not valid for this key (a coefficient at or above its prime, or a "
                "bad scale)";
        return false;
    }
    return true;
}

/* Run f, turning any exception into CIPHER_E_RANGE with SEAL's message kept in s.msg. */
template <class F>
int guarded(State &s, int code, F f)
{
    try {
        s.msg.clear();
        return f();
    } catch (const std::bad_alloc &) {
        s.msg = "out of memory";
        return CIPHER_E_NOMEM;
    } catch (const std::exception &e) {
        s.msg = e.what();
        return code;
    }
}

/* The backend's create(): check_params (the scheme's own ranges of rho and rho_prime), the
 * context and keys, then finish (the scheme's bound t), and the key hash: BLAKE2b-128 of the
 * public key's coefficients, so the key id (and the fingerprint in ct[3]) tells one key from
 * another of the same parameters. */
/* What differs between the schemes (seal_bfv.cpp, seal_ckks.cpp); the members below are
 * shared. */
struct Scheme {
    seal::scheme_type type;
    bool ntt; /* ciphertexts in NTT form (CKKS) */
    bool (*check)(const cipher_params *p, char *err, size_t errlen);
    void (*finish)(const cipher_params *p, State &s); /* sets the bound t */
    void (*encode)(State &s, mpz_srcptr m, double x); /* s.pt for encrypt */
    void (*encode_int)(State &s, int64_t v);          /* s.pt for mul_int */
    /* the plaintext s.pt of the ciphertext s.a to m (exact) or x (approximate) */
    void (*decode)(State &s, mpz_ptr m, double *x, int *noise_bits);
    int (*prepare)(State &s, int which); /* s.a, s.b before an operation; NULL: nothing */
    void (*after_mul)(State &s);         /* after a product's relinearization; NULL: nothing */
};

template <class Keys>
int create_state(void **out, const Scheme &scheme, const cipher_params *p, const cipher_services *svc,
                 char *err, size_t errlen, Keys keys)
{
    *out = nullptr;
    if (!scheme.check(p, err, errlen))
        return CIPHER_E_PARAM;
    try {
        auto s = std::make_unique<State>();
        int rc = make_context(*s, scheme.type, p, svc, err, errlen);
        if (rc != CIPHER_OK)
            return rc;
        rc = keys(*s);
        if (rc != CIPHER_OK)
            return rc;
        make_tools(*s);
        scheme.finish(p, *s);
        unsigned char h[16];
        const auto &pk = s->public_key.data();
        blake2b(h, sizeof h, pk.data(), pk.dyn_array().size() * sizeof(std::uint64_t), nullptr, 0);
        mpz_import(s->values[0], sizeof h, 1, 1, 0, 0, h);
        auto none = seal::compr_mode_type::none;
        const std::int64_t sizes[] = {
            p->lambda == 128 || p->lambda == 192 || p->lambda == 256 ? p->lambda : 0,
            std::int64_t(1) << s->log_n, s->q_bits, s->data_bits,
            scheme.type == seal::scheme_type::ckks
                ? std::int64_t(s->context->first_context_data()->chain_index()) : 0,
            s->public_key.save_size(none), s->relin_keys.save_size(none),
            s->has_secret ? s->secret_key.save_size(none) : 0};
        for (int i = 1; i < kValueCount; i++)
            cipher_mpz_set_i64(s->values[i], sizes[i - 1]);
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

/* A backend's create(): keys from the key stream. */
inline int create(const Scheme &scheme, void **out, const cipher_params *p, const cipher_services *svc,
                  cipher_rng *key_rng, char *err, size_t errlen)
{
    return create_state(out, scheme, p, svc, err, errlen, [key_rng](State &s) {
        make_keys(s, key_rng);
        return CIPHER_OK;
    });
}

/* A backend's load_blobs(): the keys of a key file, checked by SEAL against the parameters'
 * context; the file's key hash must be that of the public key it holds. */
inline int load(const Scheme &scheme, void **out, const cipher_params *p, const cipher_services *svc,
                mpz_srcptr const *values, const unsigned char *const *blobs, const size_t *lens,
                int secret, char *err, size_t errlen)
{
    auto bytes = [](const unsigned char *b) { return reinterpret_cast<const seal::seal_byte *>(b); };
    int rc = create_state(out, scheme, p, svc, err, errlen, [&](State &s) {
        s.public_key.load(*s.context, bytes(blobs[0]), lens[0]);
        s.relin_keys.load(*s.context, bytes(blobs[1]), lens[1]);
        if (secret)
            s.secret_key.load(*s.context, bytes(blobs[2]), lens[2]);
        s.has_secret = secret != 0;
        return CIPHER_OK;
    });
    if (rc == CIPHER_OK && mpz_cmp(static_cast<State *>(*out)->values[0], values[0]) != 0) {
        delete static_cast<State *>(*out);
        *out = nullptr;
        snprintf(err, errlen, "key_hash does not match the public key in the file");
        return CIPHER_E_PARAM;
    }
    return rc;
}

/* The table's create and load_blobs members for one scheme. */
template <const Scheme &S>
int create_for(void **out, const cipher_params *p, const cipher_services *svc, cipher_rng *key_rng,
               char *err, size_t errlen)
{
    return create(S, out, p, svc, key_rng, err, errlen);
}

template <const Scheme &S>
int load_for(void **out, const cipher_params *p, const cipher_services *svc, mpz_srcptr const *values,
             const unsigned char *const *blobs, const size_t *lens, int secret, char *err, size_t errlen)
{
    return load(S, out, p, svc, values, blobs, lens, secret, err, errlen);
}

inline int blob_value(void *state, const char *which, const unsigned char **data, size_t *len)
{
    State &s = *static_cast<State *>(state);
    const char *const names[] = {"public_key", "relin_keys", "secret_key"};
    for (int i = 0; i < 3; i++) {
        if (std::strcmp(which, names[i]) != 0 || (i == 2 && !s.has_secret))
            continue;
        return guarded(s, CIPHER_E_NOMEM, [&] {
            if (s.bytes[i].empty()) {
                if (i == 0)
                    save_bytes(s.public_key, s.bytes[i]);
                else if (i == 1)
                    save_bytes(s.relin_keys, s.bytes[i]);
                else
                    save_bytes(s.secret_key, s.bytes[i]);
            }
            *data = s.bytes[i].data();
            *len = s.bytes[i].size();
            return CIPHER_OK;
        });
    }
    return CIPHER_E_PARAM;
}

inline mpz_srcptr plaintext_modulus(void *state)
{
    return static_cast<State *>(state)->t;
}

inline const char *const public_names[] = {"key_hash", nullptr};

inline mpz_srcptr key_value(void *state, const char *which, int)
{
    State *s = static_cast<State *>(state);
    for (int i = 0; i < kValueCount; i++)
        if (std::strcmp(which, kValueNames[i]) == 0)
            return s->values[i];
    return nullptr;
}

inline int blob_limbs(void *state)
{
    return static_cast<State *>(state)->blob_limbs;
}

/* Encrypt the plaintext s.pt with noise from noise_rng into out. */
inline int encrypt_pt(State &s, int32_t *out, int *used, cipher_rng *noise_rng)
{
    s.factory->rng = noise_rng;
    s.encryptor->encrypt(s.pt, s.r);
    s.factory->rng = nullptr;
    *used = store_blob(s, s.r, out);
    return CIPHER_OK;
}

template <const Scheme &S>
int encrypt_for(void *state, int32_t *out, int *used, mpz_srcptr m, double x, cipher_rng *noise_rng)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        S.encode(s, m, x);
        return encrypt_pt(s, out, used, noise_rng);
    });
}

template <const Scheme &S>
int decrypt_for(void *state, mpz_ptr m, double *x, int *noise_bits, const int32_t *in, int used)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, in, used, s.a, S.ntt))
            return CIPHER_E_HEADER;
        s.decryptor->decrypt(s.a, s.pt);
        S.decode(s, m, x, noise_bits);
        return CIPHER_OK;
    });
}

/* op: 0 add, 1 sub, 2 mul (relinearized). */
template <const Scheme &S>
int op_for(void *state, int which, int32_t *out, int *used, const int32_t *a, int la, const int32_t *b,
           int lb)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, a, la, s.a, S.ntt) || !load_blob(s, b, lb, s.b, S.ntt))
            return CIPHER_E_HEADER;
        int rc = S.prepare ? S.prepare(s, which) : CIPHER_OK;
        if (rc != CIPHER_OK)
            return rc;
        if (which == 0) {
            s.evaluator->add(s.a, s.b, s.r);
        } else if (which == 1) {
            s.evaluator->sub(s.a, s.b, s.r);
        } else {
            s.evaluator->multiply(s.a, s.b, s.r);
            s.evaluator->relinearize_inplace(s.r, s.relin_keys);
            if (S.after_mul)
                S.after_mul(s);
        }
        *used = store_blob(s, s.r, out);
        return CIPHER_OK;
    });
}

template <const Scheme &S>
int mul_int_for(void *state, int32_t *out, int *used, const int32_t *a, int la, int64_t v)
{
    State &s = *static_cast<State *>(state);
    return guarded(s, CIPHER_E_RANGE, [&] {
        if (!load_blob(s, a, la, s.a, S.ntt))
            return CIPHER_E_HEADER;
        S.encode_int(s, v);
        s.evaluator->multiply_plain(s.a, s.pt, s.r);
        *used = store_blob(s, s.r, out);
        return CIPHER_OK;
    });
}

inline const char *message(void *state)
{
    return static_cast<State *>(state)->msg.c_str();
}

inline void destroy(void *state)
{
    delete static_cast<State *>(state);
}

/* The table every SEAL backend exports. */
template <const Scheme &S>
cipher_backend make_table(const char *name, int tag, unsigned caps)
{
    cipher_backend t{};
    t.abi_version = CIPHER_BACKEND_ABI;
    t.name = name;
    t.scheme_tag = tag;
    t.capabilities = caps | CIPHER_CAP_ENCRYPTED | CIPHER_CAP_ADD | CIPHER_CAP_SUB |
                     CIPHER_CAP_MUL | CIPHER_CAP_MUL_INT | CIPHER_CAP_PUBLIC_ENCRYPT;
    t.create = create_for<S>;
    t.destroy = destroy;
    t.plaintext_modulus = plaintext_modulus;
    t.public_names = public_names;
    t.key_value = key_value;
    t.blob_limbs = blob_limbs;
    t.blob_encrypt = encrypt_for<S>;
    t.blob_decrypt = decrypt_for<S>;
    t.blob_op = op_for<S>;
    t.blob_mul_int = mul_int_for<S>;
    t.message = message;
    t.public_blob_names = public_blob_names;
    t.secret_blob_names = secret_blob_names;
    t.blob_value = blob_value;
    t.load_blobs = load_for<S>;
    return t;
}

} // namespace encdyn_seal

#define ENCDYN_SEAL_EXPORT(table)                                                              \
    extern "C" __attribute__((visibility("default"))) const cipher_backend *encdyn_cipher_backend( \
        void)                                                                                  \
    {                                                                                          \
        return &(table);                                                                       \
    }

#endif
