/*
 * fmi3.c - the FMI 3.0 Co-Simulation interface of a native model, as a thin
 * layer over the FMI 2.0 core of fmu.c (built with its fmi2* symbols hidden):
 * one state machine, one variable table, one model.c for both versions.
 *
 * What FMI 3.0 adds is mapped here: the logMessage callback (the core logs
 * through an FMI 2.0 logger), fmi3Boolean (a C bool, the core keeps int),
 * Binary variables (fmu_get_binary/fmu_set_binary), and doStep's output
 * arguments. Event mode, clocks, Model Exchange and Scheduled Execution are
 * not provided (hasEventMode="false"): those functions return fmi3Error
 * saying so.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi3_functions.h"
#include "fmu.h"

/* What the FMI 2.0 core's componentEnvironment points to in an FMI 3.0 instance. */
typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Host;

static void host_logger(fmi2ComponentEnvironment e, fmi2String name, fmi2Status status, fmi2String category,
                        fmi2String message, ...) {
    (void)name;
    const Host *host = e;
    if (host == NULL || host->log == NULL) return;
    /* fmu_log doubles every '%' for an FMI 2.0 logger's printf format: undo that here. */
    char text[2048];
    va_list ap;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    host->log(host->env, status > fmi2Fatal ? fmi3Fatal : (fmi3Status)status, category, text);
}

