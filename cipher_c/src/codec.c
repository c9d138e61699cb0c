/* codec.c - the limb codec: ciphertext limb arrays (layout in cipher.h) to
 * checked operands and back, and the packed wire form that crosses FMU
 * boundaries. */
#include <string.h>

#include "internal.h"

/* z = the unsigned integer in L little-endian 32-bit limbs. */
void limbs_to_mpz(mpz_ptr z, const int32_t *src, int L)
{
    if (L == 0) {
        mpz_set_ui(z, 0);
        return;
    }
#if GMP_NUMB_BITS == 64 && GMP_NAIL_BITS == 0
    int n = (L + 1) / 2;
    mp_limb_t *d = mpz_limbs_write(z, n);
    for (int i = 0; i < L / 2; i++)
        d[i] = (mp_limb_t)(uint32_t)src[2 * i] | ((mp_limb_t)(uint32_t)src[2 * i + 1] << 32);
    if (L % 2)
        d[n - 1] = (mp_limb_t)(uint32_t)src[L - 1];
    mpz_limbs_finish(z, n);
#else
    uint32_t tmp[L];
    for (int i = 0; i < L; i++)
        tmp[i] = (uint32_t)src[i];
    mpz_import(z, (size_t)L, -1, sizeof tmp[0], 0, 0, tmp);
#endif
}

/* dst[0..V) = |z| in 32-bit limbs, zero-filled; returns the used length.
 * The caller has checked that |z| < 2^(32 V). */
int mpz_to_limbs(int32_t *dst, int V, mpz_srcptr z)
{
    int L = (int)((mpz_sizeinbase(z, 2) + 31) / 32);
    if (mpz_sgn(z) == 0)
        L = 0;
#if GMP_NUMB_BITS == 64 && GMP_NAIL_BITS == 0
    const mp_limb_t *s = mpz_limbs_read(z);
    for (int i = 0; i < L; i++)
        dst[i] = (int32_t)(uint32_t)(s[i / 2] >> (32 * (i % 2)));
#else
    uint32_t tmp[V > 0 ? V : 1];
    size_t cnt = 0;
    mpz_export(tmp, &cnt, -1, sizeof tmp[0], 0, 0, z);
    for (int i = 0; i < L; i++)
        dst[i] = (int32_t)tmp[i];
#endif
    for (int i = L; i < V; i++)
        dst[i] = 0;
    return L;
}

/* ---- ciphertext checks ---------------------------------------------------- */

