/*
 * fmu.h - EncDyn's small FMI 2.0 Co-Simulation framework.
 *
 * fmu.c implements every fmi2* function once: the call-order state machine,
 * variable access through the generated variable table, logging, and FMU
 * state for models whose data is plain. A model supplies one `fmu_model`
 * (its generated variable table plus a few callbacks); it never sees the
 * FMI calls themselves.
 */
#ifndef ENCDYN_FMU_H
#define ENCDYN_FMU_H

#include <stddef.h>

#include "fmi2_functions.h"

/* FMU_BINARY exists only in the FMI 3.0 build: a ciphertext variable's bytes (its int array). */
typedef enum { FMU_REAL, FMU_INTEGER, FMU_BOOLEAN, FMU_STRING, FMU_BINARY } FmuType;
typedef enum { FMU_PARAMETER, FMU_INPUT, FMU_OUTPUT } FmuCausality;

/* One row of the generated variable table: the variable lives at `offset`
 * in the model's variable block (double, int, int or char *). */
typedef struct {
    const char *name;
    fmi2ValueReference vr;
    FmuType type;
    FmuCausality causality;
    size_t offset;
    double start_real;
    int start_int; /* Integer and Boolean start */
    const char *start_string;
    size_t max_size; /* Binary: the bytes at `offset` (its maxSize); else 0 */
} FmuVar;

/* Call-order states of FMI 2.0 Co-Simulation (standard, section 4.2.4). */
typedef enum {
    FMU_INSTANTIATED = 1 << 0,
    FMU_INIT_MODE = 1 << 1,
    FMU_STEP_COMPLETE = 1 << 2,
    FMU_STEP_FAILED = 1 << 3,
    FMU_TERMINATED = 1 << 4,
    FMU_ERROR = 1 << 5,
} FmuState;

typedef struct FmuInstance FmuInstance;

typedef struct {
    const char *name;
    const char *guid;
    const FmuVar *vars;
    size_t n_vars;
    size_t vars_size;    /* sizeof the generated ModelVars block */
    size_t private_size; /* model data the framework allocates and zeroes */
    /* 1: the private block is plain data (no pointers), so fmi2GetFMUstate
     * and serialization copy it with the variable block; 0: they are refused.
     * Generated from canGetAndSetFMUstate (FMU_MODEL_DESCRIPTION). */
    int private_is_plain;
    /* Everything below may be NULL. */
    fmi2Status (*exit_init)(FmuInstance *fmu);
    fmi2Status (*do_step)(FmuInstance *fmu, double t, double h);
    /* Release what the private block points to (on free). */
    void (*release)(FmuInstance *fmu);
} FmuModel;

struct FmuInstance {
    const FmuModel *model;
    fmi2CallbackFunctions cb;
    char *instance_name;
    int logging_on;
    FmuState state;
    double start_time;
    double time;
    int terminated; /* the model ended the simulation (fmu_end_simulation) */
    void *vars; /* the model's ModelVars */
    void *priv; /* the model's private block */
};

/* Each model's model.c defines exactly one. */
extern const FmuModel fmu_model;

/* Log through the importer's logger callback; status >= fmi2Warning is
 * always logged, fmi2OK only with debug logging on. */
void fmu_log(const FmuInstance *fmu, fmi2Status status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Allocate through the importer's allocator (zeroed) and free. */
void *fmu_calloc(const FmuInstance *fmu, size_t n, size_t size);
void fmu_free(const FmuInstance *fmu, void *p);

/* For a model's do_step: end the simulation at time t, as FMI 2.0
 * Co-Simulation lets a slave do. Returns fmi2Discard for do_step to return;
 * fmi2GetBooleanStatus(fmi2Terminated) is then true and
 * fmi2GetRealStatus(fmi2LastSuccessfulTime) is t. */
fmi2Status fmu_end_simulation(FmuInstance *fmu, double t);

/* The most updates (sampled models) or internal steps (plants) one doStep
 * performs; a step that needs more is an fmi2Error naming the parameter. */
#define FMU_MAX_UPDATES 1000000000L

/* For sampled models: the number of updates in a step of h at sample time
 * Ts, or -1 (logged, naming Ts and h) when h is not a whole multiple or
 * needs more than FMU_MAX_UPDATES updates. */
long fmu_sample_count(const FmuInstance *fmu, double h, double Ts);

/* For the split key holders: h must be exactly one sample time, since each
 * update needs a round trip through the evaluator (fmi2Error naming h and Ts
 * otherwise). */
fmi2Status fmu_one_sample(const FmuInstance *fmu, double h, double Ts);
/* For sampled models in fmi2ExitInitializationMode: fmi2Error (logged,
 * naming Ts) unless Ts > 0. */
fmi2Status fmu_check_sample_time(const FmuInstance *fmu, double Ts);

/* The FMI 3.0 Binary get/set of fmi3.c, with the core's call-order and
 * variable checks. A Binary variable is an int32 array (a ciphertext's wire
 * form, docs/ciphers.md). A set copies the bytes and zeroes the rest of the
 * variable's maxSize bytes, refusing (fmi2Error naming the variable) a larger
 * value; so a get can return the value without its trailing zero limbs (its
 * address in the variable block and that size, the bytes cipher_ct_serialize
 * makes): what crosses the wire is the ciphertext, not its padding, and the
 * receiver holds the same array. */
fmi2Status fmu_get_binary(fmi2Component c, const char *fn, const fmi2ValueReference vr[], size_t nvr,
                          size_t sizes[], const unsigned char *values[]);
fmi2Status fmu_set_binary(fmi2Component c, const char *fn, const fmi2ValueReference vr[], size_t nvr,
                          const size_t sizes[], const unsigned char *const values[]);

#endif
