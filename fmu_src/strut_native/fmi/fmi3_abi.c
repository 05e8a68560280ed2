/* The FMI 3.0 ABI of the native FMUs: each fmi3* function translates its types to the
 * version-neutral core (fmu_core.h) and back, as fmi2_abi.c does for FMI 2.0. Built with
 * FMI3_FUNCTION_PREFIX defined, every function carries that prefix (fmi3Functions.h renames them),
 * so the sources of two FMUs link into one binary (with fmu_namespace.h for the rest).
 *
 * The table's types map one to one: Real -> Float64, Integer -> Int32, Boolean -> Boolean,
 * String -> String, with the value references and names of FMI 2 (docs/interface.md). FMI 3
 * declares two kinds of variables FMI 2 has not, served here: the independent variable `time`
 * (value reference right after the continuous states' derivatives) and, for Model Exchange, one
 * Float64 per event indicator after it. Variables of the other FMI 3 types (Float32, Int8 ..
 * UInt64, Binary, Clock) do not exist: their get and set accept no value reference.
 */
#include <stddef.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_core.h"

#define INST(c) ((FmuInstance *)(c))
#define MAX_EVENT_INDICATORS 16u /* more than any binding has; checked where it is used */

/* ---- the variables FMI 3 adds: time and the event indicators ------------------------------------ */

static unsigned time_reference(const FmuInstance *inst)
{
    return (unsigned)(inst->table->count + 2 * FMU_CONTINUOUS_STATES);
}

static size_t indicator_count(void)
{
    return fmu_me_supported() ? FMU_EVENT_INDICATORS : 0;
}

/* Whether vr is one of the variables FMI 3 adds. */
static int fmi3_only(const FmuInstance *inst, unsigned vr)
{
    return vr >= time_reference(inst) && vr <= time_reference(inst) + indicator_count();
}

static double current_time(const FmuInstance *inst)
{
    if (inst->mode == MODE_INSTANTIATED || inst->mode == MODE_INITIALISATION) {
        return inst->start_time;
    }
    return inst->interface == FMU_MODEL_EXCHANGE ? inst->time : inst->last_time;
}

/* The time or an event indicator into *value; Error (logged) if it is not known yet. */
static FmuStatus fmi3_only_value(FmuInstance *inst, unsigned vr, double *value, const char *call)
{
    double z[MAX_EVENT_INDICATORS];
    size_t n = indicator_count();
    if (vr == time_reference(inst)) {
        *value = current_time(inst);
        return FMU_STATUS_OK;
    }
    if (n > MAX_EVENT_INDICATORS) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "%lu event indicators, more than this ABI holds (%u)",
                        (unsigned long)n, MAX_EVENT_INDICATORS);
    }
    if (inst->interface == FMU_MODEL_EXCHANGE && (M(inst->mode) & (M(MODE_EVENT) | M(MODE_CONTINUOUS)))) {
        if (fmu_me_event_indicators(inst, z, n, call) != FMU_STATUS_OK) {
            return FMU_STATUS_ERROR;
        }
    } else if (inst->model != NULL) {
        if (inst->binding->me_event_indicators(inst->model, current_time(inst), inst->values, z, inst->msg) !=
            MODEL_OK) {  /* the model's own states */
            return fmu_fail(inst, FMU_STATUS_ERROR, call, "event indicator %u: %s", vr, inst->msg);
        }
    } else {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "event indicator %u is known once the model is built", vr);
    }
    *value = z[vr - time_reference(inst) - 1u];
    return FMU_STATUS_OK;
}

/* ---- logging and instances ----------------------------------------------------------------------- */

/* FMI 3 messages are plain text: the core's, written for FMI 2's printf-style logger, have every
 * '%' doubled, and nothing else escaped. */
static void sink(const FmuInstance *inst, FmuStatus status, const char *category, const char *message)
{
    char plain[4 * NOTE_LEN + 512];
    size_t i, j;
    for (i = 0, j = 0; message[i] != '\0' && j + 1 < sizeof plain; i++, j++) {
        plain[j] = message[i];
        if (message[i] == '%' && message[i + 1] == '%') {
            i++;
        }
    }
    plain[j] = '\0';
    ((fmi3LogMessageCallback)(void (*)(void))inst->host.logger)(inst->host.environment, (fmi3Status)status,
                                                                 category, plain);
}