int load(cipher_ctx *ctx, const char *what, const int32_t *ct, int n, operand *op)
{
    if (!ct)
        return fail(ctx, CIPHER_E_PARAM, "%s: NULL ciphertext", what);
    if (n < ctx->nlimbs)
        return fail(ctx, CIPHER_E_BUFFER, "%s: n = %d limbs, this key needs %d (cipher_ct_limbs)",
                    what, n, ctx->nlimbs);
    uint32_t h0 = (uint32_t)ct[0];
    if ((h0 >> 16) != CIPHER_MAGIC)
        return fail(ctx, CIPHER_E_HEADER, "%s: bad magic 0x%04x in ct[0] (expected 0x%04x)", what,
                    (unsigned)(h0 >> 16), CIPHER_MAGIC);
    if ((int)(h0 & 0xFFFF) != ctx->be->scheme_tag)
        return fail(ctx, CIPHER_E_HEADER, "%s: foreign scheme tag %u in ct[0] (this context: %d)",
                    what, (unsigned)(h0 & 0xFFFF), ctx->be->scheme_tag);
    uint32_t h3 = (uint32_t)ct[3];
    unsigned flags = h3 & 0xFF;
    if ((h3 >> 8) != ctx->fingerprint)
        return fail(ctx, CIPHER_E_HEADER,
                    "%s: foreign key fingerprint 0x%06x in ct[3] (this key: 0x%06x)", what,
                    (unsigned)(h3 >> 8), (unsigned)ctx->fingerprint);
    if (flags & ~(unsigned)CT_FLAGS_KNOWN)
        return fail(ctx, CIPHER_E_HEADER, "%s: unknown flags 0x%02x in ct[3]", what, flags);
    if ((flags & CIPHER_CT_NEGATIVE) && ctx->modulus)
        return fail(ctx, CIPHER_E_HEADER, "%s: negative flag on a scheme with a modulus", what);
    if ((flags & CIPHER_CT_SHADOW_SATURATED) && !(flags & CIPHER_CT_SHADOW))
        return fail(ctx, CIPHER_E_HEADER, "%s: shadow-saturated flag without the shadow flag", what);
    int k = ct[1];
    if (k < 0 || k > CIPHER_MAX_SCALE)
        return fail(ctx, CIPHER_E_HEADER, "%s: scale %d in ct[1] outside [0, %d]", what, k,
                    CIPHER_MAX_SCALE);
    int L = ct[2];
    if (L < 0 || L > ctx->V)
        return fail(ctx, CIPHER_E_HEADER, "%s: used length %d in ct[2] outside [0, V = %d]", what,
                    L, ctx->V);
    op->blob = ct + CIPHER_HEADER_LIMBS;
    op->L = L;
    if (ctx->blob) {
        /* the backend checks its own blob */
    } else if ((limbs_to_mpz(op->v, ct + CIPHER_HEADER_LIMBS, L), ctx->modulus)) {
        if (mpz_cmp(op->v, ctx->modulus) >= 0)
            return fail(ctx, CIPHER_E_RANGE, "%s: value >= the %d-bit ciphertext modulus", what,
                        ctx->mod_bits);
    } else {
        if (bits_of(op->v) > ctx->mod_bits)
            return fail(ctx, CIPHER_E_RANGE, "%s: value exceeds the %d-bit capacity", what,
                        ctx->mod_bits);
        if (flags & CIPHER_CT_NEGATIVE)
            mpz_neg(op->v, op->v);
    }
    op->scale = k;
    op->sh = SH_NONE;
    if (ctx->diag && (flags & CIPHER_CT_SHADOW)) {
        if (flags & CIPHER_CT_SHADOW_SATURATED) {
            op->sh = SH_SATURATED;
        } else {
            int cnt = ct[CIPHER_HEADER_LIMBS + ctx->V];
            if (cnt < -ctx->S || cnt > ctx->S)
                return fail(ctx, CIPHER_E_HEADER, "%s: shadow length %d outside [-S, S], S = %d",
                            what, cnt, ctx->S);
            limbs_to_mpz(op->m, ct + CIPHER_HEADER_LIMBS + ctx->V + 1, cnt < 0 ? -cnt : cnt);
            if (cnt < 0)
                mpz_neg(op->m, op->m);
            op->sh = SH_EXACT;
        }
    }
    return CIPHER_OK;
}

int store(cipher_ctx *ctx, const operand *op, int32_t *out)
{
    unsigned flags = 0;
    if (ctx->blob) {
        /* written by the backend (at most V limbs) */
    } else if (ctx->modulus) {
        if (mpz_sgn(op->v) < 0 || mpz_cmp(op->v, ctx->modulus) >= 0)
            return fail(ctx, CIPHER_E_RANGE, "backend returned a value outside [0, modulus)");
    } else {
        if (bits_of(op->v) > ctx->mod_bits)
            return fail(ctx, CIPHER_E_RANGE, "result exceeds the %d-bit capacity of this scheme",
                        ctx->mod_bits);
        if (mpz_sgn(op->v) < 0)
            flags |= CIPHER_CT_NEGATIVE;
    }
    int sh = op->sh;
    if (sh == SH_EXACT && bits_of(op->m) > 32 * ctx->S)
        sh = SH_SATURATED;
    if (sh != SH_NONE)
        flags |= CIPHER_CT_SHADOW;
    if (sh == SH_SATURATED)
        flags |= CIPHER_CT_SHADOW_SATURATED;

    int V = ctx->V, S = ctx->S;
    out[0] = (int32_t)(((uint32_t)CIPHER_MAGIC << 16) | (uint32_t)ctx->be->scheme_tag);
    out[1] = op->scale;
    out[3] = (int32_t)((ctx->fingerprint << 8) | flags);
    if (ctx->blob) {
        memcpy(out + CIPHER_HEADER_LIMBS, op->blob, sizeof(int32_t) * (size_t)op->L);
        memset(out + CIPHER_HEADER_LIMBS + op->L, 0, sizeof(int32_t) * (size_t)(V - op->L));
        out[2] = op->L;
    } else {
        out[2] = mpz_to_limbs(out + CIPHER_HEADER_LIMBS, V, op->v);
    }
    int cnt = 0;
    if (sh == SH_EXACT) {
        cnt = mpz_to_limbs(out + CIPHER_HEADER_LIMBS + V + 1, S, op->m);
        if (mpz_sgn(op->m) < 0)
            cnt = -cnt;
    } else {
        memset(out + CIPHER_HEADER_LIMBS + V + 1, 0, sizeof(int32_t) * (size_t)S);
    }
    out[CIPHER_HEADER_LIMBS + V] = cnt;

    if (sh == SH_EXACT)
        note_max(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS, bits_of(op->m));
    else if (sh == SH_SATURATED)
        note_max(ctx, CIPHER_STAT_MAX_PLAINTEXT_BITS, 32 * (int64_t)S + 1);
    return CIPHER_OK;
}