static fmi3Status refuse(fmi3Instance instance, const char *fn, const char *why) {
    if (instance != NULL) fmu_log(instance, fmi2Error, "%s is not supported: %s", fn, why);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    return (fmi3Status)fmi2SetDebugLogging(instance, loggingOn, nCategories, categories);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    /* Steps never return early and no variable is intermediate: those arguments change nothing. */
    (void)earlyReturnAllowed, (void)requiredIntermediateVariables, (void)intermediateUpdate;
    Host *host = calloc(1, sizeof *host);
    if (host == NULL) return NULL;
    *host = (Host){env, logMessage};
    const char *name = instanceName != NULL ? instanceName : fmu_model.name;
    if (eventModeUsed || nRequiredIntermediateVariables > 0) {
        host_logger(host, name, fmi2Error, "logStatusError",
                    eventModeUsed ? "fmi3InstantiateCoSimulation: event mode is not supported (hasEventMode=false): "
                                    "instantiate with eventModeUsed = false"
                                  : "fmi3InstantiateCoSimulation: this FMU has no intermediate variables");
        free(host);
        return NULL;
    }
    fmi2CallbackFunctions cb = {host_logger, calloc, free, NULL, host};
    fmi3Instance fmu = fmi2Instantiate(name, fmi2CoSimulation, instantiationToken, resourcePath, &cb, visible,
                                       loggingOn);
    if (fmu == NULL) free(host);
    return fmu;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage) {
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    if (logMessage != NULL)
        logMessage(env, fmi3Error, "logStatusError",
                   "fmi3InstantiateModelExchange: this FMU supports only Co-Simulation");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    if (logMessage != NULL)
        logMessage(env, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: this FMU supports only Co-Simulation");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    FmuInstance *fmu = instance;
    if (fmu == NULL) return;
    void *host = fmu->cb.componentEnvironment;
    fmi2FreeInstance(fmu);
    free(host);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    fmi2Status s = fmi2SetupExperiment(instance, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
    return (fmi3Status)(s > fmi2Warning ? s : fmi2EnterInitializationMode(instance));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    return (fmi3Status)fmi2ExitInitializationMode(instance);
}

fmi3Status fmi3Terminate(fmi3Instance instance) { return (fmi3Status)fmi2Terminate(instance); }
fmi3Status fmi3Reset(fmi3Instance instance) { return (fmi3Status)fmi2Reset(instance); }

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    FmuInstance *fmu = instance;
    fmi2Status s = fmi2DoStep(instance, currentCommunicationPoint, communicationStepSize,
                              noSetFMUStatePriorToCurrentPoint);
    if (fmu == NULL) return fmi3Error;
    if (eventHandlingNeeded != NULL) *eventHandlingNeeded = false;
    if (earlyReturn != NULL) *earlyReturn = false;
    if (terminateSimulation != NULL) *terminateSimulation = fmu->terminated != 0;
    if (lastSuccessfulTime != NULL) *lastSuccessfulTime = fmu->time;
    return (fmi3Status)s;
}

/* ---- variables --------------------------------------------------------------- */

/* Every variable of these FMUs is a scalar but the Binary ones (one value each). */
static int one_each(fmi3Instance instance, const char *fn, size_t nvr, size_t nValues) {
    if (nvr == nValues) return 1;
    if (instance != NULL)
        fmu_log(instance, fmi2Error, "%s: nValues = %zu, but %zu value references of scalar variables", fn,
                nValues, nvr);
    return 0;
}

/* The types the core stores as they are: Float64 = fmi2Real, Int32 = fmi2Integer, String. */
#define SAME_TYPE(T, core)                                                                                   \
    fmi3Status fmi3Get##T(fmi3Instance instance, FMI3_VR, fmi3##T values[], size_t nValues) {                 \
        if (!one_each(instance, "fmi3Get" #T, nValueReferences, nValues)) return fmi3Error;                   \
        return (fmi3Status)fmi2Get##core(instance, valueReferences, nValueReferences, values);                \
    }                                                                                                         \
    fmi3Status fmi3Set##T(fmi3Instance instance, FMI3_VR, const fmi3##T values[], size_t nValues) {           \
        if (!one_each(instance, "fmi3Set" #T, nValueReferences, nValues)) return fmi3Error;                   \
        return (fmi3Status)fmi2Set##core(instance, valueReferences, nValueReferences, values);                \
    }
SAME_TYPE(Float64, Real)
SAME_TYPE(Int32, Integer)
SAME_TYPE(String, String)
#undef SAME_TYPE

/* fmi3Boolean is a C bool, the core's an int: one value at a time. */
fmi3Status fmi3GetBoolean(fmi3Instance instance, FMI3_VR, fmi3Boolean values[], size_t nValues) {
    if (!one_each(instance, "fmi3GetBoolean", nValueReferences, nValues)) return fmi3Error;
    for (size_t i = 0; i < nValueReferences; i++) {
        fmi2Boolean b = fmi2False;
        fmi2Status s = fmi2GetBoolean(instance, &valueReferences[i], 1, &b);
        if (s > fmi2Warning) return (fmi3Status)s;
        values[i] = b != fmi2False;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, FMI3_VR, const fmi3Boolean values[], size_t nValues) {
    if (!one_each(instance, "fmi3SetBoolean", nValueReferences, nValues)) return fmi3Error;
    for (size_t i = 0; i < nValueReferences; i++) {
        fmi2Boolean b = values[i] ? fmi2True : fmi2False;
        fmi2Status s = fmi2SetBoolean(instance, &valueReferences[i], 1, &b);
        if (s > fmi2Warning) return (fmi3Status)s;
    }
    return fmi3OK;
}

fmi3Status fmi3GetBinary(fmi3Instance instance, FMI3_VR, size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    if (!one_each(instance, "fmi3GetBinary", nValueReferences, nValues)) return fmi3Error;
    return (fmi3Status)fmu_get_binary(instance, "fmi3GetBinary", valueReferences, nValueReferences, valueSizes,
                                      values);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, FMI3_VR, const size_t valueSizes[], const fmi3Binary values[],
                         size_t nValues) {
    if (!one_each(instance, "fmi3SetBinary", nValueReferences, nValues)) return fmi3Error;
    return (fmi3Status)fmu_set_binary(instance, "fmi3SetBinary", valueReferences, nValueReferences, valueSizes,
                                      values);
}

/* The FMI 3.0 types these FMUs have no variable of: any value reference is unknown. */
static fmi3Status no_such_type(fmi3Instance instance, const char *fn, FMI3_VR, const char *type) {
    if (nValueReferences == 0) return fmi3OK;
    if (instance != NULL)
        fmu_log(instance, fmi2Error, "%s: unknown value reference %u (this FMU has no %s variable)", fn,
                valueReferences != NULL ? valueReferences[0] : 0u, type);
    return fmi3Error;
}

#define NO_SUCH_TYPE(T)                                                                                  \
    fmi3Status fmi3Get##T(fmi3Instance instance, FMI3_VR, fmi3##T values[], size_t nValues) {             \
        (void)values, (void)nValues;                                                                      \
        return no_such_type(instance, "fmi3Get" #T, valueReferences, nValueReferences, #T);               \
    }                                                                                                     \
    fmi3Status fmi3Set##T(fmi3Instance instance, FMI3_VR, const fmi3##T values[], size_t nValues) {       \
        (void)values, (void)nValues;                                                                      \
        return no_such_type(instance, "fmi3Set" #T, valueReferences, nValueReferences, #T);               \
    }
NO_SUCH_TYPE(Float32)
NO_SUCH_TYPE(Int8)
NO_SUCH_TYPE(UInt8)
NO_SUCH_TYPE(Int16)
NO_SUCH_TYPE(UInt16)
NO_SUCH_TYPE(UInt32)
NO_SUCH_TYPE(Int64)
NO_SUCH_TYPE(UInt64)
#undef NO_SUCH_TYPE

fmi3Status fmi3GetClock(fmi3Instance instance, FMI3_VR, fmi3Clock values[]) {
    (void)values;
    return no_such_type(instance, "fmi3GetClock", valueReferences, nValueReferences, "Clock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, FMI3_VR, const fmi3Clock values[]) {
    (void)values;
    return no_such_type(instance, "fmi3SetClock", valueReferences, nValueReferences, "Clock");
}

/* ---- FMU state: the core's ------------------------------------------------------ */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    return (fmi3Status)fmi2GetFMUstate(instance, FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    return (fmi3Status)fmi2SetFMUstate(instance, FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    return (fmi3Status)fmi2FreeFMUstate(instance, FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    return (fmi3Status)fmi2SerializedFMUstateSize(instance, FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    return (fmi3Status)fmi2SerializeFMUstate(instance, FMUState, (fmi2Byte *)serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    return (fmi3Status)fmi2DeSerializeFMUstate(instance, (const fmi2Byte *)serializedState, size, FMUState);
}

/* ---- what these FMUs do not provide (the model description says so) ----------- */

#define NO_EVENTS "Co-Simulation without event mode or clocks (hasEventMode=false)"
#define ME_ONLY "a Model Exchange function, and this FMU supports only Co-Simulation"

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { return refuse(instance, "fmi3EnterEventMode", NO_EVENTS); }
fmi3Status fmi3EnterStepMode(fmi3Instance instance) { return refuse(instance, "fmi3EnterStepMode", NO_EVENTS); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return refuse(instance, "fmi3EvaluateDiscreteStates", NO_EVENTS);
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate, (void)terminateSimulation, (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged, (void)nextEventTimeDefined, (void)nextEventTime;
    return refuse(instance, "fmi3UpdateDiscreteStates", NO_EVENTS);
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    return refuse(instance, "fmi3EnterConfigurationMode", "this FMU has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    return refuse(instance, "fmi3ExitConfigurationMode", "this FMU has no structural parameters");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, FMI3_VR, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences, (void)nValueReferences, (void)intervals, (void)qualifiers;
    return refuse(instance, "fmi3GetIntervalDecimal", NO_EVENTS);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, FMI3_VR, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions, (void)qualifiers;
    return refuse(instance, "fmi3GetIntervalFraction", NO_EVENTS);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, FMI3_VR, fmi3Float64 shifts[]) {
    (void)valueReferences, (void)nValueReferences, (void)shifts;
    return refuse(instance, "fmi3GetShiftDecimal", NO_EVENTS);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, FMI3_VR, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    return refuse(instance, "fmi3GetShiftFraction", NO_EVENTS);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, FMI3_VR, const fmi3Float64 intervals[]) {
    (void)valueReferences, (void)nValueReferences, (void)intervals;
    return refuse(instance, "fmi3SetIntervalDecimal", NO_EVENTS);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, FMI3_VR, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    return refuse(instance, "fmi3SetIntervalFraction", NO_EVENTS);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, FMI3_VR, const fmi3Float64 shifts[]) {
    (void)valueReferences, (void)nValueReferences, (void)shifts;
    return refuse(instance, "fmi3SetShiftDecimal", NO_EVENTS);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, FMI3_VR, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    return refuse(instance, "fmi3SetShiftFraction", NO_EVENTS);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference, (void)activationTime;
    return refuse(instance, "fmi3ActivateModelPartition", "Scheduled Execution is not provided");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference, (void)nDependencies;
    return refuse(instance, "fmi3GetNumberOfVariableDependencies", "providesPerElementDependencies=false");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents;
    (void)dependencyKinds, (void)nDependencies;
    return refuse(instance, "fmi3GetVariableDependencies", "providesPerElementDependencies=false");
}

#define NO_DERIVATIVE(name, flag)                                                                          \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,          \
                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, \
                    fmi3Float64 sensitivity[], size_t nSensitivity) {                                      \
        (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed;             \
        (void)sensitivity, (void)nSensitivity;                                                             \
        return refuse(instance, #name, flag);                                                              \
    }
NO_DERIVATIVE(fmi3GetDirectionalDerivative, "providesDirectionalDerivatives=false")
NO_DERIVATIVE(fmi3GetAdjointDerivative, "providesAdjointDerivatives=false")
#undef NO_DERIVATIVE

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, FMI3_VR, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    (void)valueReferences, (void)nValueReferences, (void)orders, (void)values, (void)nValues;
    return refuse(instance, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=0");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    return refuse(instance, "fmi3EnterContinuousTimeMode", ME_ONLY);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    return refuse(instance, "fmi3CompletedIntegratorStep", ME_ONLY);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    (void)time;
    return refuse(instance, "fmi3SetTime", ME_ONLY);
}

#define NO_STATES(name, ctype)                                                         \
    fmi3Status name(fmi3Instance instance, ctype values[], size_t n) {                 \
        (void)values, (void)n;                                                         \
        return refuse(instance, #name, ME_ONLY);                                       \
    }
NO_STATES(fmi3SetContinuousStates, const fmi3Float64)
NO_STATES(fmi3GetContinuousStateDerivatives, fmi3Float64)
NO_STATES(fmi3GetEventIndicators, fmi3Float64)
NO_STATES(fmi3GetContinuousStates, fmi3Float64)
NO_STATES(fmi3GetNominalsOfContinuousStates, fmi3Float64)
#undef NO_STATES

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    (void)nEventIndicators;
    return refuse(instance, "fmi3GetNumberOfEventIndicators", ME_ONLY);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    (void)nContinuousStates;
    return refuse(instance, "fmi3GetNumberOfContinuousStates", ME_ONLY);
}
