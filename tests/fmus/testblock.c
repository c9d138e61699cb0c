/*
 * testblock.c - a tiny FMI 2.0 Co-Simulation FMU for the master's semantics tests.
 *
 *   y = k*u + c + r*t   (u: Real input, y: Real output, n: Integer count of doSteps)
 *
 * Built twice by tests/fmus/build.py:
 *   TestHold  (no -DFEEDTHROUGH): y is computed at fmi2ExitInitializationMode and at the end
 *             of each doStep from the input held over the step and the time t+h, like the
 *             sampled models of the FMU contract;
 *   TestGain  (-DFEEDTHROUGH): y follows u and the current time at once (direct feedthrough).
 * A doStep that ends after failTime returns failStatus (2 Discard, 3 Error) and logs why.
 * `label` (String) and `enabled` (Boolean, y = 0 when false) exercise typed parameters.
 * TestLimbs* (-DLIMBS=L) also have Integer arrays w[1..L] (input) and z[1..L] (output), held like
 * y: z = w + stride*n (Integer parameter stride, default 1), so array connections (ciphertexts)
 * can be tested without the cipher library; keyId, an Integer output equal to the Integer
 * parameter key, as the split FMUs show their key; and a String parameter publicFile (kept, not
 * read), so that one can stand in for an evaluator.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef LIMBS
#define LIMBS 1 /* the arrays are declared by TestLimbs* only; the others never reach them */
#endif

/* w[i] has value reference VR_W + i, z[i] VR_W + LIMBS + i (i from 0), then stride, key, keyId,
 * publicFile */
enum { VR_U, VR_Y, VR_K, VR_C, VR_R, VR_FAIL_TIME, VR_FAIL_STATUS, VR_N, VR_LABEL, VR_ENABLED, VR_W };

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    double u, y, k, c, r, fail_time, t;
    int fail_status, n, enabled, stride, key;
    char label[64], file[256];
    int w[LIMBS], z[LIMBS];
} Block;

static void block_defaults(Block *b) {
    b->u = 0.0;
    b->y = 0.0;
    b->k = 1.0;
    b->c = 0.0;
    b->r = 0.0;
    b->fail_time = 1e300;
    b->t = 0.0;
    b->fail_status = fmi2Error;
    b->n = 0;
    b->enabled = 1;
    strcpy(b->label, "none");
    b->file[0] = '\0';
    memset(b->w, 0, sizeof b->w);
    memset(b->z, 0, sizeof b->z);
    b->stride = 1;
    b->key = 0;
}

static void block_limbs(Block *b) {
    for (int i = 0; i < LIMBS; i++) b->z[i] = b->w[i] + b->stride * b->n;
}

static double block_eval(const Block *b, double t) {
    return b->enabled ? b->k * b->u + b->c + b->r * t : 0.0;
}

static void block_log(const Block *b, fmi2Status s, const char *msg, double a, double c) {
    if (b->cb.logger) b->cb.logger(b->cb.componentEnvironment, b->name, s, "logStatusError", msg, a, c);
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean log) {
    (void)guid; (void)res; (void)visible; (void)log;
    if (type != fmi2CoSimulation) return NULL;
    Block *b = calloc(1, sizeof *b);
    if (!b) return NULL;
    b->cb = *cb;
    b->name = malloc(strlen(name) + 1);
    if (!b->name) {
        free(b);
        return NULL;
    }
    strcpy(b->name, name);
    block_defaults(b);
    return b;
}

void fmi2FreeInstance(fmi2Component c) {
    Block *b = c;
    if (!b) return;
    free(b->name);
    free(b);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop) {
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    ((Block *)c)->t = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Block *b = c;
    b->y = block_eval(b, b->t);
    block_limbs(b);
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    block_defaults(c);
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Block *b = c;
    (void)noPrior;
    if (t + h > b->fail_time) {
        block_log(b, (fmi2Status)b->fail_status, "failing at t=%g as asked (failTime=%g)", t, b->fail_time);
        return (fmi2Status)b->fail_status;
    }
    b->t = t + h;
    b->n += 1;
    block_limbs(b);
#ifndef FEEDTHROUGH
    b->y = block_eval(b, b->t);
#endif
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Block *b = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_U: v[i] = b->u; break;
#ifdef FEEDTHROUGH
        case VR_Y: v[i] = block_eval(b, b->t); break;
#else
        case VR_Y: v[i] = b->y; break;
#endif
        case VR_K: v[i] = b->k; break;
        case VR_C: v[i] = b->c; break;
        case VR_R: v[i] = b->r; break;
        case VR_FAIL_TIME: v[i] = b->fail_time; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Block *b = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_U: b->u = v[i]; break;
        case VR_K: b->k = v[i]; break;
        case VR_C: b->c = v[i]; break;
        case VR_R: b->r = v[i]; break;
        case VR_FAIL_TIME: b->fail_time = v[i]; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Block *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_N) v[i] = b->n;
        else if (vr[i] == VR_FAIL_STATUS) v[i] = b->fail_status;
        else if (vr[i] >= VR_W && vr[i] < VR_W + LIMBS) v[i] = b->w[vr[i] - VR_W];
        else if (vr[i] >= VR_W + LIMBS && vr[i] < VR_W + 2 * LIMBS) v[i] = b->z[vr[i] - VR_W - LIMBS];
        else if (vr[i] == VR_W + 2 * LIMBS) v[i] = b->stride;
        else if (vr[i] == VR_W + 2 * LIMBS + 1 || vr[i] == VR_W + 2 * LIMBS + 2) v[i] = b->key;
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Block *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_FAIL_STATUS) b->fail_status = v[i];
        else if (vr[i] >= VR_W && vr[i] < VR_W + LIMBS) b->w[vr[i] - VR_W] = v[i];
        else if (vr[i] == VR_W + 2 * LIMBS) b->stride = v[i];
        else if (vr[i] == VR_W + 2 * LIMBS + 1) b->key = v[i];
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Block *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_ENABLED) return fmi2Error;
        v[i] = b->enabled;
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Block *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_ENABLED) return fmi2Error;
        b->enabled = v[i] != 0;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Block *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_LABEL) v[i] = b->label;
        else if (vr[i] == VR_W + 2 * LIMBS + 3) v[i] = b->file;
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    Block *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_LABEL) snprintf(b->label, sizeof b->label, "%s", v[i]);
        else if (vr[i] == VR_W + 2 * LIMBS + 3) snprintf(b->file, sizeof b->file, "%s", v[i]);
        else return fmi2Error;
    }
    return fmi2OK;
}

/* The rest of the FMI 2.0 CS API is not supported by this test block. */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat;
    return fmi2OK;
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)c; (void)s; (void)n;
    return fmi2Error;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)c; (void)s; (void)b; (void)n;
    return fmi2Error;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)c; (void)b; (void)n; (void)s;
    return fmi2Error;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dz[],
                                        fmi2Real dv[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dz; (void)dv;
    return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer o[], const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)o; (void)v;
    return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer o[], fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)o; (void)v;
    return fmi2Error;
}
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)c; (void)k; (void)v;
    return fmi2Discard;
}
