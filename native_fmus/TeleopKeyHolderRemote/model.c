/* TeleopKeyHolderRemote: the key holder at the remote (slave) site of the
 * split teleoperation (model.json, docs/split.md); the evaluation is in
 * framework/teleop_keyholder.c. */
#include "TeleopKeyHolderRemote_vars.h"
#include "teleop_keyholder.h"

void teleop_side(FmuInstance *fmu, TeleopSide *s) {
    ModelVars *m = fmu->vars;
    *s = (TeleopSide){TELEOP_SIDE_COMMON(m),
                      .values = {{m->xs, 1, m->cxs, "encrypting xs"},
                                 {m->vs, 1, m->cvs, "encrypting vs"},
                                 {m->as, 1, m->cas, "encrypting as"},
                                 {TELEOP_SIGN(m->vs), 1, m->css, "encrypting sign(vs)"}},
                      .n_values = 4,
                      .gains = {{m->ms - m->mms, 1, m->cgs, "encrypting ms - mms"},
                                {m->cf * m->mu_s, 1, m->cfs, "encrypting cf mu_s"}},
                      .n_gains = 2};
}

TELEOP_KEYHOLDER_MODEL;