int check_out(cipher_ctx *ctx, const int32_t *out, int n)
{
    if (!out)
        return fail(ctx, CIPHER_E_PARAM, "out: NULL ciphertext");
    if (n < ctx->nlimbs)
        return fail(ctx, CIPHER_E_BUFFER, "out: n = %d limbs, this key needs %d (cipher_ct_limbs)",
                    n, ctx->nlimbs);
    return CIPHER_OK;
}

/* ---- the wire form ---------------------------------------------------------- */

int cipher_wire_limbs(const cipher_ctx *ctx) { return ctx ? CIPHER_HEADER_LIMBS + ctx->V : -1; }

int cipher_pack(cipher_ctx *ctx, const int32_t *ct, int n, int32_t *wire, int wn)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!wire)
        return fail(ctx, CIPHER_E_PARAM, "wire: NULL array");
    int rc = load(ctx, "ct", ct, n, &ctx->a);
    if (rc != CIPHER_OK)
        return rc;
    int L = ct[2];
    if (wn < CIPHER_HEADER_LIMBS + L)
        return fail(ctx, CIPHER_E_BUFFER, "wire: wn = %d limbs, this ciphertext needs %d (every "
                    "one of this key fits cipher_wire_limbs = %d)", wn, CIPHER_HEADER_LIMBS + L,
                    CIPHER_HEADER_LIMBS + ctx->V);
    uint32_t h3 = (uint32_t)ct[3];
    int cnt = 0, acnt = 0;
    int used = CIPHER_HEADER_LIMBS + L;
    if ((h3 & CIPHER_CT_SHADOW) && !(h3 & CIPHER_CT_SHADOW_SATURATED)) {
        cnt = ct[CIPHER_HEADER_LIMBS + ctx->V];
        acnt = cnt < 0 ? -cnt : cnt;
        if (used + 1 + acnt > wn)
            h3 |= CIPHER_CT_SHADOW_SATURATED; /* no room: the shadow is dropped, m unknown */
    }
    int with_shadow = (h3 & CIPHER_CT_SHADOW) && !(h3 & CIPHER_CT_SHADOW_SATURATED);
    memmove(wire, ct, sizeof(int32_t) * (size_t)used);
    wire[3] = (int32_t)h3;
    if (with_shadow) {
        memmove(wire + used + 1, ct + CIPHER_HEADER_LIMBS + ctx->V + 1, sizeof(int32_t) * (size_t)acnt);
        wire[used] = cnt;
        used += 1 + acnt;
    }
    memset(wire + used, 0, sizeof(int32_t) * (size_t)(wn - used));
    return CIPHER_OK;
}

