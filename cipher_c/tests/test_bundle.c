/* Loads libcipher.so from the directory given as argv[1] (a copy of the
 * build's lib directory) with dlopen only, runs one dyer computation, and
 * checks that GMP and libsodium were loaded from that directory: the bundle
 * works without LD_LIBRARY_PATH and without the system's copies. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

#include "cipher.h"

static int fail(const char *what)
{
    fprintf(stderr, "test_bundle: %s\n", what);
    return 1;
}

/* Is `name` mapped into this process, and from `dir`? */
static int mapped_from(const char *dir, const char *name)
{
    FILE *maps = fopen("/proc/self/maps", "r");
    char line[8192];
    int ok = 0, elsewhere = 0;
    while (maps && fgets(line, sizeof line, maps)) {
        char *path = strchr(line, '/');
        if (!path || !strstr(path, name))
            continue;
        if (strncmp(path, dir, strlen(dir)) == 0)
            ok = 1;
        else
            elsewhere = 1;
    }
    if (maps)
        fclose(maps);
    return ok && !elsewhere;
}

int main(int argc, char **argv)
{
    if (argc != 2)
        return fail("usage: test_bundle <dir with libcipher.so>");
    char path[4096];
    snprintf(path, sizeof path, "%s/libcipher.so", argv[1]);
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h)
        return fail(dlerror());
    int (*create)(cipher_ctx **, const char *, const cipher_params *, char *, size_t);
    int (*encrypt)(cipher_ctx *, double, int, int32_t *, int);
    int (*mul)(cipher_ctx *, const int32_t *, const int32_t *, int32_t *, int);
    int (*decrypt)(cipher_ctx *, const int32_t *, int, double *, int *);
    void (*destroy)(cipher_ctx *);
    void *s[5] = {dlsym(h, "cipher_create"), dlsym(h, "cipher_encrypt"), dlsym(h, "cipher_mul"),
                  dlsym(h, "cipher_decrypt"), dlsym(h, "cipher_free")};
    for (int i = 0; i < 5; i++)
        if (!s[i])
            return fail("missing symbol");
    memcpy(&create, &s[0], sizeof create);
    memcpy(&encrypt, &s[1], sizeof encrypt);
    memcpy(&mul, &s[2], sizeof mul);
    memcpy(&decrypt, &s[3], sizeof decrypt);
    memcpy(&destroy, &s[4], sizeof destroy);

    cipher_params p = {.lambda = 128, .rho = 1, .rho_prime = 32, .resolution = 0.01,
                       .flags = CIPHER_DIAGNOSE};
    cipher_ctx *ctx = NULL;
    char err[CIPHER_ERROR_BYTES];
    if (create(&ctx, "dyer", &p, err, sizeof err) != CIPHER_OK)
        return fail(err);
    int32_t a[64], b[64];
    double x = 0;
    int verdict = -1;
    int rc = encrypt(ctx, 1.5, 1, a, 64) | encrypt(ctx, -2.0, 1, b, 64) | mul(ctx, a, b, a, 64) |
             decrypt(ctx, a, 64, &x, &verdict);
    int backend_here = mapped_from(argv[1], "libcipher_dyer.so");
    destroy(ctx);
    if (rc != CIPHER_OK || x != -3.0 || verdict != CIPHER_VERDICT_EXACT)
        return fail("wrong result through the bundled library");
    if (!backend_here)
        return fail("the dyer backend was not found next to the bundled libcipher.so");
    if (!mapped_from(argv[1], "libgmp.so"))
        return fail("libgmp was not loaded (only) from the bundle directory");
    if (!mapped_from(argv[1], "libsodium.so"))
        return fail("libsodium was not loaded (only) from the bundle directory");
    dlclose(h);
    printf("test_bundle: all checks passed\n");
    return 0;
}
