/*
 * teleop_keyholder.h - the key holders of the split teleoperation (one per
 * site, docs/split.md): at each evaluation decrypt the force command from the
 * evaluator and encrypt the site's measurements and gains for it. The two
 * models differ only in their variables, which they describe in a TeleopSide.
 */
#ifndef ENCDYN_TELEOP_KEYHOLDER_H
#define ENCDYN_TELEOP_KEYHOLDER_H

#include "split.h"

#define TELEOP_MAX_VALUES 4
#define TELEOP_MAX_GAINS 4

typedef struct {
    EncParams params;
    const char *key_file;
    double Ts;
    const int *ctau; /* the command's wire array */
    int wire_limbs;
    double *tau;     /* where the decrypted command goes */
    int *key_id, *secret_id;
    int *diagnostics[6]; /* overflowPlaintext .. unclassifiedDecryptions, as ENC_DIAGNOSTICS */
    SplitValue values[TELEOP_MAX_VALUES]; /* the measurements, encrypted at every evaluation */
    size_t n_values;
    /* the gains, encrypted once at initialization into calculated parameters (docs/split.md) */
    SplitValue gains[TELEOP_MAX_GAINS];
    size_t n_gains;
} TeleopSide;

/* Each key holder's model.c: its variables as a TeleopSide. */
void teleop_side(FmuInstance *fmu, TeleopSide *side);

/* FmuModel.exit_init and .do_step of both key holders (private block: one EncCipher). */
fmi2Status teleop_keyholder_exit_init(FmuInstance *fmu);
fmi2Status teleop_keyholder_do_step(FmuInstance *fmu, double t, double h);

/* The fields of a TeleopSide both key holders fill alike (their model.json names them alike). */
#define TELEOP_SIDE_COMMON(m)                                                                        \
    .params = ENC_PARAMS(m), .key_file = (m)->keyFile, .Ts = (m)->Ts, .ctau = (m)->ctau,              \
    .wire_limbs = WIRE_LIMBS, .tau = &(m)->tau, .key_id = &(m)->keyId,                                \
    .secret_id = &(m)->secretId,                                                                      \
    .diagnostics = {&(m)->overflowPlaintext, &(m)->overflowNoise, &(m)->overflowEvents,              \
                    &(m)->maxPlaintextBits, &(m)->maxNoiseBits, &(m)->unclassifiedDecryptions}

/* A key holder's FmuModel. */
#define TELEOP_KEYHOLDER_MODEL ENC_FMU_MODEL(EncCipher, teleop_keyholder_exit_init, teleop_keyholder_do_step)

#define TELEOP_SIGN(v) (double)(((v) > 0.0) - ((v) < 0.0))
#endif
