/* Backend lookup: by name next to libcipher.so, on ENCDYN_CIPHER_PATH, by
 * explicit path; and the errors when it fails. ENCDYN_TEST_LIB_DIR (set by
 * CTest) is the directory holding libcipher.so and the backends. */
#include <stdio.h>
#include <unistd.h>

#include "check.h"

static const char *lib_dir;

static int create_error(const char *backend, char *err, size_t errlen)
{
    cipher_ctx *ctx = NULL;
    cipher_params p = test_params(128, 1, 32, 0.01, 1, 1, 0);
    int rc = cipher_create(&ctx, backend, &p, err, errlen);
    if (ctx) {
        CHECK(rc == CIPHER_OK);
        cipher_free(ctx);
    }
    return rc;
}

static void expect_backend_error(const char *backend, const char *word)
{
    char err[CIPHER_ERROR_BYTES] = "";
    CHECK(create_error(backend, err, sizeof err) == CIPHER_E_BACKEND);
    if (!strstr(err, word)) {
        fprintf(stderr, "message '%s' does not mention '%s'\n", err, word);
        check_failures++;
    }
}

static void copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
    CHECK(in && out);
    char buf[65536];
    size_t got;
    while (in && out && (got = fread(buf, 1, sizeof buf, in)) > 0)
        CHECK(fwrite(buf, 1, got, out) == got);
    if (in)
        fclose(in);
    if (out)
        fclose(out);
}

int main(void)
{
    lib_dir = getenv("ENCDYN_TEST_LIB_DIR");
    if (!lib_dir) {
        fprintf(stderr, "ENCDYN_TEST_LIB_DIR is not set (run through ctest)\n");
        return 2;
    }
    unsetenv("ENCDYN_CIPHER_PATH");
    char err[CIPHER_ERROR_BYTES];
    char path[4096];

    /* by name, next to libcipher.so */
    CHECK(create_error("dyer", err, sizeof err) == CIPHER_OK);
    CHECK(create_error("plain", err, sizeof err) == CIPHER_OK);
    /* unknown: names the backend and where it looked */
    expect_backend_error("nosuch", "nosuch");
    expect_backend_error("nosuch", lib_dir);
    expect_backend_error("nosuch", "ENCDYN_CIPHER_PATH=(unset)");
    expect_backend_error("bad name", "bad name");
    expect_backend_error("", "name");
    /* explicit paths */
    snprintf(path, sizeof path, "%s/libcipher_dyer.so", lib_dir);
    CHECK(create_error(path, err, sizeof err) == CIPHER_OK);
    snprintf(path, sizeof path, "%s/libcipher_missing.so", lib_dir);
    expect_backend_error(path, "no such file");
    snprintf(path, sizeof path, "%s/libgmp.so.10", lib_dir);
    expect_backend_error(path, "encdyn_cipher_backend");
    snprintf(path, sizeof path, "%s/../bin", lib_dir);
    expect_backend_error(path, "not allowed"); /* outside the library's directory */
    setenv("ENCDYN_ALLOW_BACKENDS", path, 1);
    expect_backend_error(path, "cannot load"); /* allowed, then tried */
    unsetenv("ENCDYN_ALLOW_BACKENDS");
    expect_backend_error("./libcipher_dyer.so", "relative path");

    /* ENCDYN_CIPHER_PATH: a backend under a new name in a directory of its own */
    char dir[] = "/tmp/encdyn-cipher-test-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char from[4096], to[4096];
    snprintf(from, sizeof from, "%s/libcipher_plain.so", lib_dir);
    snprintf(to, sizeof to, "%s/libcipher_myplain.so", dir);
    copy_file(from, to);
    expect_backend_error("myplain", "myplain");
    char env[4200];
    snprintf(env, sizeof env, "/nonexistent::%s", dir);
    setenv("ENCDYN_CIPHER_PATH", env, 1);
    CHECK(create_error("myplain", err, sizeof err) == CIPHER_OK);
    cipher_ctx *ctx = NULL;
    cipher_params p = test_params(0, 0, 0, 0.5, 0, 0, 0);
    CHECK(cipher_create(&ctx, "myplain", &p, err, sizeof err) == CIPHER_OK);
    if (ctx) {
        CHECK(strcmp(cipher_scheme_name(ctx), "plain") == 0);
        cipher_free(ctx);
    }
    expect_backend_error("nosuch", env);
    /* a copy outside the library's directory loads by path only when allowed */
    expect_backend_error(to, "ENCDYN_ALLOW_BACKENDS");
    snprintf(env, sizeof env, "/nonexistent:%s", to);
    setenv("ENCDYN_ALLOW_BACKENDS", env, 1);
    CHECK(create_error(to, err, sizeof err) == CIPHER_OK);
    unsetenv("ENCDYN_ALLOW_BACKENDS");
    unlink(to);
    rmdir(dir);
    unsetenv("ENCDYN_CIPHER_PATH");

    /* errors with a NULL or zero-length message buffer do not crash */
    CHECK(create_error("nosuch", NULL, 0) == CIPHER_E_BACKEND);
    CHECK(cipher_create(NULL, "dyer", &p, err, sizeof err) == CIPHER_E_PARAM);
    CHECK(cipher_create(&ctx, NULL, &p, err, sizeof err) == CIPHER_E_PARAM && ctx == NULL);
    CHECK(cipher_create(&ctx, "dyer", NULL, err, sizeof err) == CIPHER_E_PARAM && ctx == NULL);
    return check_report("test_loading");
}
