/* split.c - contexts, ciphertext variables and key ids of the split-key FMUs. */
#include "split.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static fmi2Status file_error(FmuInstance *fmu, const char *param, const char *msg) {
    fmu_log(fmu, fmi2Error, "fmi2ExitInitializationMode: %s: %s", param, msg);
    return fmi2Error;
}

/* The context's wire form must fit the FMU's ciphertext variables. */
static fmi2Status check_wire(FmuInstance *fmu, EncCipher *e, int wire_limbs, const char *param) {
    int need = cipher_wire_limbs(e->ctx);
    if (need <= wire_limbs || !(cipher_capabilities(e->ctx) & CIPHER_CAP_ENCRYPTED)) return fmi2OK;
    char msg[256];
    snprintf(msg, sizeof msg,
             "this key's ciphertexts need %d Integers (4 + V), the ciphertext variables of %s have %d: "
             "use a key with a smaller modulus",
             need, fmu->model->name, wire_limbs);
    enc_drop(fmu, e);
    return file_error(fmu, param, msg);
}

static fmi2Status load_file(FmuInstance *fmu, EncCipher *e, const char *path, int want, unsigned flags,
                            const char *param, int n_buffers, int wire_limbs) {
    enc_drop(fmu, e);
    char err[CIPHER_ERROR_BYTES] = "";
    if (cipher_key_load_file(&e->ctx, path, want, flags, err, sizeof err) != CIPHER_OK) {
        e->ctx = NULL;
        return file_error(fmu, param, err);
    }
    if (enc_pool(fmu, e, n_buffers) != fmi2OK) {
        enc_drop(fmu, e);
        return file_error(fmu, param, "out of memory for ciphertexts");
    }
    return check_wire(fmu, e, wire_limbs, param);
}

/* A key holder's noise is its own: the stream of its seed named by its instance, so that
 * two key holders of one seed (one key) never encrypt with one draw (docs/split.md). */
static fmi2Status own_noise(FmuInstance *fmu, EncCipher *e) {
    char stream[CIPHER_NOISE_STREAM_MAX + 1];
    int n = snprintf(stream, sizeof stream, "keyholder/%s", fmu->instance_name);
    if (n < 0 || (size_t)n >= sizeof stream || cipher_noise_stream(e->ctx, stream) != CIPHER_OK) {
        enc_drop(fmu, e);
        return file_error(fmu, "instanceName", "no noise stream of its own (a name of at most 245 bytes)");
    }
    return fmi2OK;
}

fmi2Status split_holder_start(FmuInstance *fmu, EncCipher *e, const EncParams *p, const char *key_file,
                              int n_buffers, int wire_limbs) {
    if (key_file == NULL || key_file[0] == '\0') {
        if (enc_start(fmu, e, p, n_buffers) != fmi2OK || own_noise(fmu, e) != fmi2OK) return fmi2Error;
        return check_wire(fmu, e, wire_limbs, "cipher parameters");
    }
    unsigned flags = p->diagnose ? CIPHER_DIAGNOSE : 0u;
    if (load_file(fmu, e, key_file, CIPHER_KEY_SECRET, flags, "keyFile", n_buffers, wire_limbs) != fmi2OK)
        return fmi2Error;
    char msg[512];
    const char *scheme = cipher_scheme_name(e->ctx);
    if (strcmp(scheme, p->cipher) != 0 || cipher_resolution(e->ctx) != p->resolution) {
        snprintf(msg, sizeof msg,
                 "%s holds a %s key at resolution %.17g, but cipher = '%s' and resolution = %.17g: "
                 "set them as in the key file",
                 key_file, scheme, cipher_resolution(e->ctx), p->cipher, p->resolution);
        enc_drop(fmu, e);
        return file_error(fmu, "keyFile", msg);
    }
    return fmi2OK;
}

