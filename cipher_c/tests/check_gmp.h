/* check_gmp.h - key values as GMP integers, for the C tests that check keys
 * against arithmetic done in the test (secret ones need CIPHER_EXPOSE_KEY). */
#ifndef ENCDYN_CHECK_GMP_H
#define ENCDYN_CHECK_GMP_H

#include <gmp.h>

#include "check.h"

static inline void key_value(cipher_ctx *ctx, const char *which, int is_secret, mpz_t out)
{
    char buf[4096];
    int rc = is_secret ? cipher_secret_export(ctx, which, buf, sizeof buf)
                       : cipher_public_export(ctx, which, buf, sizeof buf);
    CHECK_OK(ctx, rc);
    mpz_set_str(out, rc == CIPHER_OK ? buf : "0", 10);
}

#endif
