/* TeleopKeyHolderLocal: the key holder at the local (master) site of the
 * split teleoperation (model.json, docs/split.md); the evaluation is in
 * framework/teleop_keyholder.c. */
#include "TeleopKeyHolderLocal_vars.h"
#include "teleop_keyholder.h"

void teleop_side(FmuInstance *fmu, TeleopSide *s) {
    ModelVars *m = fmu->vars;
    *s = (TeleopSide){TELEOP_SIDE_COMMON(m),
                      .values = {{m->xm, 1, m->cxm, "encrypting xm"},
                                 {m->vm, 1, m->cvm, "encrypting vm"},
                                 {m->am, 1, m->cam, "encrypting am"},
                                 {TELEOP_SIGN(m->vm), 1, m->csm, "encrypting sign(vm)"}},
                      .n_values = 4,
                      .gains = {{m->mm - m->mms, 1, m->cgm, "encrypting mm - mms"},
                                {m->kp, 1, m->ckp, "encrypting kp"},
                                {m->kd, 1, m->ckd, "encrypting kd"},
                                {m->cf * m->mu_m, 1, m->cfm, "encrypting cf mu_m"}},
                      .n_gains = 4};
}

TELEOP_KEYHOLDER_MODEL;
