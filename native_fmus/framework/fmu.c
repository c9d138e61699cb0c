/*
 * fmu.c - every fmi2* function of a Co-Simulation FMU, once, for all of
 * EncDyn's native models: the call-order state machine of FMI 2.0 (section
 * 4.2.4), variable access through the generated table, logging that names
 * the variable concerned, and FMU state for models with plain data.
 */
#include "fmu.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define ANY_STATE (FMU_INSTANTIATED | FMU_INIT_MODE | FMU_STEP_COMPLETE | FMU_STEP_FAILED | FMU_TERMINATED | FMU_ERROR)
#define GET_STATES (FMU_INIT_MODE | FMU_STEP_COMPLETE | FMU_STEP_FAILED | FMU_TERMINATED | FMU_ERROR)
#define SNAPSHOT_MAGIC 0x45444653u /* "EDFS" */

static const char *const log_categories[] = {"logStatusWarning", "logStatusError", "logAll"};

/* ---- logging and memory --------------------------------------------------- */

void fmu_log(const FmuInstance *fmu, fmi2Status status, const char *fmt, ...) {
    if (status == fmi2OK && !fmu->logging_on) return;
    char raw[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(raw, sizeof raw, fmt, ap);
    va_end(ap);
    /* The logger takes a printf format: double every '%' of the text. */
    char msg[2 * sizeof raw];
    size_t j = 0;
    for (size_t i = 0; raw[i] != '\0'; i++) {
        if (raw[i] == '%') msg[j++] = '%';
        msg[j++] = raw[i];
    }
    msg[j] = '\0';
    const char *category = status >= fmi2Error ? "logStatusError"
                           : status == fmi2Warning ? "logStatusWarning"
                                                   : "logAll";
    fmu->cb.logger(fmu->cb.componentEnvironment, fmu->instance_name, status, category, msg);
}

void *fmu_calloc(const FmuInstance *fmu, size_t n, size_t size) {
    return fmu->cb.allocateMemory(n == 0 ? 1 : n, size == 0 ? 1 : size);
}

void fmu_free(const FmuInstance *fmu, void *p) {
    if (p != NULL) fmu->cb.freeMemory(p);
}

static char *dup_string(const FmuInstance *fmu, const char *s) {
    size_t n = strlen(s) + 1;
    char *d = fmu_calloc(fmu, n, 1);
    if (d != NULL) memcpy(d, s, n);
    return d;
}

long fmu_sample_count(const FmuInstance *fmu, double h, double Ts) {
    if (!(Ts > 0.0) || !isfinite(Ts)) {
        fmu_log(fmu, fmi2Error, "parameter Ts = %g: the sample time must be a positive number", Ts);
        return -1;
    }
    double n = h / Ts;
    /* Bounded before the conversion to long, which is undefined beyond LONG_MAX. */
    if (!(n <= FMU_MAX_UPDATES + 0.5)) {
        fmu_log(fmu, fmi2Error,
                "fmi2DoStep: communication step size h = %.15g at the sample time Ts = %.15g needs %.3g updates, "
                "more than the %ld allowed in one doStep",
                h, Ts, n, FMU_MAX_UPDATES);
        return -1;
    }
    double k = nearbyint(n);
    if (k < 1.0 || fabs(h - k * Ts) > 1e-9 * h) {
        fmu_log(fmu, fmi2Error,
                "fmi2DoStep: communication step size h = %.15g is not a whole multiple of the sample time Ts = %.15g",
                h, Ts);
        return -1;
    }
    return (long)k;
}

fmi2Status fmu_one_sample(const FmuInstance *fmu, double h, double Ts) {
    long n = fmu_sample_count(fmu, h, Ts);
    if (n < 0) return fmi2Error;
    if (n != 1) {
        fmu_log(fmu, fmi2Error,
                "fmi2DoStep: h = %g is %ld sample times Ts = %g: the split system makes one update per step "
                "(each needs a round trip through the evaluator), so h must equal Ts",
                h, n, Ts);
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmu_end_simulation(FmuInstance *fmu, double t) {
    fmu_log(fmu, fmi2OK, "the simulation ends at t = %.17g: the model asks to terminate", t);
    fmu->terminated = 1;
    fmu->time = t;
    return fmi2Discard;
}

fmi2Status fmu_check_sample_time(const FmuInstance *fmu, double Ts) {
    if (Ts > 0.0) return fmi2OK;
    fmu_log(fmu, fmi2Error, "parameter Ts = %g: the sample time must be > 0", Ts);
    return fmi2Error;
}

/* ---- call order ------------------------------------------------------------ */

static const char *state_name(FmuState s) {
    switch (s) {
    case FMU_INSTANTIATED: return "instantiated";
    case FMU_INIT_MODE: return "initialization mode";
    case FMU_STEP_COMPLETE: return "step complete";
    case FMU_STEP_FAILED: return "step failed";
    case FMU_TERMINATED: return "terminated";
    case FMU_ERROR: return "error";
    }
    return "unknown";
}

static int allowed(FmuInstance *fmu, const char *fn, unsigned states) {
    if (fmu == NULL) return 0;
    if (fmu->state & states) return 1;
    fmu_log(fmu, fmi2Error, "%s must not be called in state '%s'", fn, state_name(fmu->state));
    return 0;
}

/* ---- variables ------------------------------------------------------------- */

static void *var_addr(const FmuInstance *fmu, const FmuVar *v) {
    return (char *)fmu->vars + v->offset;
}

static void free_strings(const FmuInstance *fmu, void *vars) {
    const FmuModel *m = fmu->model;
    for (size_t i = 0; i < m->n_vars; i++) {
        if (m->vars[i].type != FMU_STRING) continue;
        char **p = (char **)((char *)vars + m->vars[i].offset);
        fmu_free(fmu, *p);
        *p = NULL;
    }
}

/* Deep-copy the String variables of `src` into the block `dst` (whose
 * string pointers are overwritten). */
static int copy_strings(const FmuInstance *fmu, void *dst, const void *src) {
    const FmuModel *m = fmu->model;
    for (size_t i = 0; i < m->n_vars; i++) {
        if (m->vars[i].type != FMU_STRING) continue;
        char *const *s = (char *const *)((const char *)src + m->vars[i].offset);
        char **d = (char **)((char *)dst + m->vars[i].offset);
        *d = *s == NULL ? NULL : dup_string(fmu, *s);
        if (*s != NULL && *d == NULL) return -1;
    }
    return 0;
}

static int set_defaults(FmuInstance *fmu) {
    const FmuModel *m = fmu->model;
    free_strings(fmu, fmu->vars);
    memset(fmu->vars, 0, m->vars_size);
    for (size_t i = 0; i < m->n_vars; i++) {
        const FmuVar *v = &m->vars[i];
        void *p = var_addr(fmu, v);
        switch (v->type) {
        case FMU_REAL: *(double *)p = v->start_real; break;
        case FMU_INTEGER:
        case FMU_BOOLEAN: *(int *)p = v->start_int; break;
        case FMU_STRING:
            *(char **)p = dup_string(fmu, v->start_string != NULL ? v->start_string : "");
            if (*(char **)p == NULL) return -1;
            break;
        case FMU_BINARY: break; /* all zero: no ciphertext yet */
        }
    }
    return 0;
}

static const char *type_name(FmuType t) {
    static const char *const names[] = {"Real", "Integer", "Boolean", "String", "Binary"};
    return names[t];
}

static const FmuVar *lookup(FmuInstance *fmu, const char *fn, fmi2ValueReference vr, FmuType type) {
    const FmuModel *m = fmu->model;
    const FmuVar *v = NULL;
    if (vr >= 1 && vr <= m->n_vars && m->vars[vr - 1].vr == vr) v = &m->vars[vr - 1];
    if (v == NULL) {
        fmu_log(fmu, fmi2Error, "%s: unknown value reference %u", fn, vr);
        return NULL;
    }
    if (v->type != type) {
        fmu_log(fmu, fmi2Error, "%s: value reference %u is the %s variable '%s', not a %s", fn, vr,
                type_name(v->type), v->name, type_name(type));
        return NULL;
    }
    return v;
}

/* May the variable be set now? Parameters before the end of
 * initialization, inputs also between steps, outputs never. */
static int settable(FmuInstance *fmu, const char *fn, const FmuVar *v) {
    unsigned states = v->causality == FMU_PARAMETER ? (FMU_INSTANTIATED | FMU_INIT_MODE)
                      : v->causality == FMU_INPUT   ? (FMU_INSTANTIATED | FMU_INIT_MODE | FMU_STEP_COMPLETE)
                                                    : 0u;
    if (fmu->state & states) return 1;
    if (v->causality == FMU_OUTPUT)
        fmu_log(fmu, fmi2Error, "%s: '%s' is an output and cannot be set", fn, v->name);
    else
        fmu_log(fmu, fmi2Error, "%s: %s '%s' cannot be set in state '%s'", fn,
                v->causality == FMU_PARAMETER ? "parameter" : "input", v->name, state_name(fmu->state));
    return 0;
}

/* A NULL pointer argument is a caller's error to report, not to dereference. */
static int given(FmuInstance *fmu, const char *fn, const void *p, const char *what) {
    if (p != NULL) return 1;
    fmu_log(fmu, fmi2Error, "%s: %s is NULL", fn, what);
    return 0;
}

/* FMI 2.0 lets nvr be 0 with NULL arrays, not more. */
static int arrays_given(FmuInstance *fmu, const char *fn, const void *vr, const void *value, size_t nvr) {
    return nvr == 0 || (given(fmu, fn, vr, "the value reference array (nvr > 0)") &&
                        given(fmu, fn, value, "the value array (nvr > 0)"));
}

#define GETTER(fname, ctype, ftype, field_type)                                                      \
    fmi2Status fname(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, ctype value[]) {    \
        FmuInstance *fmu = c;                                                                        \
        if (!allowed(fmu, #fname, GET_STATES) || !arrays_given(fmu, #fname, vr, value, nvr)) return fmi2Error; \
        for (size_t i = 0; i < nvr; i++) {                                                           \
            const FmuVar *v = lookup(fmu, #fname, vr[i], ftype);                                     \
            if (v == NULL) return fmi2Error;                                                         \
            value[i] = *(const field_type *)var_addr(fmu, v);                                        \
        }                                                                                            \
        return fmi2OK;                                                                               \
    }

GETTER(fmi2GetReal, fmi2Real, FMU_REAL, double)
GETTER(fmi2GetInteger, fmi2Integer, FMU_INTEGER, int)
GETTER(fmi2GetBoolean, fmi2Boolean, FMU_BOOLEAN, int)
GETTER(fmi2GetString, fmi2String, FMU_STRING, char *)

/* Store one value into its variable; 0 (after logging why) when the value is refused. */
static int store_real(FmuInstance *fmu, const char *fn, const FmuVar *v, fmi2Real x) {
    if (!isfinite(x)) {
        fmu_log(fmu, fmi2Error, "%s: '%s' = %g is not a finite number", fn, v->name, x);
        return 0;
    }
    *(double *)var_addr(fmu, v) = x;
    return 1;
}

static int store_integer(FmuInstance *fmu, const char *fn, const FmuVar *v, fmi2Integer x) {
    (void)fn;
    *(int *)var_addr(fmu, v) = x;
    return 1;
}

static int store_boolean(FmuInstance *fmu, const char *fn, const FmuVar *v, fmi2Boolean x) {
    (void)fn;
    *(int *)var_addr(fmu, v) = x != fmi2False;
    return 1;
}

static int store_string(FmuInstance *fmu, const char *fn, const FmuVar *v, fmi2String x) {
    char *copy = dup_string(fmu, x != NULL ? x : "");
    if (copy == NULL) {
        fmu_log(fmu, fmi2Error, "%s: out of memory setting '%s'", fn, v->name);
        return 0;
    }
    char **p = var_addr(fmu, v);
    fmu_free(fmu, *p);
    *p = copy;
    return 1;
}

#define SETTER(fname, ctype, ftype, store)                                                                \
    fmi2Status fname(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const ctype value[]) {   \
        FmuInstance *fmu = c;                                                                             \
        if (!allowed(fmu, #fname, ANY_STATE) || !arrays_given(fmu, #fname, vr, value, nvr)) return fmi2Error; \
        for (size_t i = 0; i < nvr; i++) {                                                                \
            const FmuVar *v = lookup(fmu, #fname, vr[i], ftype);                                          \
            if (v == NULL || !settable(fmu, #fname, v) || !store(fmu, #fname, v, value[i])) return fmi2Error; \
        }                                                                                                 \
        return fmi2OK;                                                                                    \
    }

SETTER(fmi2SetReal, fmi2Real, FMU_REAL, store_real)
SETTER(fmi2SetInteger, fmi2Integer, FMU_INTEGER, store_integer)
SETTER(fmi2SetBoolean, fmi2Boolean, FMU_BOOLEAN, store_boolean)
SETTER(fmi2SetString, fmi2String, FMU_STRING, store_string)

fmi2Status fmu_get_binary(fmi2Component c, const char *fn, const fmi2ValueReference vr[], size_t nvr,
                          size_t sizes[], const unsigned char *values[]) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, fn, GET_STATES) || !arrays_given(fmu, fn, vr, values, nvr) ||
        !arrays_given(fmu, fn, vr, sizes, nvr))
        return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const FmuVar *v = lookup(fmu, fn, vr[i], FMU_BINARY);
        if (v == NULL) return fmi2Error;
        /* Whole int32 limbs up to the last nonzero one: the bytes cipher_ct_serialize makes. */
        const int32_t *limbs = var_addr(fmu, v);
        size_t n = v->max_size / sizeof *limbs;
        while (n > 0 && limbs[n - 1] == 0) n--;
        values[i] = var_addr(fmu, v);
        sizes[i] = n * sizeof *limbs;
    }
    return fmi2OK;
}

fmi2Status fmu_set_binary(fmi2Component c, const char *fn, const fmi2ValueReference vr[], size_t nvr,
                          const size_t sizes[], const unsigned char *const values[]) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, fn, ANY_STATE) || !arrays_given(fmu, fn, vr, values, nvr) ||
        !arrays_given(fmu, fn, vr, sizes, nvr))
        return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const FmuVar *v = lookup(fmu, fn, vr[i], FMU_BINARY);
        if (v == NULL || !settable(fmu, fn, v)) return fmi2Error;
        if (sizes[i] > v->max_size) {
            fmu_log(fmu, fmi2Error, "%s: '%s' got a value of %zu bytes, more than its maxSize of %zu bytes", fn,
                    v->name, sizes[i], v->max_size);
            return fmi2Error;
        }
        if (sizes[i] > 0 && !given(fmu, fn, values[i], "a value of nonzero size")) return fmi2Error;
        unsigned char *p = var_addr(fmu, v);
        if (sizes[i] > 0) memcpy(p, values[i], sizes[i]);
        memset(p + sizes[i], 0, v->max_size - sizes[i]);
    }
    return fmi2OK;
}

/* ---- life cycle ------------------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2SetDebugLogging", ANY_STATE)) return fmi2Error;
    if (nCategories > 0 && !given(fmu, "fmi2SetDebugLogging", categories, "categories (nCategories > 0)"))
        return fmi2Error;
    for (size_t i = 0; i < nCategories; i++) {
        if (!given(fmu, "fmi2SetDebugLogging", categories[i], "a category")) return fmi2Error;
        size_t k = 0;
        while (k < sizeof log_categories / sizeof log_categories[0] && strcmp(categories[i], log_categories[k]) != 0)
            k++;
        if (k == sizeof log_categories / sizeof log_categories[0]) {
            fmu_log(fmu, fmi2Error,
                    "fmi2SetDebugLogging: unknown log category '%s' (expected logStatusWarning, logStatusError "
                    "or logAll)",
                    categories[i]);
            return fmi2Error;
        }
    }
    fmu->logging_on = loggingOn != fmi2False;
    return fmi2OK;
}

void fmi2FreeInstance(fmi2Component c) {
    FmuInstance *fmu = c;
    if (fmu == NULL) return;
    /* Without a private block (instantiation ran out of memory) there is nothing to release. */
    if (fmu->model->release != NULL && fmu->priv != NULL) fmu->model->release(fmu);
    if (fmu->vars != NULL) free_strings(fmu, fmu->vars);
    fmu_free(fmu, fmu->vars);
    fmu_free(fmu, fmu->priv);
    fmu_free(fmu, fmu->instance_name);
    fmu->cb.freeMemory(fmu);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL || functions->logger == NULL || functions->allocateMemory == NULL ||
        functions->freeMemory == NULL)
        return NULL;
    const char *name = instanceName != NULL ? instanceName : fmu_model.name;
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: this FMU supports only Co-Simulation (fmuType=fmi2CoSimulation)");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, fmu_model.guid) != 0) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: fmuGUID does not match the GUID of this binary (wrong "
                          "modelDescription.xml?)");
        return NULL;
    }
    FmuInstance *fmu = functions->allocateMemory(1, sizeof *fmu);
    if (fmu == NULL) return NULL;
    fmu->model = &fmu_model;
    fmu->cb = *functions;
    fmu->logging_on = loggingOn != fmi2False;
    fmu->state = FMU_INSTANTIATED;
    fmu->instance_name = dup_string(fmu, name);
    fmu->vars = fmu_calloc(fmu, 1, fmu_model.vars_size);
    fmu->priv = fmu_calloc(fmu, 1, fmu_model.private_size);
    if (fmu->instance_name == NULL || fmu->vars == NULL || fmu->priv == NULL || set_defaults(fmu) != 0) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: out of memory");
        fmi2FreeInstance(fmu);
        return NULL;
    }
    return fmu;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    FmuInstance *fmu = c;
    (void)toleranceDefined;
    (void)tolerance;
    if (!allowed(fmu, "fmi2SetupExperiment", FMU_INSTANTIATED)) return fmi2Error;
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        fmu_log(fmu, fmi2Error, "fmi2SetupExperiment: startTime = %g, stopTime = %g is not a valid interval",
                startTime, stopTime);
        return fmi2Error;
    }
    fmu->start_time = startTime;
    fmu->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2EnterInitializationMode", FMU_INSTANTIATED)) return fmi2Error;
    fmu->state = FMU_INIT_MODE;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2ExitInitializationMode", FMU_INIT_MODE)) return fmi2Error;
    fmi2Status s = fmu->model->exit_init != NULL ? fmu->model->exit_init(fmu) : fmi2OK;
    fmu->state = s <= fmi2Warning ? FMU_STEP_COMPLETE : FMU_ERROR;
    return s;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    FmuInstance *fmu = c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!allowed(fmu, "fmi2DoStep", FMU_STEP_COMPLETE)) return fmi2Error;
    double t = currentCommunicationPoint, h = communicationStepSize;
    if (!(h > 0.0) || !isfinite(h)) {
        fmu_log(fmu, fmi2Error, "fmi2DoStep: communicationStepSize = %g must be positive", h);
        return fmi2Error;
    }
    if (!isfinite(t) || fabs(t - fmu->time) > 1e-9 * fmax(1.0, fabs(fmu->time))) {
        fmu_log(fmu, fmi2Error, "fmi2DoStep: currentCommunicationPoint = %.17g, but the FMU is at time %.17g", t,
                fmu->time);
        return fmi2Error;
    }
    fmi2Status s = fmu->model->do_step != NULL ? fmu->model->do_step(fmu, fmu->time, h) : fmi2OK;
    if (s <= fmi2Warning) {
        fmu->time = t + h;
    } else {
        fmu->state = s == fmi2Discard ? FMU_STEP_FAILED : FMU_ERROR;
    }
    return s;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2Terminate", FMU_STEP_COMPLETE | FMU_STEP_FAILED)) return fmi2Error;
    fmu->state = FMU_TERMINATED;
    return fmi2OK;
}

