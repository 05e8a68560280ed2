/* The FMI 2.0 ABI of the native FMUs: each fmi2* function translates its types to the
 * version-neutral core (fmu_core.h) and back, and does nothing else. Built with
 * FMI2_FUNCTION_PREFIX defined, every function carries that prefix (fmi2Functions.h renames
 * them), so the sources of two FMUs link into one binary (with fmu_namespace.h for the rest).
 */
#include <stdarg.h>
#include <stddef.h>

#include "fmi2Functions.h"
#include "fmu_core.h"

/* Some copies of fmi2Functions.h (fmpy's among them) drop the prefix; the standard's honours it.
 * Either way the functions below are named through fmi2FullName, so define it as the standard does. */
#ifdef FMI2_FUNCTION_PREFIX
#undef fmi2FullName
#define FMU_ABI_PASTE(a, b) a##b
#define FMU_ABI_NAME(a, b) FMU_ABI_PASTE(a, b)
#define fmi2FullName(name) FMU_ABI_NAME(FMI2_FUNCTION_PREFIX, name)
#endif

#define INST(c) ((FmuInstance *)(c))

/* ---- logging and instances ----------------------------------------------------------------------- */

static void sink(const FmuInstance *inst, FmuStatus status, const char *category, const char *message)
{
    fmi2CallbackLogger logger = (fmi2CallbackLogger)inst->host.logger;
    logger((fmi2ComponentEnvironment)inst->host.environment, inst->name, (fmi2Status)status, category, message);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    FmuHost host;
    (void)visible;
    host.logger = functions != NULL ? (void *)functions->logger : NULL;
    host.sink = host.logger != NULL ? sink : NULL;
    host.environment = functions != NULL ? functions->componentEnvironment : NULL;
    host.logging_on = loggingOn ? 1 : 0;
    return fmu_instance_new(instanceName, fmuType == fmi2ModelExchange ? FMU_MODEL_EXCHANGE : FMU_CO_SIMULATION,
                            fmuGUID, fmuResourceLocation, &host, "fmi2Instantiate");
}

void fmi2FreeInstance(fmi2Component c)
{
    fmu_instance_free(INST(c));
}

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    if (c == NULL) {
        return fmi2Error;
    }
    return (fmi2Status)fmu_set_debug_logging(INST(c), loggingOn, nCategories, categories, "fmi2SetDebugLogging");
}

/* ---- modes --------------------------------------------------------------------------------------- */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (c == NULL) {
        return fmi2Error;
    }
    return (fmi2Status)fmu_setup_experiment(INST(c), startTime, "fmi2SetupExperiment");
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_enter_initialisation(INST(c), "fmi2EnterInitializationMode");
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_exit_initialisation(INST(c), "fmi2ExitInitializationMode");
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_terminate(INST(c));
}

fmi2Status fmi2Reset(fmi2Component c)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_reset(INST(c), "fmi2Reset");
}

