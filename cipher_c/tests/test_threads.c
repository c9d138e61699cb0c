/* Contexts share no mutable state: the same seeded computation gives the
 * same bytes serially, in two threads at once, and interleaved in one thread. */
#include <pthread.h>

#include "check.h"

#define N_MAX 200
#define STEPS 150

typedef struct job {
    uint64_t seed;
    int32_t final[N_MAX];
    char decrypted[64];
    int64_t stats[CIPHER_STAT_COUNT];
    int rc;
} job;

/* A Duffing-like recurrence in ciphertext: x <- x + Ts v, v <- v + Ts (-x). */
static void *run(void *arg)
{
    job *j = arg;
    cipher_ctx *ctx = NULL;
    cipher_params p = test_params(128, 1, 32, 0.01, 1, j->seed, CIPHER_DIAGNOSE);
    char err[CIPHER_ERROR_BYTES];
    j->rc = cipher_create(&ctx, "dyer", &p, err, sizeof err);
    if (j->rc != CIPHER_OK)
        return NULL;
    /* zeroed: the library leaves limbs past cipher_ct_limbs() untouched, and they are compared */
    int32_t x[N_MAX] = {0}, v[N_MAX] = {0}, ts[N_MAX] = {0}, t[N_MAX] = {0};
    j->rc |= cipher_encrypt(ctx, 1.0, 1, x, N_MAX);
    j->rc |= cipher_encrypt(ctx, 0.0, 1, v, N_MAX);
    j->rc |= cipher_encrypt(ctx, 0.01, 1, ts, N_MAX);
    for (int i = 0; i < STEPS && j->rc == CIPHER_OK; i++) {
        double xd = 0, vd = 0;
        j->rc |= cipher_decrypt(ctx, x, N_MAX, &xd, NULL);
        j->rc |= cipher_decrypt(ctx, v, N_MAX, &vd, NULL);
        int32_t xe[N_MAX], ve[N_MAX], x2[N_MAX], v2[N_MAX];
        j->rc |= cipher_encrypt(ctx, xd, 2, x2, N_MAX);
        j->rc |= cipher_encrypt(ctx, vd, 2, v2, N_MAX);
        j->rc |= cipher_encrypt(ctx, xd, 1, xe, N_MAX);
        j->rc |= cipher_encrypt(ctx, vd, 1, ve, N_MAX);
        j->rc |= cipher_mul(ctx, ts, ve, t, N_MAX);
        j->rc |= cipher_add(ctx, t, x2, x, N_MAX); /* scale 2 */
        j->rc |= cipher_mul(ctx, ts, xe, t, N_MAX);
        j->rc |= cipher_sub(ctx, v2, t, v, N_MAX);
        /* back to scale 1 through decryption (the client's re-encryption) */
        j->rc |= cipher_decrypt(ctx, x, N_MAX, &xd, NULL);
        j->rc |= cipher_decrypt(ctx, v, N_MAX, &vd, NULL);
        j->rc |= cipher_encrypt(ctx, xd, 1, x, N_MAX);
        j->rc |= cipher_encrypt(ctx, vd, 1, v, N_MAX);
    }
    memcpy(j->final, x, sizeof x);
    j->rc |= cipher_decrypt_integer(ctx, x, N_MAX, j->decrypted, sizeof j->decrypted, NULL, NULL);
    for (int s = 0; s < CIPHER_STAT_COUNT; s++)
        j->stats[s] = cipher_stat(ctx, s);
    cipher_free(ctx);
    return NULL;
}

static int same(const job *a, const job *b)
{
    return a->rc == CIPHER_OK && b->rc == CIPHER_OK &&
           memcmp(a->final, b->final, sizeof a->final) == 0 &&
           strcmp(a->decrypted, b->decrypted) == 0 &&
           memcmp(a->stats, b->stats, sizeof a->stats) == 0;
}

int main(void)
{
    job serial1 = {.seed = 21}, serial2 = {.seed = 22};
    run(&serial1);
    run(&serial2);
    CHECK(serial1.rc == CIPHER_OK && serial2.rc == CIPHER_OK);
    CHECK(!same(&serial1, &serial2));
    /* x follows cos(t) with the explicit Euler drift: x(1.5) is near cos(1.5) = 0.07 */
    CHECK(atoll(serial1.decrypted) > 0 && atoll(serial1.decrypted) < 20);
    CHECK(serial1.stats[CIPHER_STAT_EXACT] == serial1.stats[CIPHER_STAT_DECRYPTIONS]);

    job t1 = {.seed = 21}, t2 = {.seed = 21}, t3 = {.seed = 22};
    pthread_t h1, h2, h3;
    CHECK(pthread_create(&h1, NULL, run, &t1) == 0);
    CHECK(pthread_create(&h2, NULL, run, &t2) == 0);
    CHECK(pthread_create(&h3, NULL, run, &t3) == 0);
    pthread_join(h1, NULL);
    pthread_join(h2, NULL);
    pthread_join(h3, NULL);
    CHECK(same(&t1, &serial1));
    CHECK(same(&t2, &serial1));
    CHECK(same(&t3, &serial2));
    return check_report("test_threads");
}
