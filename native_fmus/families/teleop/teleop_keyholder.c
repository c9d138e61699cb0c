/* teleop_keyholder.c - evaluation of both teleoperation key holders. */
#include "teleop_keyholder.h"

static void diagnostics(const EncCipher *e, const TeleopSide *s) {
    int *const *d = s->diagnostics;
    enc_diagnostics(e, d[0], d[1], d[2], d[3], d[4], d[5]);
}

/* Decrypt the command (unless `initial` and none has arrived yet) and send the measurements. */
static fmi2Status exchange(FmuInstance *fmu, EncCipher *e, const TeleopSide *s, int initial) {
    if (!(initial && split_unset(s->ctau, s->wire_limbs))) {
        double tau;
        if (split_decrypt(fmu, e, s->ctau, s->wire_limbs, "decrypting ctau", &tau) != fmi2OK) return fmi2Error;
        *s->tau = tau;
    }
    return split_encrypt_all(fmu, e, s->values, s->n_values, s->wire_limbs);
}

fmi2Status teleop_keyholder_exit_init(FmuInstance *fmu) {
    EncCipher *e = fmu->priv;
    TeleopSide s;
    teleop_side(fmu, &s);
    if (fmu_check_sample_time(fmu, s.Ts) != fmi2OK) return fmi2Error;
    if (split_holder_start(fmu, e, &s.params, s.key_file, 1, s.wire_limbs) != fmi2OK) return fmi2Error;
    *s.key_id = split_key_id(e);
    *s.secret_id = split_secret_id(e);
    *s.tau = 0.0;
    /* The gains cross once: the evaluator takes them as parameters before its initialization ends. */
    fmi2Status st = split_encrypt_all(fmu, e, s.gains, s.n_gains, s.wire_limbs);
    if (st == fmi2OK) st = exchange(fmu, e, &s, 1);
    diagnostics(e, &s);
    return st;
}

fmi2Status teleop_keyholder_do_step(FmuInstance *fmu, double t, double h) {
    (void)t;
    EncCipher *e = fmu->priv;
    TeleopSide s;
    teleop_side(fmu, &s);
    if (fmu_one_sample(fmu, h, s.Ts) != fmi2OK) return fmi2Error; /* it made one update for any n */
    fmi2Status st = exchange(fmu, e, &s, 0);
    diagnostics(e, &s);
    return st;
}
