/* check.h - the few assertions the C tests share. Each test binary counts
 * failures and exits non-zero if any check failed. */
#ifndef ENCDYN_CHECK_H
#define ENCDYN_CHECK_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cipher.h"

static int check_failures;

#define CHECK(cond)                                                                   \
    do {                                                                              \
        if (!(cond)) {                                                                \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
            check_failures++;                                                         \
        }                                                                             \
    } while (0)

/* expr must return `code` and, on failure, leave a message naming `word`. */
#define CHECK_FAILS(ctx, expr, code, word)                                                  \
    do {                                                                                    \
        int rc_ = (expr);                                                                   \
        if (rc_ != (code)) {                                                                \
            fprintf(stderr, "%s:%d: %s returned %d, expected %d (%s)\n", __FILE__, __LINE__, \
                    #expr, rc_, (code), cipher_last_error(ctx));                            \
            check_failures++;                                                               \
        } else if (!strstr(cipher_last_error(ctx), (word))) {                               \
            fprintf(stderr, "%s:%d: message '%s' does not mention '%s'\n", __FILE__,        \
                    __LINE__, cipher_last_error(ctx), (word));                              \
            check_failures++;                                                               \
        }                                                                                   \
    } while (0)

#define CHECK_OK(ctx, expr)                                                                 \
    do {                                                                                    \
        int rc_ = (expr);                                                                   \
        if (rc_ != CIPHER_OK) {                                                             \
            fprintf(stderr, "%s:%d: %s returned %d: %s\n", __FILE__, __LINE__, #expr, rc_,  \
                    cipher_last_error(ctx));                                                \
            check_failures++;                                                               \
        }                                                                                   \
    } while (0)

static inline cipher_params test_params(int lambda, int rho, int rho_prime, double resolution,
                                        int has_seed, uint64_t seed, unsigned flags)
{
    cipher_params p;
    memset(&p, 0, sizeof p);
    p.lambda = lambda;
    p.rho = rho;
    p.rho_prime = rho_prime;
    p.resolution = resolution;
    p.has_seed = has_seed;
    p.seed = seed;
    p.flags = flags;
    return p;
}

/* A context that must be created; exits the test if it cannot be. */
static inline cipher_ctx *test_ctx(const char *backend, cipher_params p)
{
    cipher_ctx *ctx = NULL;
    char err[CIPHER_ERROR_BYTES];
    int rc = cipher_create(&ctx, backend, &p, err, sizeof err);
    if (rc != CIPHER_OK) {
        fprintf(stderr, "cipher_create(%s) failed: %d %s\n", backend, rc, err);
        exit(2);
    }
    return ctx;
}

static inline int check_report(const char *name)
{
    if (check_failures)
        fprintf(stderr, "%s: %d check(s) failed\n", name, check_failures);
    else
        printf("%s: all checks passed\n", name);
    return check_failures ? 1 : 0;
}

#endif