/* Back to the instantiated state with start values. The private block is
 * kept: a model may reuse what it built (an encrypted model its key). */
fmi2Status fmi2Reset(fmi2Component c) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2Reset", ANY_STATE)) return fmi2Error;
    if (set_defaults(fmu) != 0) {
        fmu_log(fmu, fmi2Error, "fmi2Reset: out of memory");
        fmu->state = FMU_ERROR;
        return fmi2Error;
    }
    fmu->start_time = 0.0;
    fmu->time = 0.0;
    fmu->terminated = 0;
    fmu->state = FMU_INSTANTIATED;
    return fmi2OK;
}

/* ---- FMU state ------------------------------------------------------------- */

typedef struct {
    uint32_t magic;
    FmuState state;
    int terminated;
    double start_time;
    double time;
    void *vars; /* a ModelVars block with its own copies of the strings */
    void *priv; /* a copy of the plain private block */
} Snapshot;

static int state_supported(FmuInstance *fmu, const char *fn) {
    if (fmu->model->private_is_plain) return 1;
    fmu_log(fmu, fmi2Error,
            "%s: %s does not support FMU state (canGetAndSetFMUstate=\"false\": its cipher context cannot be "
            "copied)",
            fn, fmu->model->name);
    return 0;
}

static Snapshot *snapshot_alloc(FmuInstance *fmu) {
    Snapshot *s = fmu_calloc(fmu, 1, sizeof *s);
    if (s == NULL) return NULL;
    s->magic = SNAPSHOT_MAGIC;
    s->vars = fmu_calloc(fmu, 1, fmu->model->vars_size);
    s->priv = fmu_calloc(fmu, 1, fmu->model->private_size);
    if (s->vars == NULL || s->priv == NULL) {
        fmu_free(fmu, s->vars);
        fmu_free(fmu, s->priv);
        fmu_free(fmu, s);
        return NULL;
    }
    return s;
}