/* ---- get and set --------------------------------------------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    size_t i;
    if (c == NULL || fmu_begin_get(INST(c), vr, nvr, FMU_REAL, value, "fmi2GetReal") != FMU_STATUS_OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        value[i] = fmu_real(INST(c), vr[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    size_t i;
    if (c == NULL || fmu_begin_get(INST(c), vr, nvr, FMU_INTEGER, value, "fmi2GetInteger") != FMU_STATUS_OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        value[i] = fmu_int(INST(c), vr[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    size_t i;
    if (c == NULL || fmu_begin_get(INST(c), vr, nvr, FMU_BOOLEAN, value, "fmi2GetBoolean") != FMU_STATUS_OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        value[i] = fmu_int(INST(c), vr[i]) ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    size_t i;
    if (c == NULL || fmu_begin_get(INST(c), vr, nvr, FMU_STRING, value, "fmi2GetString") != FMU_STATUS_OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        value[i] = fmu_string(INST(c), vr[i]);
    }
    return fmi2OK;
}

/* Value by value; a refused one stops there with fmi2Error (the earlier ones stay set). */
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    size_t i;
    if (c == NULL || fmu_begin_set(INST(c), vr, nvr, value, "fmi2SetReal") != FMU_STATUS_OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v = fmu_settable(INST(c), vr[i], FMU_REAL, "fmi2SetReal");
        if (v == NULL) {
            return fmi2Error;
        }
        fmu_put_real(INST(c), v, value[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    size_t i;
    if (c == NULL || fmu_begin_set(INST(c), vr, nvr, value, "fmi2SetInteger") != FMU_STATUS_OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v = fmu_settable(INST(c), vr[i], FMU_INTEGER, "fmi2SetInteger");
        if (v == NULL || fmu_put_int(INST(c), v, value[i], "fmi2SetInteger") != FMU_STATUS_OK) {
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    size_t i;
    if (c == NULL || fmu_begin_set(INST(c), vr, nvr, value, "fmi2SetBoolean") != FMU_STATUS_OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v = fmu_settable(INST(c), vr[i], FMU_BOOLEAN, "fmi2SetBoolean");
        if (v == NULL || fmu_put_int(INST(c), v, value[i] ? 1 : 0, "fmi2SetBoolean") != FMU_STATUS_OK) {
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    size_t i;
    if (c == NULL || fmu_begin_set(INST(c), vr, nvr, value, "fmi2SetString") != FMU_STATUS_OK) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v = fmu_settable(INST(c), vr[i], FMU_STRING, "fmi2SetString");
        if (v == NULL || fmu_put_string(INST(c), v, value[i], "fmi2SetString") != FMU_STATUS_OK) {
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* ---- FMU state ----------------------------------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_state_get(INST(c), FMUstate, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_state_set(INST(c), FMUstate, "fmi2SetFMUstate");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_state_free(INST(c), FMUstate, "fmi2FreeFMUstate");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    return c == NULL ? fmi2Error
                     : (fmi2Status)fmu_state_size(INST(c), FMUstate, size, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    return c == NULL ? fmi2Error
                     : (fmi2Status)fmu_state_serialize(INST(c), FMUstate, (unsigned char *)serializedState, size,
                                                       "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    return c == NULL ? fmi2Error
                     : (fmi2Status)fmu_state_deserialize(INST(c), (const unsigned char *)serializedState, size,
                                                         FMUstate, "fmi2DeSerializeFMUstate");
}

/* ---- co-simulation ------------------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) {
        return fmi2Error;
    }
    return (fmi2Status)fmu_do_step(INST(c), currentCommunicationPoint, communicationStepSize, "fmi2DoStep");
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_ERROR, "fmi2CancelStep",
                                "steps are never asynchronous here: nothing to cancel");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_ERROR, "fmi2SetRealInputDerivatives",
                                "not supported (canInterpolateInputs is false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_ERROR, "fmi2GetRealOutputDerivatives",
                                "not supported (maxOutputDerivativeOrder is 0)");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_ERROR, "fmi2GetDirectionalDerivative",
                                "not supported (providesDirectionalDerivative is false)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_DISCARD, "fmi2GetStatus",
                                "no asynchronous step: no status to report");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    if (c == NULL || value == NULL) {
        return fmi2Error;
    }
    if (s == fmi2LastSuccessfulTime) {
        *value = INST(c)->last_time;
        return fmi2OK;
    }
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_DISCARD, "fmi2GetRealStatus",
                                "status kind %d has no real value here", (int)s);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)value;
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_DISCARD, "fmi2GetIntegerStatus",
                                "status kind %d has no integer value", (int)s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    if (c == NULL || value == NULL) {
        return fmi2Error;
    }
    if (s == fmi2Terminated) {
        *value = fmi2False;  /* the FMU never asks to end the simulation */
        return fmi2OK;
    }
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_DISCARD, "fmi2GetBooleanStatus",
                                "status kind %d has no boolean value here", (int)s);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)value;
    return (fmi2Status)fmu_fail(INST(c), FMU_STATUS_DISCARD, "fmi2GetStringStatus",
                                "status kind %d has no string value", (int)s);
}

/* ---- Model Exchange ------------------------------------------------------------------------------ */

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_me_enter_event_mode(INST(c), "fmi2EnterEventMode");
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *fmi2eventInfo)
{
    FmuEventInfo info;
    fmi2Status status;
    if (c == NULL || fmi2eventInfo == NULL) {
        return fmi2Error;
    }
    status = (fmi2Status)fmu_me_new_discrete_states(INST(c), &info, "fmi2NewDiscreteStates");
    if (status == fmi2OK) {
        fmi2eventInfo->newDiscreteStatesNeeded = info.new_discrete_states_needed ? fmi2True : fmi2False;
        fmi2eventInfo->terminateSimulation = info.terminate ? fmi2True : fmi2False;
        fmi2eventInfo->nominalsOfContinuousStatesChanged = info.nominals_changed ? fmi2True : fmi2False;
        fmi2eventInfo->valuesOfContinuousStatesChanged = info.values_changed ? fmi2True : fmi2False;
        fmi2eventInfo->nextEventTimeDefined = info.next_event_defined ? fmi2True : fmi2False;
        fmi2eventInfo->nextEventTime = info.next_event_time;
    }
    return status;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_me_enter_continuous_mode(INST(c), "fmi2EnterContinuousTimeMode");
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    int enter = 0, terminate = 0;
    fmi2Status status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) {
        return fmi2Error;
    }
    status = (fmi2Status)fmu_me_completed_step(INST(c), &enter, &terminate, "fmi2CompletedIntegratorStep");
    if (enterEventMode != NULL) {
        *enterEventMode = enter ? fmi2True : fmi2False;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = terminate ? fmi2True : fmi2False;
    }
    return status;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_me_set_time(INST(c), time, "fmi2SetTime");
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_me_set_states(INST(c), x, nx, "fmi2SetContinuousStates");
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_me_derivatives(INST(c), derivatives, nx, "fmi2GetDerivatives");
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    return c == NULL ? fmi2Error
                     : (fmi2Status)fmu_me_event_indicators(INST(c), eventIndicators, ni, "fmi2GetEventIndicators");
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    return c == NULL ? fmi2Error : (fmi2Status)fmu_me_get_states(INST(c), x, nx, "fmi2GetContinuousStates");
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    return c == NULL ? fmi2Error
                     : (fmi2Status)fmu_me_nominals(INST(c), x_nominal, nx, "fmi2GetNominalsOfContinuousStates");
}
