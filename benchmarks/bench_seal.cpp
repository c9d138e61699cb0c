/*
 * bench_seal.cpp - the SEAL backends through the cipher ABI beside SEAL called directly, in the
 * same run, on the same parameters (the backend's own rule, seal_common.hpp): per operation the
 * median of a few calls, in ns. Run by benchmarks/bench_cipher.py; one line per measurement:
 *   seal <scheme> <N> <op> <abi ns> <direct ns>
 *   bench_seal [quick]
 */
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <vector>

#include "../cipher_c/backends/seal_common.hpp"

namespace {

double median_ns(const std::function<void()> &fn, int samples)
{
    std::vector<double> t;
    fn();
    for (int i = 0; i < samples; i++) {
        auto t0 = std::chrono::steady_clock::now();
        fn();
        t.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

void must(int rc, cipher_ctx *ctx, const char *what)
{
    if (rc != CIPHER_OK) {
        std::fprintf(stderr, "%s: %s\n", what, cipher_last_error(ctx));
        std::exit(1);
    }
}

/* SEAL directly: the parameters the backend's rule chooses, public-key encryption, and for
 * CKKS a rescale after each product, as the backend does. */
struct Direct {
    std::unique_ptr<seal::SEALContext> context;
    std::unique_ptr<seal::KeyGenerator> keygen;
    seal::PublicKey pk;
    seal::RelinKeys rk;
    std::unique_ptr<seal::Encryptor> enc;
    std::unique_ptr<seal::Decryptor> dec;
    std::unique_ptr<seal::Evaluator> ev;
    std::unique_ptr<seal::CKKSEncoder> encoder;

    Direct(seal::scheme_type scheme, const cipher_params &p)
    {
        std::vector<int> primes;
        char err[256];
        int log_n = encdyn_seal::choose_ring(&p, primes, err, sizeof err);
        if (scheme == seal::scheme_type::ckks)
            encdyn_seal::ckks_chain(&p, primes, err, sizeof err);
        std::size_t n = std::size_t(1) << log_n;
        seal::EncryptionParameters parms(scheme);
        parms.set_poly_modulus_degree(n);
        parms.set_coeff_modulus(seal::CoeffModulus::Create(n, primes));
        if (scheme == seal::scheme_type::bfv)
            parms.set_plain_modulus(std::uint64_t(1) << p.rho);
        context = std::make_unique<seal::SEALContext>(parms, true, seal::sec_level_type::tc128);
        keygen = std::make_unique<seal::KeyGenerator>(*context);
        keygen->create_public_key(pk);
        keygen->create_relin_keys(rk);
        enc = std::make_unique<seal::Encryptor>(*context, pk);
        dec = std::make_unique<seal::Decryptor>(*context, keygen->secret_key());
        ev = std::make_unique<seal::Evaluator>(*context);
        if (scheme == seal::scheme_type::ckks)
            encoder = std::make_unique<seal::CKKSEncoder>(*context);
    }
};

void bench(const char *scheme, int rho, int rho_prime, int samples)
{
    cipher_params p{};
    p.lambda = 128;
    p.rho = rho;
    p.rho_prime = rho_prime;
    p.resolution = 0.005;
    p.has_seed = 1;
    p.seed = 1;
    cipher_ctx *ctx = nullptr;
    char err[CIPHER_ERROR_BYTES];
    if (cipher_create(&ctx, scheme, &p, err, sizeof err) != CIPHER_OK) {
        std::fprintf(stderr, "%s: %s\n", scheme, err);
        std::exit(1);
    }
    bool ckks = std::strcmp(scheme, "seal-ckks") == 0;
    Direct d(ckks ? seal::scheme_type::ckks : seal::scheme_type::bfv, p);
    int n = cipher_ct_limbs(ctx);
    std::size_t limbs = static_cast<std::size_t>(n);
    std::vector<int32_t> a(limbs), b(limbs), r(limbs);
    must(cipher_encrypt(ctx, 0.75, 1, a.data(), n), ctx, "encrypt");
    must(cipher_encrypt(ctx, -0.5, 1, b.data(), n), ctx, "encrypt");
    double x = 0;
    std::size_t ring = d.context->first_context_data()->parms().poly_modulus_degree();

    seal::Plaintext pt, pt_int;
    seal::Ciphertext ca, cb, cr;
    if (ckks) {
        d.encoder->encode(0.75, std::ldexp(1.0, rho), pt);
        d.encoder->encode(3.0, 1.0, pt_int);
    } else {
        pt.resize(1);
        pt[0] = 150;
        pt_int.resize(1);
        pt_int[0] = 3;
    }
    d.enc->encrypt(pt, ca);
    d.enc->encrypt(pt, cb);
    auto row = [&](const char *op, const std::function<void()> &abi, const std::function<void()> &direct) {
        std::printf("seal\t%s\t%zu\t%s\t%.0f\t%.0f\n", scheme, ring, op, median_ns(abi, samples),
                    median_ns(direct, samples));
        std::fflush(stdout);
    };
    row("encrypt", [&] { must(cipher_encrypt(ctx, 0.75, 1, r.data(), n), ctx, "encrypt"); },
        [&] { d.enc->encrypt(pt, cr); });
    row("add", [&] { must(cipher_add(ctx, a.data(), b.data(), r.data(), n), ctx, "add"); },
        [&] { d.ev->add(ca, cb, cr); });
    row("mul", [&] { must(cipher_mul(ctx, a.data(), b.data(), r.data(), n), ctx, "mul"); },
        [&] {
            d.ev->multiply(ca, cb, cr);
            d.ev->relinearize_inplace(cr, d.rk);
            if (ckks)
                d.ev->rescale_to_next_inplace(cr);
        });
    row("mul_int", [&] { must(cipher_mul_int(ctx, a.data(), 3, r.data(), n), ctx, "mul_int"); },
        [&] { d.ev->multiply_plain(ca, pt_int, cr); });
    row("decrypt", [&] { must(cipher_decrypt(ctx, a.data(), n, &x, nullptr), ctx, "decrypt"); },
        [&] {
            d.dec->decrypt(ca, pt);
            if (ckks) {
                std::vector<double> v;
                d.encoder->decode(pt, v);
            }
        });
    cipher_free(ctx);
}

} // namespace

int main(int argc, char **argv)
{
    bool quick = argc > 1 && std::strcmp(argv[1], "quick") == 0;
    /* the rings 4096, 8192, 16384 at the largest 128-bit modulus of each (SEAL's bound) */
    const int moduli[] = {109, 218, 438};
    for (int i = 0; i < 3; i++) {
        int samples = quick ? 3 : (i == 2 ? 5 : 9);
        bench("seal-bfv", i == 0 ? 20 : 32, moduli[i], samples);
        bench("seal-ckks", i == 0 ? 28 : 40, moduli[i], samples);
    }
    return 0;
}
