/* bench_cipher.c - per-operation latency of the cipher library beside the
 * GMP floor (mpz_mul + mpz_mod on the same operands, measured in the same
 * run), and one encrypted Duffing step (eqs (3)-(5) of the seed paper).
 *
 * Prints tab-separated rows for benchmarks/bench_cipher.py:
 *   sizes  <config> <p bits> <kappa bits> <q bits> <modulus bits> <plaintext-modulus bits>
 *   op     <config> <operation> <median ns>
 *   floor  <config> <median ns>
 *   duffing <diagnosis off|on> <median ns>
 * Usage: bench_cipher [quick]   ("quick" takes fewer samples). */
#include <gmp.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cipher.h"

#define N_MAX 800

static int samples = 31;

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct bench {
    cipher_ctx *ctx;
    int32_t a[N_MAX], b[N_MAX], out[N_MAX];
    mpz_t x, y, t, r, M;
    int which;
} bench;

enum { OP_ENCRYPT, OP_ADD, OP_MUL, OP_DECRYPT, OP_FLOOR };
static const char *const op_names[] = {"encrypt", "add", "mul", "decrypt"};

static int run_once(bench *bm)
{
    double d;
    switch (bm->which) {
    case OP_ENCRYPT: return cipher_encrypt(bm->ctx, 1.25, 1, bm->out, N_MAX);
    case OP_ADD: return cipher_add(bm->ctx, bm->a, bm->b, bm->out, N_MAX);
    case OP_MUL: return cipher_mul(bm->ctx, bm->a, bm->b, bm->out, N_MAX);
    case OP_DECRYPT: return cipher_decrypt(bm->ctx, bm->a, N_MAX, &d, NULL);
    default:
        mpz_mul(bm->t, bm->x, bm->y);
        mpz_mod(bm->r, bm->t, bm->M);
        return CIPHER_OK;
    }
}

/* Median over `samples` batches of the per-call time of fn(arg); the batch
 * is sized to take about 50 us so clock resolution does not matter. */
static double median_ns(int (*fn)(void *), void *arg)
{
    for (int i = 0; i < 3; i++)
        if (fn(arg) != CIPHER_OK) {
            fprintf(stderr, "bench_cipher: operation failed\n");
            exit(1);
        }
    double t0 = now_ns();
    fn(arg);
    double one = now_ns() - t0;
    long batch = one > 0 ? (long)(50000.0 / one) : 1000;
    if (batch < 1)
        batch = 1;
    if (batch > 100000)
        batch = 100000;
    double v[101];
    for (int s = 0; s < samples; s++) {
        t0 = now_ns();
        for (long i = 0; i < batch; i++)
            fn(arg);
        v[s] = (now_ns() - t0) / (double)batch;
    }
    qsort(v, (size_t)samples, sizeof v[0], cmp_double);
    return v[samples / 2];
}

static int bench_call(void *arg) { return run_once(arg); }

static cipher_ctx *make(const char *backend, int lambda, int rho_prime, unsigned flags)
{
    cipher_params p = {.lambda = lambda, .rho = 1, .rho_prime = rho_prime,
                       .resolution = 0.001, .has_seed = 1, .seed = 2026, .flags = flags};
    cipher_ctx *ctx = NULL;
    char err[CIPHER_ERROR_BYTES];
    if (cipher_create(&ctx, backend, &p, err, sizeof err) != CIPHER_OK) {
        fprintf(stderr, "bench_cipher: %s\n", err);
        exit(1);
    }
    return ctx;
}

/* Setup calls must succeed: a benchmark of failing calls measures nothing. */
static void must(int rc, const char *what)
{
    if (rc != CIPHER_OK) {
        fprintf(stderr, "bench_cipher: %s failed: %s\n", what, cipher_strerror(rc));
        exit(1);
    }
}

static void value_of(const int32_t *ct, int V, mpz_t z)
{
    uint32_t limbs[N_MAX];
    for (int i = 0; i < V; i++)
        limbs[i] = (uint32_t)ct[4 + i];
    mpz_import(z, (size_t)V, -1, sizeof limbs[0], 0, 0, limbs);
}

static void bench_config(const char *label, const char *backend, int lambda, int rho_prime)
{
    bench *bm = calloc(1, sizeof *bm);
    bm->ctx = make(backend, lambda, rho_prime, 0);
    cipher_ctx *ctx = bm->ctx;
    mpz_inits(bm->x, bm->y, bm->t, bm->r, bm->M, NULL);
    printf("sizes\t%s\t%d\t%d\t%d\t%d\t%d\n", label, cipher_key_bits(ctx, "p"),
           cipher_key_bits(ctx, "kappa"), cipher_key_bits(ctx, "q"),
           cipher_key_bits(ctx, "modulus"), cipher_key_bits(ctx, "N"));
    must(cipher_encrypt(ctx, 1.5, 1, bm->a, N_MAX), "cipher_encrypt");
    must(cipher_encrypt(ctx, -0.75, 1, bm->b, N_MAX), "cipher_encrypt");
    for (int op = OP_ENCRYPT; op <= OP_DECRYPT; op++) {
        if (op == OP_MUL && !(cipher_capabilities(ctx) & CIPHER_CAP_MUL))
            continue;
        bm->which = op;
        printf("op\t%s\t%s\t%.1f\n", label, op_names[op], median_ns(bench_call, bm));
    }
    /* the floor: the same two ciphertext values, multiplied and reduced */
    char dec[4096];
    must(cipher_public_export(ctx, strcmp(backend, "paillier") == 0 ? "N2" : "N", dec, sizeof dec), "cipher_public_export");
    mpz_set_str(bm->M, dec, 10);
    value_of(bm->a, cipher_value_limbs(ctx), bm->x);
    value_of(bm->b, cipher_value_limbs(ctx), bm->y);
    bm->which = OP_FLOOR;
    printf("floor\t%s\t%.1f\n", label, median_ns(bench_call, bm));
    fflush(stdout);
    mpz_clears(bm->x, bm->y, bm->t, bm->r, bm->M, NULL);
    cipher_free(ctx);
    free(bm);
}