int cipher_unpack(cipher_ctx *ctx, const int32_t *wire, int wn, int32_t *ct, int n)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!wire)
        return fail(ctx, CIPHER_E_PARAM, "wire: NULL array");
    int rc = check_out(ctx, ct, n);
    if (rc != CIPHER_OK)
        return rc;
    if (wn < CIPHER_HEADER_LIMBS)
        return fail(ctx, CIPHER_E_BUFFER, "wire: wn = %d limbs, shorter than the header", wn);
    int L = wire[2];
    if (L < 0 || L > ctx->V || CIPHER_HEADER_LIMBS + L > wn)
        return fail(ctx, CIPHER_E_HEADER, "wire: used length %d in limb 2 outside [0, %d]", L,
                    wn - CIPHER_HEADER_LIMBS < ctx->V ? wn - CIPHER_HEADER_LIMBS : ctx->V);
    uint32_t h3 = (uint32_t)wire[3];
    int used = CIPHER_HEADER_LIMBS + L;
    int cnt = 0;
    if ((h3 & CIPHER_CT_SHADOW) && !(h3 & CIPHER_CT_SHADOW_SATURATED)) {
        cnt = used < wn ? wire[used] : ctx->S + 1;
        if (cnt < -ctx->S || cnt > ctx->S || used + 1 + (cnt < 0 ? -cnt : cnt) > wn)
            return fail(ctx, CIPHER_E_HEADER, "wire: shadow length %d does not fit %d limbs",
                        cnt, wn);
        used += 1 + (cnt < 0 ? -cnt : cnt);
    }
    for (int i = used; i < wn; i++)
        if (wire[i] != 0)
            return fail(ctx, CIPHER_E_HEADER, "wire: limb %d past the ciphertext (%d limbs) is "
                        "nonzero", i, used);
    /* into a scratch buffer first: wire and ct may be the same memory */
    int32_t *tmp = ctx->wire_tmp;
    memset(tmp, 0, sizeof(int32_t) * (size_t)ctx->nlimbs);
    memcpy(tmp, wire, sizeof(int32_t) * (size_t)(CIPHER_HEADER_LIMBS + L));
    if ((h3 & CIPHER_CT_SHADOW) && !(h3 & CIPHER_CT_SHADOW_SATURATED)) {
        tmp[CIPHER_HEADER_LIMBS + ctx->V] = cnt;
        memcpy(tmp + CIPHER_HEADER_LIMBS + ctx->V + 1, wire + CIPHER_HEADER_LIMBS + L + 1,
               sizeof(int32_t) * (size_t)(cnt < 0 ? -cnt : cnt));
    }
    rc = load(ctx, "wire", tmp, ctx->nlimbs, &ctx->a);
    if (rc != CIPHER_OK)
        return rc;
    memcpy(ct, tmp, sizeof(int32_t) * (size_t)ctx->nlimbs);
    return CIPHER_OK;
}

/* ---- bytes ------------------------------------------------------------------ */

size_t cipher_ct_max_bytes(const cipher_ctx *ctx)
{
    return ctx ? 4u * (size_t)ctx->nlimbs : 0;
}

int cipher_ct_serialize(cipher_ctx *ctx, const int32_t *ct, int n, uint8_t *buf, size_t buflen,
                        size_t *len)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!buf || !len)
        return fail(ctx, CIPHER_E_PARAM, "%s: NULL pointer", !buf ? "buf" : "len");
    int32_t *wire = ctx->wire_tmp;
    int rc = cipher_pack(ctx, ct, n, wire, ctx->nlimbs);
    if (rc != CIPHER_OK)
        return rc;
    int used = ctx->nlimbs;
    while (used > CIPHER_HEADER_LIMBS && wire[used - 1] == 0)
        used--;
    if (buflen < 4u * (size_t)used)
        return fail(ctx, CIPHER_E_BUFFER, "buf: buflen = %zu bytes, this ciphertext needs %zu "
                    "(cipher_ct_max_bytes = %zu)", buflen, 4u * (size_t)used, cipher_ct_max_bytes(ctx));
    for (int i = 0; i < used; i++) {
        uint32_t w = (uint32_t)wire[i];
        for (int b = 0; b < 4; b++)
            buf[4 * i + b] = (uint8_t)(w >> (8 * b));
    }
    *len = 4u * (size_t)used;
    return CIPHER_OK;
}

int cipher_ct_deserialize(cipher_ctx *ctx, const uint8_t *buf, size_t len, int32_t *ct, int n)
{
    if (!ctx)
        return CIPHER_E_PARAM;
    if (!buf)
        return fail(ctx, CIPHER_E_PARAM, "buf: NULL pointer");
    int rc = check_out(ctx, ct, n);
    if (rc != CIPHER_OK)
        return rc;
    if (len % 4 != 0 || len < 4u * CIPHER_HEADER_LIMBS || len > cipher_ct_max_bytes(ctx))
        return fail(ctx, CIPHER_E_HEADER, "bytes: length %zu is not a multiple of 4 in [%d, %zu]",
                    len, 4 * CIPHER_HEADER_LIMBS, cipher_ct_max_bytes(ctx));
    int used = (int)(len / 4);
    for (int i = 0; i < used; i++)
        ct[i] = (int32_t)((uint32_t)buf[4 * i] | (uint32_t)buf[4 * i + 1] << 8 |
                          (uint32_t)buf[4 * i + 2] << 16 | (uint32_t)buf[4 * i + 3] << 24);
    memset(ct + used, 0, sizeof(int32_t) * (size_t)(ctx->nlimbs - used));
    return cipher_unpack(ctx, ct, ctx->nlimbs, ct, n);
}
