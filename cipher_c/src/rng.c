/* rng.c - the dispatcher's random streams (ChaCha20 keyed by a seed or by OS
 * entropy) and the services table handed to backends. */
#include "internal.h"

#include <sodium.h>
#include <string.h>

static const unsigned char chacha_nonce[crypto_stream_chacha20_NONCEBYTES];
static const unsigned char zero_block[RNG_BUFFER_BYTES];

int rng_init(cipher_rng *rng, const char *label, int has_seed, uint64_t seed)
{
    return rng_init_stream(rng, label, "", has_seed, seed);
}

int rng_init_stream(cipher_rng *rng, const char *label, const char *stream, int has_seed, uint64_t seed)
{
    if (has_seed) {
        /* key = BLAKE2b-256(label || seed as 8 little-endian bytes || stream): the default
         * stream "" hashes exactly what it did before streams existed (golden tests), and
         * streams of one seed differ in what follows the fixed-length seed */
        unsigned char le[8];
        for (int i = 0; i < 8; i++)
            le[i] = (unsigned char)(seed >> (8 * i));
        crypto_generichash_state st;
        if (crypto_generichash_init(&st, NULL, 0, sizeof rng->key) != 0 ||
            crypto_generichash_update(&st, (const unsigned char *)label, strlen(label)) != 0 ||
            crypto_generichash_update(&st, le, sizeof le) != 0 ||
            crypto_generichash_update(&st, (const unsigned char *)stream, strlen(stream)) != 0 ||
            crypto_generichash_final(&st, rng->key, sizeof rng->key) != 0)
            return CIPHER_E_RANDOM;
    } else {
        randombytes_buf(rng->key, sizeof rng->key);
    }
    rng->block = 0;
    rng->pos = RNG_BUFFER_BYTES;
    return CIPHER_OK;
}

void rng_wipe(cipher_rng *rng)
{
    sodium_memzero(rng, sizeof *rng);
}

static int rng_refill(cipher_rng *rng)
{
    if (crypto_stream_chacha20_xor_ic(rng->buf, zero_block, RNG_BUFFER_BYTES, chacha_nonce,
                                      rng->block, rng->key) != 0)
        return CIPHER_E_RANDOM;
    rng->block += RNG_BUFFER_BYTES / 64;
    rng->pos = 0;
    return CIPHER_OK;
}

int rng_bytes(cipher_rng *rng, void *buf, size_t len)
{
    unsigned char *out = buf;
    while (len > 0) {
        if (rng->pos == RNG_BUFFER_BYTES) {
            int rc = rng_refill(rng);
            if (rc != CIPHER_OK)
                return rc;
        }
        size_t take = RNG_BUFFER_BYTES - rng->pos;
        if (take > len)
            take = len;
        memcpy(out, rng->buf + rng->pos, take);
        rng->pos += take;
        out += take;
        len -= take;
    }
    return CIPHER_OK;
}

/* out = a uniformly random integer of at most `bits` bits. */
static int random_bits(cipher_rng *rng, mpz_ptr out, size_t bits)
{
    unsigned char buf[CIPHER_RANDOM_MAX_BITS / 8];
    size_t nbytes = (bits + 7) / 8;
    int rc = rng_bytes(rng, buf, nbytes);
    if (rc != CIPHER_OK)
        return rc;
    if (bits % 8)
        buf[0] &= (unsigned char)((1u << (bits % 8)) - 1);
    mpz_import(out, nbytes, 1, 1, 0, 0, buf);
    sodium_memzero(buf, nbytes);
    return CIPHER_OK;
}

int rng_below(cipher_rng *rng, mpz_ptr out, mpz_srcptr bound)
{
    if (mpz_sgn(bound) <= 0)
        return CIPHER_E_PARAM;
    size_t bits = mpz_sizeinbase(bound, 2);
    if (bits > CIPHER_RANDOM_MAX_BITS)
        return CIPHER_E_PARAM;
    /* rejection sampling: each draw is accepted with probability > 1/2 */
    do {
        int rc = random_bits(rng, out, bits);
        if (rc != CIPHER_OK)
            return rc;
    } while (mpz_cmp(out, bound) >= 0);
    return CIPHER_OK;
}

int rng_prime(cipher_rng *rng, mpz_ptr out, int bits)
{
    if (bits < 2 || bits > CIPHER_RANDOM_MAX_BITS)
        return CIPHER_E_PARAM;
    for (int attempt = 0; attempt < 1000; attempt++) {
        int rc = random_bits(rng, out, (size_t)bits);
        if (rc != CIPHER_OK)
            return rc;
        mpz_setbit(out, (mp_bitcnt_t)bits - 1);
        /* odd candidate, so the result is odd: a 2-bit prime is 3, never 2
         * (an even kappa makes the centred decoding asymmetric). From 3 bits
         * on the primes drawn are unchanged: an even candidate is no prime. */
        mpz_setbit(out, 0);
        /* the first prime >= the candidate; retry if it spills into bits+1 */
        mpz_sub_ui(out, out, 1);
        mpz_nextprime(out, out);
        if (mpz_sizeinbase(out, 2) == (size_t)bits)
            return CIPHER_OK;
    }
    return CIPHER_E_RANDOM;
}

const cipher_services cipher_services_table = {
    .abi_version = CIPHER_BACKEND_ABI,
    .random_bytes = rng_bytes,
    .random_below = rng_below,
    .random_prime = rng_prime,
};
