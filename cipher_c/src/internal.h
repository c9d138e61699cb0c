/* internal.h - shared between the dispatcher's translation units. */
#ifndef ENCDYN_CIPHER_INTERNAL_H
#define ENCDYN_CIPHER_INTERNAL_H

#include <stdint.h>

#include "cipher_backend.h"

#define RNG_BUFFER_BYTES 256

struct cipher_rng {
    unsigned char key[32];
    uint64_t block; /* ChaCha20 block counter of the next refill */
    unsigned char buf[RNG_BUFFER_BYTES];
    size_t pos; /* bytes of buf already used */
};

/* label distinguishes the streams of one seed (key generation, noise). */
int rng_init(cipher_rng *rng, const char *label, int has_seed, uint64_t seed);
void rng_wipe(cipher_rng *rng);
int rng_bytes(cipher_rng *rng, void *buf, size_t len);
int rng_below(cipher_rng *rng, mpz_ptr out, mpz_srcptr bound);
int rng_prime(cipher_rng *rng, mpz_ptr out, int bits);

extern const cipher_services cipher_services_table;

#endif