/* FMI 3 gives the resources as a path (with a trailing separator), FMI 2 as a URI. */
static fmi3Instance instantiate(fmi3String name, FmuInterface interface, fmi3String token, fmi3String resource_path,
                                fmi3Boolean logging_on, fmi3InstanceEnvironment environment,
                                fmi3LogMessageCallback logger, const char *call)
{
    FmuHost host;
    FmuInstance *inst;
    host.logger = (void *)(void (*)(void))logger;
    host.sink = logger != NULL ? sink : NULL;
    host.environment = environment;
    host.logging_on = logging_on ? 1 : 0;
    inst = fmu_instance_new(name, interface, token, NULL, &host, call);
    if (inst != NULL && resource_path != NULL && resource_path[0] != '\0') {
        inst->resource_dir = fmu_copy_string(resource_path);
        if (inst->resource_dir == NULL) {
            fmu_log(inst, FMU_STATUS_ERROR, "%s: out of memory", call);
            fmu_instance_free(inst);
            return NULL;
        }
    }
    return inst;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)visible;
    return instantiate(instanceName, FMU_MODEL_EXCHANGE, instantiationToken, resourcePath, loggingOn,
                       instanceEnvironment, logMessage, "fmi3InstantiateModelExchange");
}

/* No event mode (hasEventMode is false), no early return, no intermediate update: the step is one. */
fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    FmuInstance *inst;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    inst = instantiate(instanceName, FMU_CO_SIMULATION, instantiationToken, resourcePath, loggingOn,
                       instanceEnvironment, logMessage, "fmi3InstantiateCoSimulation");
    if (inst != NULL && eventModeUsed) {
        fmu_log(inst, FMU_STATUS_ERROR, "fmi3InstantiateCoSimulation: eventModeUsed is true, but %s has no event "
                "mode in co-simulation (hasEventMode is false)", inst->table->model_identifier);
        fmu_instance_free(inst);
        return NULL;
    }
    return inst;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    if (logMessage != NULL) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: this FMU offers Model Exchange and co-simulation only");
    }
    (void)instanceName;  /* no instance: the message cannot name it as the core's do */
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    fmu_instance_free(INST(instance));
}

const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    if (instance == NULL) {
        return fmi3Error;
    }
    return (fmi3Status)fmu_set_debug_logging(INST(instance), loggingOn, nCategories, categories,
                                             "fmi3SetDebugLogging");
}

/* ---- modes --------------------------------------------------------------------------------------- */

/* FMI 3 merges FMI 2's SetupExperiment into this call; the tolerance and the stop time are not used. */
fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    FmuStatus status;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (instance == NULL) {
        return fmi3Error;
    }
    status = fmu_setup_experiment(INST(instance), startTime, "fmi3EnterInitializationMode");
    if (status != FMU_STATUS_OK) {
        return (fmi3Status)status;
    }
    return (fmi3Status)fmu_enter_initialisation(INST(instance), "fmi3EnterInitializationMode");
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_exit_initialisation(INST(instance), "fmi3ExitInitializationMode");
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error : (fmi3Status)fmu_me_enter_event_mode(INST(instance), "fmi3EnterEventMode");
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error : (fmi3Status)fmu_terminate(INST(instance));
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error : (fmi3Status)fmu_reset(INST(instance), "fmi3Reset");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3EnterConfigurationMode",
                                "the FMU has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3ExitConfigurationMode",
                                "the FMU has no structural parameters");
}

/* ---- get and set of the table's types ------------------------------------------------------------ */

/* The checks every typed get and set makes first: an instance, the arrays, one value per reference. */
static int refused(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const void *values,
                   size_t n_values, const char *call)
{
    if (instance == NULL) {
        return 1;
    }
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        fmu_fail(INST(instance), FMU_STATUS_ERROR, call, "NULL value reference or value array");
        return 1;
    }
    if (n_values != nvr) {
        fmu_fail(INST(instance), FMU_STATUS_ERROR, call, "%lu values for %lu value references: every variable of "
                 "this FMU is a scalar", (unsigned long)n_values, (unsigned long)nvr);
        return 1;
    }
    return 0;
}

static int has_fmi3_only(const FmuInstance *inst, const fmi3ValueReference vr[], size_t nvr)
{
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (fmi3_only(inst, vr[i])) {
            return 1;
        }
    }
    return 0;
}