fmi2Status split_evaluator_start(FmuInstance *fmu, EncCipher *e, const char *public_file, int n_buffers,
                                 int wire_limbs) {
    if (public_file == NULL || public_file[0] == '\0')
        return file_error(fmu, "publicFile", "empty: the evaluator needs the public key file (KEY.pub)");
    if (load_file(fmu, e, public_file, CIPHER_KEY_PUBLIC, CIPHER_DIAGNOSE, "publicFile", n_buffers,
                  wire_limbs) != fmi2OK)
        return fmi2Error;
    if (!(cipher_capabilities(e->ctx) & CIPHER_CAP_MUL)) {
        char msg[256];
        snprintf(msg, sizeof msg, "the scheme '%s' cannot multiply ciphertexts, which %s needs",
                 cipher_scheme_name(e->ctx), fmu->model->name);
        enc_drop(fmu, e);
        return file_error(fmu, "publicFile", msg);
    }
    return fmi2OK;
}

static int first_32_bits(const char *hex) {
    char id[9];
    memcpy(id, hex, 8);
    id[8] = '\0';
    return (int)(int32_t)(uint32_t)strtoul(id, NULL, 16);
}

int split_key_id(const EncCipher *e) {
    char id[CIPHER_KEY_ID_CHARS + 1];
    if (e->ctx == NULL || cipher_key_id(e->ctx, id, sizeof id) != CIPHER_OK) return 0;
    return first_32_bits(id);
}

int split_secret_id(const EncCipher *e) {
    char id[CIPHER_KEY_ID_CHARS + 1];
    if (e->ctx == NULL || cipher_secret_id(e->ctx, id, sizeof id) != CIPHER_OK) return 0;
    return first_32_bits(id);
}

fmi2Status split_send(FmuInstance *fmu, EncCipher *e, int buf, int *wire, int wire_limbs, const char *name) {
    ENC_TRY(fmu, e, cipher_pack(e->ctx, enc_buf(e, buf), e->limbs, wire, wire_limbs), name);
    return fmi2OK;
}

fmi2Status split_encrypt_all(FmuInstance *fmu, EncCipher *e, const SplitValue *values, size_t n,
                             int wire_limbs) {
    for (size_t i = 0; i < n; i++) {
        ENC_TRY(fmu, e, cipher_encrypt(e->ctx, values[i].x, values[i].scale, enc_buf(e, 0), e->limbs),
                values[i].what);
        if (split_send(fmu, e, 0, values[i].wire, wire_limbs, values[i].what) != fmi2OK) return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status split_decrypt(FmuInstance *fmu, EncCipher *e, const int *wire, int wire_limbs, const char *name,
                         double *x) {
    if (split_receive(fmu, e, wire, wire_limbs, 0, name) != fmi2OK) return fmi2Error;
    ENC_TRY(fmu, e, cipher_decrypt(e->ctx, enc_buf(e, 0), e->limbs, x, NULL), name);
    return fmi2OK;
}

fmi2Status split_receive(FmuInstance *fmu, EncCipher *e, const int *wire, int wire_limbs, int buf,
                         const char *name) {
    ENC_TRY(fmu, e, cipher_unpack(e->ctx, wire, wire_limbs, enc_buf(e, buf), e->limbs), name);
    return fmi2OK;
}

int split_unset(const int *wire, int wire_limbs) {
    for (int i = 0; i < wire_limbs; i++)
        if (wire[i] != 0) return 0;
    return 1;
}

fmi2Status split_receive_all(FmuInstance *fmu, EncCipher *e, const SplitInput *in, size_t n, int wire_limbs,
                             int *unset) {
    *unset = 1;
    for (size_t i = 0; i < n; i++) *unset &= split_unset(in[i].wire, wire_limbs);
    if (*unset) return fmi2OK;
    for (size_t i = 0; i < n; i++)
        if (split_receive(fmu, e, in[i].wire, wire_limbs, in[i].buf, in[i].name) != fmi2OK) return fmi2Error;
    return fmi2OK;
}