/* One encrypted Duffing step, eqs (3)-(5): parameters encrypted once at
 * scale 1; per step 4 encryptions (x, v, x^3, cos) at scale 1, 4 products and
 * 3 additions for the acceleration (scale 2), Ts (x) a + Enc_3(v) (scale 3),
 * Ts (x) v + Enc_2(x) (scale 2), and 2 decryptions. */
typedef struct duffing {
    cipher_ctx *ctx;
    int32_t gamma[N_MAX], mdelta[N_MAX], malpha[N_MAX], mbeta[N_MAX], ts[N_MAX];
    int32_t ex[N_MAX], ev[N_MAX], ex3[N_MAX], ecos[N_MAX], acc[N_MAX], t[N_MAX];
    int32_t v3[N_MAX], x2[N_MAX];
    double x, v, time;
} duffing;

static int duffing_step(void *arg)
{
    duffing *d = arg;
    cipher_ctx *c = d->ctx;
    int rc = cipher_encrypt(c, d->x, 1, d->ex, N_MAX);
    rc |= cipher_encrypt(c, d->v, 1, d->ev, N_MAX);
    rc |= cipher_encrypt(c, d->x * d->x * d->x, 1, d->ex3, N_MAX);
    rc |= cipher_encrypt(c, cos(1.2 * d->time), 1, d->ecos, N_MAX);
    rc |= cipher_mul(c, d->gamma, d->ecos, d->acc, N_MAX);
    rc |= cipher_mul(c, d->mdelta, d->ev, d->t, N_MAX);
    rc |= cipher_add(c, d->acc, d->t, d->acc, N_MAX);
    rc |= cipher_mul(c, d->malpha, d->ex, d->t, N_MAX);
    rc |= cipher_add(c, d->acc, d->t, d->acc, N_MAX);
    rc |= cipher_mul(c, d->mbeta, d->ex3, d->t, N_MAX);
    rc |= cipher_add(c, d->acc, d->t, d->acc, N_MAX);
    rc |= cipher_mul(c, d->ts, d->acc, d->t, N_MAX); /* scale 3 */
    rc |= cipher_encrypt(c, d->v, 3, d->v3, N_MAX);
    rc |= cipher_add(c, d->t, d->v3, d->v3, N_MAX);
    rc |= cipher_mul(c, d->ts, d->ev, d->t, N_MAX); /* scale 2 */
    rc |= cipher_encrypt(c, d->x, 2, d->x2, N_MAX);
    rc |= cipher_add(c, d->t, d->x2, d->x2, N_MAX);
    double vn = 0, xn = 0;
    rc |= cipher_decrypt(c, d->v3, N_MAX, &vn, NULL);
    rc |= cipher_decrypt(c, d->x2, N_MAX, &xn, NULL);
    d->x = xn;
    d->v = vn;
    d->time += 0.01;
    return rc;
}

static void bench_duffing(int diag)
{
    duffing *d = calloc(1, sizeof *d);
    d->ctx = make("dyer", 256, 36, diag ? CIPHER_DIAGNOSE : 0);
    must(cipher_restart(d->ctx, 0.005), "cipher_restart");
    must(cipher_encrypt(d->ctx, 0.3, 1, d->gamma, N_MAX), "cipher_encrypt");
    must(cipher_encrypt(d->ctx, -0.2, 1, d->mdelta, N_MAX), "cipher_encrypt");
    must(cipher_encrypt(d->ctx, 1.0, 1, d->malpha, N_MAX), "cipher_encrypt");
    must(cipher_encrypt(d->ctx, -1.0, 1, d->mbeta, N_MAX), "cipher_encrypt");
    must(cipher_encrypt(d->ctx, 0.01, 1, d->ts, N_MAX), "cipher_encrypt");
    d->x = 0.5;
    d->v = -0.25;
    printf("duffing\t%s\t%.1f\n", diag ? "on" : "off", median_ns(duffing_step, d));
    cipher_free(d->ctx);
    free(d);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "quick") == 0)
        samples = 7;
    bench_config("dyer-128-32", "dyer", 128, 32);
    bench_config("dyer-256-36", "dyer", 256, 36);
    bench_config("paillier-2048", "paillier", 2048, 0);
    bench_duffing(0);
    bench_duffing(1);
    return 0;
}