/* Value by value when the time or an event indicator is among them; the table's at once otherwise. */
fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues)
{
    FmuInstance *inst = INST(instance);
    size_t i;
    int one_by_one;
    if (refused(instance, vr, nvr, values, nValues, "fmi3GetFloat64")) {
        return fmi3Error;
    }
    one_by_one = has_fmi3_only(inst, vr, nvr);
    if (!one_by_one && fmu_begin_get(inst, vr, nvr, FMU_REAL, values, "fmi3GetFloat64") != FMU_STATUS_OK) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        if (one_by_one && fmi3_only(inst, vr[i])) {
            if (fmi3_only_value(inst, vr[i], &values[i], "fmi3GetFloat64") != FMU_STATUS_OK) {
                return fmi3Error;
            }
            continue;
        }
        if (one_by_one && fmu_begin_get(inst, &vr[i], 1, FMU_REAL, &values[i], "fmi3GetFloat64") != FMU_STATUS_OK) {
            return fmi3Error;
        }
        values[i] = fmu_real(inst, vr[i]);
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues)
{
    size_t i;
    if (refused(instance, vr, nvr, values, nValues, "fmi3GetInt32") ||
        fmu_begin_get(INST(instance), vr, nvr, FMU_INTEGER, values, "fmi3GetInt32") != FMU_STATUS_OK) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        values[i] = (fmi3Int32)fmu_int(INST(instance), vr[i]);
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues)
{
    size_t i;
    if (refused(instance, vr, nvr, values, nValues, "fmi3GetBoolean") ||
        fmu_begin_get(INST(instance), vr, nvr, FMU_BOOLEAN, values, "fmi3GetBoolean") != FMU_STATUS_OK) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        values[i] = fmu_int(INST(instance), vr[i]) ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3String values[],
                         size_t nValues)
{
    size_t i;
    if (refused(instance, vr, nvr, values, nValues, "fmi3GetString") ||
        fmu_begin_get(INST(instance), vr, nvr, FMU_STRING, values, "fmi3GetString") != FMU_STATUS_OK) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        values[i] = fmu_string(INST(instance), vr[i]);
    }
    return fmi3OK;
}

/* Value by value; a refused one stops there with fmi3Error (the earlier ones stay set). */
fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues)
{
    size_t i;
    if (refused(instance, vr, nvr, values, nValues, "fmi3SetFloat64") ||
        fmu_begin_set(INST(instance), vr, nvr, values, "fmi3SetFloat64") != FMU_STATUS_OK) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v;
        if (fmi3_only(INST(instance), vr[i])) {
            return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3SetFloat64", "value reference %u "
                                        "(the time or an event indicator) is the FMU's to compute, not to set", vr[i]);
        }
        v = fmu_settable(INST(instance), vr[i], FMU_REAL, "fmi3SetFloat64");
        if (v == NULL) {
            return fmi3Error;
        }
        fmu_put_real(INST(instance), v, values[i]);
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues)
{
    size_t i;
    if (refused(instance, vr, nvr, values, nValues, "fmi3SetInt32") ||
        fmu_begin_set(INST(instance), vr, nvr, values, "fmi3SetInt32") != FMU_STATUS_OK) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v = fmu_settable(INST(instance), vr[i], FMU_INTEGER, "fmi3SetInt32");
        if (v == NULL || fmu_put_int(INST(instance), v, (int)values[i], "fmi3SetInt32") != FMU_STATUS_OK) {
            return fmi3Error;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues)
{
    size_t i;
    if (refused(instance, vr, nvr, values, nValues, "fmi3SetBoolean") ||
        fmu_begin_set(INST(instance), vr, nvr, values, "fmi3SetBoolean") != FMU_STATUS_OK) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v = fmu_settable(INST(instance), vr[i], FMU_BOOLEAN, "fmi3SetBoolean");
        if (v == NULL || fmu_put_int(INST(instance), v, values[i] ? 1 : 0, "fmi3SetBoolean") != FMU_STATUS_OK) {
            return fmi3Error;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3String values[],
                         size_t nValues)
{
    size_t i;
    if (refused(instance, vr, nvr, values, nValues, "fmi3SetString") ||
        fmu_begin_set(INST(instance), vr, nvr, values, "fmi3SetString") != FMU_STATUS_OK) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v = fmu_settable(INST(instance), vr[i], FMU_STRING, "fmi3SetString");
        if (v == NULL || fmu_put_string(INST(instance), v, values[i], "fmi3SetString") != FMU_STATUS_OK) {
            return fmi3Error;
        }
    }
    return fmi3OK;
}

/* ---- the types the FMU has no variables of -------------------------------------------------------- */

/* OK for no value reference; else Error naming the first and what it is. */
static fmi3Status none_of_type(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const char *type,
                               const char *call)
{
    if (instance == NULL) {
        return fmi3Error;
    }
    if (nvr == 0) {
        return fmi3OK;
    }
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, call, "value reference %u is no %s: %s has no %s "
                                "variables (its types are Float64, Int32, Boolean and String)",
                                vr != NULL ? vr[0] : 0u, type, INST(instance)->table->model_identifier, type);
}