static void snapshot_free(FmuInstance *fmu, Snapshot *s) {
    if (s == NULL) return;
    free_strings(fmu, s->vars);
    fmu_free(fmu, s->vars);
    fmu_free(fmu, s->priv);
    fmu_free(fmu, s);
}

/* Copy block + strings + private data + times from one place to the other;
 * the destination's old strings are freed. */
static int snapshot_copy(FmuInstance *fmu, void *dst_vars, void *dst_priv, const void *src_vars,
                         const void *src_priv) {
    free_strings(fmu, dst_vars);
    memcpy(dst_vars, src_vars, fmu->model->vars_size);
    memcpy(dst_priv, src_priv, fmu->model->private_size);
    return copy_strings(fmu, dst_vars, src_vars);
}

static Snapshot *valid_snapshot(FmuInstance *fmu, const char *fn, fmi2FMUstate state) {
    Snapshot *s = state;
    if (s == NULL || s->magic != SNAPSHOT_MAGIC) {
        fmu_log(fmu, fmi2Error, "%s: not an FMU state of this FMU", fn);
        return NULL;
    }
    return s;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2GetFMUstate", ANY_STATE & ~FMU_ERROR) || !state_supported(fmu, "fmi2GetFMUstate") ||
        !given(fmu, "fmi2GetFMUstate", state, "the state pointer"))
        return fmi2Error;
    Snapshot *s = *state != NULL ? valid_snapshot(fmu, "fmi2GetFMUstate", *state) : snapshot_alloc(fmu);
    if (s == NULL || snapshot_copy(fmu, s->vars, s->priv, fmu->vars, fmu->priv) != 0) {
        fmu_log(fmu, fmi2Error, "fmi2GetFMUstate: cannot store the state");
        return fmi2Error;
    }
    s->state = fmu->state;
    s->terminated = fmu->terminated;
    s->start_time = fmu->start_time;
    s->time = fmu->time;
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2SetFMUstate", ANY_STATE & ~FMU_ERROR) || !state_supported(fmu, "fmi2SetFMUstate"))
        return fmi2Error;
    Snapshot *s = valid_snapshot(fmu, "fmi2SetFMUstate", state);
    if (s == NULL) return fmi2Error;
    if (snapshot_copy(fmu, fmu->vars, fmu->priv, s->vars, s->priv) != 0) {
        fmu_log(fmu, fmi2Error, "fmi2SetFMUstate: out of memory");
        return fmi2Error;
    }
    fmu->state = s->state;
    fmu->terminated = s->terminated;
    fmu->start_time = s->start_time;
    fmu->time = s->time;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    FmuInstance *fmu = c;
    if (fmu == NULL || state == NULL) return fmi2Error;
    if (*state == NULL) return fmi2OK;
    Snapshot *s = valid_snapshot(fmu, "fmi2FreeFMUstate", *state);
    if (s == NULL) return fmi2Error;
    snapshot_free(fmu, s);
    *state = NULL;
    return fmi2OK;
}

