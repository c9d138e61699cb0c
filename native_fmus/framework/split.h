/*
 * split.h - what the split-key FMUs share (docs/split.md): a key holder's
 * context (from its keyFile, or derived from the cipher parameters as the
 * monolithic FMUs do), an evaluator's public context (from its publicFile
 * only), ciphertext variables (Integer arrays holding the packed wire form of
 * docs/ciphers.md) and the keyId output.
 */
#ifndef ENCDYN_SPLIT_H
#define ENCDYN_SPLIT_H

#include "encrypted.h"

/* A key holder's context: from key_file when it is not empty (the file's
 * scheme and resolution must equal the cipher and resolution parameters),
 * else from the parameters as enc_start. Logs naming the parameter on failure. */
fmi2Status split_holder_start(FmuInstance *fmu, EncCipher *e, const EncParams *p, const char *key_file,
                              int n_buffers, int wire_limbs);
/* An evaluator's public context from public_file (a secret file is refused).
 * Always in test-bed mode, so that a shadow the key holders send is carried
 * through, and only then. */
fmi2Status split_evaluator_start(FmuInstance *fmu, EncCipher *e, const char *public_file, int n_buffers,
                                 int wire_limbs);
/* The first 32 bits of the key id as a signed Integer. */
int split_key_id(const EncCipher *e);
/* The first 32 bits of the secret id (a key holder's), 0 without a secret. */
int split_secret_id(const EncCipher *e);
/* Pack buffer `buf` into the wire array of variable `name`. */
fmi2Status split_send(FmuInstance *fmu, EncCipher *e, int buf, int *wire, int wire_limbs, const char *name);

/* One value a key holder sends: x encrypted at `scale` into `wire`. */
typedef struct {
    double x;
    int scale;
    int *wire;
    const char *what;
} SplitValue;
/* Encrypt and send every value (through buffer 0), stopping at the first failure (logged). */
fmi2Status split_encrypt_all(FmuInstance *fmu, EncCipher *e, const SplitValue *values, size_t n,
                             int wire_limbs);
/* Receive the wire array of input `name` and decrypt it with its own scale (through buffer 0). */
fmi2Status split_decrypt(FmuInstance *fmu, EncCipher *e, const int *wire, int wire_limbs, const char *name,
                         double *x);
/* Unpack the wire array of input `name` into buffer `buf` (checked: a
 * well-formed ciphertext of this key). */
fmi2Status split_receive(FmuInstance *fmu, EncCipher *e, const int *wire, int wire_limbs, int buf,
                         const char *name);
/* 1 when no ciphertext has arrived yet: every limb is 0 (the start value). */
int split_unset(const int *wire, int wire_limbs);

/* One ciphertext input of an evaluator, received into buffer `buf`. */
typedef struct {
    const int *wire;
    int buf;
    const char *name;
} SplitInput;
/* Receive every input; *unset = 1 (and nothing received) while none has arrived yet. */
fmi2Status split_receive_all(FmuInstance *fmu, EncCipher *e, const SplitInput *in, size_t n, int wire_limbs,
                             int *unset);

/* An evaluator's life cycle. Its model.c defines split_evaluator() (its variables) and
 * split_evaluate() (one evaluation from the held inputs); exit_init makes the public context,
 * shows keyId and evaluates once, do_step checks h against Ts (when Ts > 0) and evaluates; both
 * show refusedCalls. Private block: one EncCipher. */
typedef struct {
    const char *public_file;
    double Ts; /* 0: not sampled (one evaluation per doStep, any h) */
    int n_buffers, wire_limbs;
    int *key_id, *refused;
} SplitEvaluator;
SplitEvaluator split_evaluator(FmuInstance *fmu);
fmi2Status split_evaluate(FmuInstance *fmu);
fmi2Status split_evaluator_exit_init(FmuInstance *fmu);
fmi2Status split_evaluator_do_step(FmuInstance *fmu, double t, double h);
#define SPLIT_EVALUATOR_MODEL ENC_FMU_MODEL(EncCipher, split_evaluator_exit_init, split_evaluator_do_step)

#endif