#define NONE_GET(Type, CType)                                                                                     \
    fmi3Status fmi3Get##Type(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, CType values[],    \
                             size_t nValues)                                                                      \
    {                                                                                                             \
        (void)values;                                                                                             \
        (void)nValues;                                                                                            \
        return none_of_type(instance, vr, nvr, #Type, "fmi3Get" #Type);                                           \
    }
#define NONE_SET(Type, CType)                                                                                     \
    fmi3Status fmi3Set##Type(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,                    \
                             const CType values[], size_t nValues)                                                \
    {                                                                                                             \
        (void)values;                                                                                             \
        (void)nValues;                                                                                            \
        return none_of_type(instance, vr, nvr, #Type, "fmi3Set" #Type);                                           \
    }

NONE_GET(Float32, fmi3Float32)
NONE_GET(Int8, fmi3Int8)
NONE_GET(UInt8, fmi3UInt8)
NONE_GET(Int16, fmi3Int16)
NONE_GET(UInt16, fmi3UInt16)
NONE_GET(UInt32, fmi3UInt32)
NONE_GET(Int64, fmi3Int64)
NONE_GET(UInt64, fmi3UInt64)
NONE_SET(Float32, fmi3Float32)
NONE_SET(Int8, fmi3Int8)
NONE_SET(UInt8, fmi3UInt8)
NONE_SET(Int16, fmi3Int16)
NONE_SET(UInt16, fmi3UInt16)
NONE_SET(UInt32, fmi3UInt32)
NONE_SET(Int64, fmi3Int64)
NONE_SET(UInt64, fmi3UInt64)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues)
{
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return none_of_type(instance, vr, nvr, "Binary", "fmi3GetBinary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return none_of_type(instance, vr, nvr, "Binary", "fmi3SetBinary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[])
{
    (void)values;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3GetClock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[])
{
    (void)values;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3SetClock");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{
    (void)intervals;
    (void)qualifiers;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3GetIntervalFraction");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[])
{
    (void)shifts;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3GetShiftDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3GetShiftFraction");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[])
{
    (void)intervals;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3SetIntervalDecimal");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3SetIntervalFraction");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[])
{
    (void)shifts;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3SetShiftDecimal");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    return none_of_type(instance, vr, nvr, "Clock", "fmi3SetShiftFraction");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)activationTime;
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3ActivateModelPartition",
                                "clock %u: the FMU has no clocks and no scheduled execution", clockReference);
}

/* ---- what the model description declares it does not provide ------------------------------------- */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)nDependencies;
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3GetNumberOfVariableDependencies",
                                "value reference %u: not supported (providesPerElementDependencies is false; the "
                                "model description lists the dependencies)", valueReference);
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3GetVariableDependencies",
                                "value reference %u: not supported (providesPerElementDependencies is false)",
                                dependent);
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3GetDirectionalDerivative",
                                "not supported (providesDirectionalDerivatives is false)");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3GetAdjointDerivative",
                                "not supported (providesAdjointDerivatives is false)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues)
{
    (void)vr;
    (void)nvr;
    (void)orders;
    (void)values;
    (void)nValues;
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3GetOutputDerivatives",
                                "not supported (maxOutputDerivativeOrder is 0)");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3EvaluateDiscreteStates",
                                "not supported (providesEvaluateDiscreteStates is false)");
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    return (fmi3Status)fmu_fail(INST(instance), FMU_STATUS_ERROR, "fmi3EnterStepMode",
                                "the co-simulation has no event mode (hasEventMode is false): initialisation "
                                "ends in step mode");
}