/* Serialized layout: header {magic, state, terminated, start_time, time,
 * guid length, block sizes}, GUID, the variable block with string pointers zeroed, the
 * private block, then each String variable as length + bytes. */
typedef struct {
    uint32_t magic;
    uint32_t state;
    uint32_t terminated;
    uint32_t reserved; /* keeps the doubles aligned */
    double start_time;
    double time;
    uint64_t guid_len, vars_size, priv_size;
} SerialHeader;

static size_t serial_size(FmuInstance *fmu, const Snapshot *s) {
    const FmuModel *m = fmu->model;
    size_t n = sizeof(SerialHeader) + strlen(m->guid) + m->vars_size + m->private_size;
    for (size_t i = 0; i < m->n_vars; i++) {
        if (m->vars[i].type != FMU_STRING) continue;
        const char *str = *(char *const *)((const char *)s->vars + m->vars[i].offset);
        n += sizeof(uint64_t) + (str != NULL ? strlen(str) : 0);
    }
    return n;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2SerializedFMUstateSize", ANY_STATE) ||
        !state_supported(fmu, "fmi2SerializedFMUstateSize"))
        return fmi2Error;
    Snapshot *s = valid_snapshot(fmu, "fmi2SerializedFMUstateSize", state);
    if (s == NULL || !given(fmu, "fmi2SerializedFMUstateSize", size, "the size pointer")) return fmi2Error;
    *size = serial_size(fmu, s);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte out[], size_t size) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2SerializeFMUstate", ANY_STATE) || !state_supported(fmu, "fmi2SerializeFMUstate"))
        return fmi2Error;
    Snapshot *s = valid_snapshot(fmu, "fmi2SerializeFMUstate", state);
    if (s == NULL || !given(fmu, "fmi2SerializeFMUstate", out, "the buffer")) return fmi2Error;
    const FmuModel *m = fmu->model;
    if (size < serial_size(fmu, s)) {
        fmu_log(fmu, fmi2Error, "fmi2SerializeFMUstate: buffer of %zu bytes is too small (need %zu)", size,
                serial_size(fmu, s));
        return fmi2Error;
    }
    SerialHeader h = {SNAPSHOT_MAGIC, (uint32_t)s->state, (uint32_t)(s->terminated != 0), 0,
                      s->start_time, s->time, strlen(m->guid), m->vars_size, m->private_size};
    char *p = out;
    memcpy(p, &h, sizeof h);
    p += sizeof h;
    memcpy(p, m->guid, h.guid_len);
    p += h.guid_len;
    char *block = p;
    memcpy(block, s->vars, m->vars_size);
    p += m->vars_size;
    memcpy(p, s->priv, m->private_size);
    p += m->private_size;
    for (size_t i = 0; i < m->n_vars; i++) {
        if (m->vars[i].type != FMU_STRING) continue;
        const char *str = *(char *const *)((const char *)s->vars + m->vars[i].offset);
        uint64_t len = str != NULL ? strlen(str) : 0;
        char *const null_string = NULL;
        memcpy(block + m->vars[i].offset, &null_string, sizeof null_string);
        memcpy(p, &len, sizeof len);
        p += sizeof len;
        if (len > 0) memcpy(p, str, len);
        p += len;
    }
    return fmi2OK;
}