/* ---- FMU state ----------------------------------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return instance == NULL ? fmi3Error : (fmi3Status)fmu_state_get(INST(instance), FMUState, "fmi3GetFMUState");
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    return instance == NULL ? fmi3Error : (fmi3Status)fmu_state_set(INST(instance), FMUState, "fmi3SetFMUState");
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return instance == NULL ? fmi3Error : (fmi3Status)fmu_state_free(INST(instance), FMUState, "fmi3FreeFMUState");
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_state_size(INST(instance), FMUState, size, "fmi3SerializedFMUStateSize");
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_state_serialize(INST(instance), FMUState, serializedState, size,
                                                              "fmi3SerializeFMUState");
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_state_deserialize(INST(instance), serializedState, size, FMUState,
                                                                "fmi3DeserializeFMUState");
}

/* ---- co-simulation ------------------------------------------------------------------------------- */

/* A refused step (Discard) keeps the state at currentCommunicationPoint: lastSuccessfulTime says so. */
fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    fmi3Status status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (instance == NULL) {
        return fmi3Error;
    }
    status = (fmi3Status)fmu_do_step(INST(instance), currentCommunicationPoint, communicationStepSize, "fmi3DoStep");
    if (eventHandlingNeeded != NULL) {
        *eventHandlingNeeded = fmi3False;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = fmi3False;  /* a discarded step can be retried: the state is kept */
    }
    if (earlyReturn != NULL) {
        *earlyReturn = fmi3False;
    }
    if (lastSuccessfulTime != NULL) {
        *lastSuccessfulTime = INST(instance)->last_time;
    }
    return status;
}

/* ---- Model Exchange ------------------------------------------------------------------------------ */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    FmuEventInfo info;
    fmi3Status status;
    if (instance == NULL || discreteStatesNeedUpdate == NULL || terminateSimulation == NULL ||
        nominalsOfContinuousStatesChanged == NULL || valuesOfContinuousStatesChanged == NULL ||
        nextEventTimeDefined == NULL || nextEventTime == NULL) {
        return fmi3Error;
    }
    status = (fmi3Status)fmu_me_new_discrete_states(INST(instance), &info, "fmi3UpdateDiscreteStates");
    if (status == fmi3OK) {
        *discreteStatesNeedUpdate = info.new_discrete_states_needed ? fmi3True : fmi3False;
        *terminateSimulation = info.terminate ? fmi3True : fmi3False;
        *nominalsOfContinuousStatesChanged = info.nominals_changed ? fmi3True : fmi3False;
        *valuesOfContinuousStatesChanged = info.values_changed ? fmi3True : fmi3False;
        *nextEventTimeDefined = info.next_event_defined ? fmi3True : fmi3False;
        *nextEventTime = info.next_event_time;
    }
    return status;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_me_enter_continuous_mode(INST(instance), "fmi3EnterContinuousTimeMode");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    int enter = 0, terminate = 0;
    fmi3Status status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (instance == NULL) {
        return fmi3Error;
    }
    status = (fmi3Status)fmu_me_completed_step(INST(instance), &enter, &terminate, "fmi3CompletedIntegratorStep");
    if (enterEventMode != NULL) {
        *enterEventMode = enter ? fmi3True : fmi3False;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = terminate ? fmi3True : fmi3False;
    }
    return status;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    return instance == NULL ? fmi3Error : (fmi3Status)fmu_me_set_time(INST(instance), time, "fmi3SetTime");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_me_set_states(INST(instance), continuousStates, nContinuousStates,
                                                            "fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_me_derivatives(INST(instance), derivatives, nContinuousStates,
                                                             "fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_me_event_indicators(INST(instance), eventIndicators, nEventIndicators,
                                                                  "fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_me_get_states(INST(instance), continuousStates, nContinuousStates,
                                                            "fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates)
{
    return instance == NULL ? fmi3Error
                            : (fmi3Status)fmu_me_nominals(INST(instance), nominals, nContinuousStates,
                                                          "fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    if (instance == NULL || nEventIndicators == NULL) {
        return fmi3Error;
    }
    *nEventIndicators = indicator_count();
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    if (instance == NULL || nContinuousStates == NULL) {
        return fmi3Error;
    }
    *nContinuousStates = fmu_me_supported() ? FMU_CONTINUOUS_STATES : 0;
    return fmi3OK;
}