/* Exactly one FmuState bit: allowed() tests bits, so a state with several
 * would pass every call-order check. */
static int one_known_state(uint32_t state) {
    return state != 0 && (state & (state - 1)) == 0 && (state & ~(uint32_t)ANY_STATE) == 0;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte in[], size_t size, fmi2FMUstate *state) {
    FmuInstance *fmu = c;
    if (!allowed(fmu, "fmi2DeSerializeFMUstate", ANY_STATE) || !state_supported(fmu, "fmi2DeSerializeFMUstate"))
        return fmi2Error;
    if (!given(fmu, "fmi2DeSerializeFMUstate", state, "the state pointer") ||
        (size > 0 && !given(fmu, "fmi2DeSerializeFMUstate", in, "the buffer (size > 0)")))
        return fmi2Error;
    const FmuModel *m = fmu->model;
    SerialHeader h;
    size_t fixed = sizeof h + strlen(m->guid) + m->vars_size + m->private_size;
    if (size >= sizeof h) memcpy(&h, in, sizeof h);
    if (size < fixed || h.magic != SNAPSHOT_MAGIC || h.guid_len != strlen(m->guid) || h.vars_size != m->vars_size ||
        h.priv_size != m->private_size || memcmp(in + sizeof h, m->guid, h.guid_len) != 0 ||
        !one_known_state(h.state)) {
        fmu_log(fmu, fmi2Error, "fmi2DeSerializeFMUstate: the %zu bytes are not a serialized state of %s", size,
                m->name);
        return fmi2Error;
    }
    Snapshot *s = snapshot_alloc(fmu);
    if (s == NULL) {
        fmu_log(fmu, fmi2Error, "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    const char *p = in + sizeof h + h.guid_len;
    memcpy(s->vars, p, m->vars_size);
    p += m->vars_size;
    memcpy(s->priv, p, m->private_size);
    p += m->private_size;
    size_t left = size - fixed;
    int ok = 1;
    for (size_t i = 0; i < m->n_vars; i++) {
        if (m->vars[i].type != FMU_STRING) continue;
        char **d = (char **)((char *)s->vars + m->vars[i].offset);
        *d = NULL;
        uint64_t len = 0;
        if (!ok || left < sizeof len) {
            ok = 0;
            continue;
        }
        memcpy(&len, p, sizeof len);
        p += sizeof len;
        left -= sizeof len;
        if (len > left || (*d = fmu_calloc(fmu, (size_t)len + 1, 1)) == NULL) {
            ok = 0;
            continue;
        }
        memcpy(*d, p, (size_t)len);
        p += len;
        left -= (size_t)len;
    }
    if (!ok) {
        snapshot_free(fmu, s);
        fmu_log(fmu, fmi2Error, "fmi2DeSerializeFMUstate: truncated string data in the serialized state");
        return fmi2Error;
    }
    s->state = (FmuState)h.state;
    s->terminated = h.terminated != 0;
    s->start_time = h.start_time;
    s->time = h.time;
    if (*state != NULL) fmi2FreeFMUstate(c, state);
    *state = s;
    return fmi2OK;
}

/* ---- what these FMUs do not provide (the model description says so) -------- */

static fmi2Status unsupported(fmi2Component c, const char *fn, const char *why) {
    FmuInstance *fmu = c;
    if (fmu != NULL) fmu_log(fmu, fmi2Error, "%s is not supported (%s)", fn, why);
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative=\"false\"");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs=\"false\"");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder=\"0\"");
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return unsupported(c, "fmi2CancelStep", "canRunAsynchronuously=\"false\": doStep never returns fmi2Pending");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s, (void)value;
    return unsupported(c, "fmi2GetStatus", "doStep never returns fmi2Pending");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    FmuInstance *fmu = c;
    if (fmu == NULL || s != fmi2LastSuccessfulTime)
        return unsupported(c, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime is available");
    if (!given(fmu, "fmi2GetRealStatus", value, "the value pointer")) return fmi2Error;
    *value = fmu->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s, (void)value;
    return unsupported(c, "fmi2GetIntegerStatus", "no integer status is defined");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    FmuInstance *fmu = c;
    if (fmu == NULL || s != fmi2Terminated)
        return unsupported(c, "fmi2GetBooleanStatus", "only fmi2Terminated is available");
    if (!given(fmu, "fmi2GetBooleanStatus", value, "the value pointer")) return fmi2Error;
    *value = fmu->terminated ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s, (void)value;
    return unsupported(c, "fmi2GetStringStatus", "no string status is defined");
}
