/* The FMI calls of me_host.c behind one set of functions, for FMI 2.0 (the default) or FMI 3.0
 * (compiled with -DME_HOST_FMI3): the host's integrator and event handling call only these, so one
 * loop serves both versions. What differs is here: the header, the binary's folder, the
 * instantiation (FMI 3.0 takes the resources folder as a path, not a URI), the initialisation
 * (fmi2SetupExperiment, or the start time in fmi3EnterInitializationMode), the event iteration's
 * out-arguments (fmi2EventInfo, or fmi3UpdateDiscreteStates's), the derivatives' name and the
 * number of values fmi3GetFloat64 and the others take.
 *
 * Every function returns the FMI status as an int (0: OK); FMI_NAME("SetTime") is the call's
 * name in the version compiled, for the host's messages. */
#ifndef ME_HOST_FMI_H
#define ME_HOST_FMI_H

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>

#ifdef ME_HOST_FMI3
#include "fmi3Functions.h"
#define FMI_NAME(call) "fmi3" call
#define FMI_DERIVATIVES "fmi3GetContinuousStateDerivatives"
#define FMI_UPDATE "fmi3UpdateDiscreteStates"
#define FMI_PLATFORM "x86_64-linux"
#define FMI_REAL "Float64"
#define FMI_INTEGER "Int32"
typedef fmi3ValueReference ValueRef;
typedef fmi3Int32 Int;
#define FMI_TYPES(T2, T3) T3
#define FMI_COUNT(n) , n /* fmi3GetFloat64 and the others: the number of values after the values */
#else
#include "fmi2Functions.h"
#define FMI_NAME(call) "fmi2" call
#define FMI_DERIVATIVES "fmi2GetDerivatives"
#define FMI_UPDATE "fmi2NewDiscreteStates"
#define FMI_PLATFORM "linux64"
#define FMI_REAL "Real"
#define FMI_INTEGER "Integer"
typedef fmi2ValueReference ValueRef;
typedef fmi2Integer Int;
#define FMI_TYPES(T2, T3) T2
#define FMI_COUNT(n)
#endif

/* A function pointer of the version compiled: FMI_TYPE(SetTime) is fmi2SetTimeTYPE or fmi3SetTimeTYPE. */
#define FMI_TYPE(call) FMI_TYPES(fmi2##call##TYPE, fmi3##call##TYPE)

typedef struct Fmu {
    void *library;
    FMI_TYPES(fmi2Component, fmi3Instance) c;
    FMI_TYPES(fmi2InstantiateTYPE, fmi3InstantiateModelExchangeTYPE) *instantiate;
    FMI_TYPE(FreeInstance) *free_instance;
#ifndef ME_HOST_FMI3
    fmi2SetupExperimentTYPE *setup_experiment;
#endif
    FMI_TYPE(EnterInitializationMode) *enter_initialization;
    FMI_TYPE(ExitInitializationMode) *exit_initialization;
    FMI_TYPE(Terminate) *terminate;
    FMI_TYPES(fmi2GetRealTYPE, fmi3GetFloat64TYPE) *get_real;
    FMI_TYPES(fmi2GetIntegerTYPE, fmi3GetInt32TYPE) *get_integer;
    FMI_TYPES(fmi2SetRealTYPE, fmi3SetFloat64TYPE) *set_real;
    FMI_TYPES(fmi2SetIntegerTYPE, fmi3SetInt32TYPE) *set_integer;
    FMI_TYPE(EnterEventMode) *enter_event_mode;
    FMI_TYPES(fmi2NewDiscreteStatesTYPE, fmi3UpdateDiscreteStatesTYPE) *update_discrete_states;
    FMI_TYPE(EnterContinuousTimeMode) *enter_continuous_mode;
    FMI_TYPE(CompletedIntegratorStep) *completed_step;
    FMI_TYPE(SetTime) *set_time;
    FMI_TYPE(SetContinuousStates) *set_states;
    FMI_TYPE(GetContinuousStates) *get_states;
    FMI_TYPES(fmi2GetDerivativesTYPE, fmi3GetContinuousStateDerivativesTYPE) *get_derivatives;
    FMI_TYPE(GetEventIndicators) *get_indicators;
} Fmu;

static void *fmu_symbol(void *library, const char *name)
{
    void *p = dlsym(library, name);
    if (p == NULL) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(1);
    }
    return p;
}

#define FMU_BIND(field, call) *(void **)&f->field = fmu_symbol(f->library, FMI_NAME(call))

static void fmu_bind(Fmu *f)
{
#ifdef ME_HOST_FMI3
    FMU_BIND(instantiate, "InstantiateModelExchange");
    FMU_BIND(get_real, "GetFloat64");
    FMU_BIND(get_integer, "GetInt32");
    FMU_BIND(set_real, "SetFloat64");
    FMU_BIND(set_integer, "SetInt32");
    FMU_BIND(get_derivatives, "GetContinuousStateDerivatives");
#else
    FMU_BIND(instantiate, "Instantiate");
    FMU_BIND(setup_experiment, "SetupExperiment");
    FMU_BIND(get_real, "GetReal");
    FMU_BIND(get_integer, "GetInteger");
    FMU_BIND(set_real, "SetReal");
    FMU_BIND(set_integer, "SetInteger");
    FMU_BIND(get_derivatives, "GetDerivatives");
#endif
    FMU_BIND(update_discrete_states, FMI_TYPES("NewDiscreteStates", "UpdateDiscreteStates"));
    FMU_BIND(free_instance, "FreeInstance");
    FMU_BIND(enter_initialization, "EnterInitializationMode");
    FMU_BIND(exit_initialization, "ExitInitializationMode");
    FMU_BIND(terminate, "Terminate");
    FMU_BIND(enter_event_mode, "EnterEventMode");
    FMU_BIND(enter_continuous_mode, "EnterContinuousTimeMode");
    FMU_BIND(completed_step, "CompletedIntegratorStep");
    FMU_BIND(set_time, "SetTime");
    FMU_BIND(set_states, "SetContinuousStates");
    FMU_BIND(get_states, "GetContinuousStates");
    FMU_BIND(get_indicators, "GetEventIndicators");
}

#ifdef ME_HOST_FMI3
static void fmu_logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    fprintf(stderr, "[%d %s] %s\n", (int)status, category, message);
}
#else
static void fmu_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                       fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)status, category, message);
}

static const fmi2CallbackFunctions fmu_callbacks = {fmu_logger, calloc, free, NULL, NULL};
#endif

/* dlopen DIR/binaries/<platform>/MODEL.so, bind the functions, instantiate for Model Exchange
 * with TOKEN (FMI 2.0's GUID); 0 (said on stderr) if any of it fails. */
static int fmu_open(Fmu *f, const char *dir, const char *model, const char *token)
{
    char path[4096], resources[4096];
    snprintf(path, sizeof path, "%s/binaries/" FMI_PLATFORM "/%s.so", dir, model);
    f->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (f->library == NULL) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        return 0;
    }
    fmu_bind(f);
#ifdef ME_HOST_FMI3
    snprintf(resources, sizeof resources, "%s/resources/", dir);
    f->c = f->instantiate(model, token, resources, fmi3False, fmi3False, NULL, fmu_logger);
#else
    snprintf(resources, sizeof resources, "file://%s/resources", dir);
    f->c = f->instantiate(model, fmi2ModelExchange, token, resources, &fmu_callbacks, fmi2False, fmi2False);
#endif
    if (f->c == NULL) {
        fprintf(stderr, FMI_NAME("Instantiate") " %s (Model Exchange) failed\n", model);
        return 0;
    }
    return 1;
}

static void fmu_close(Fmu *f)
{
    f->free_instance(f->c);
    dlclose(f->library);
}

/* Into initialisation mode at t = 0 (FMI 2.0: fmi2SetupExperiment first). */
static int fmu_enter_initialization(Fmu *f)
{
#ifdef ME_HOST_FMI3
    return (int)f->enter_initialization(f->c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
#else
    int status = (int)f->setup_experiment(f->c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    return status != 0 ? status : (int)f->enter_initialization(f->c);
#endif
}

/* One call of the event iteration: whether another is needed, whether the FMU asks to terminate,
 * its next time event. */
static int fmu_update_discrete_states(Fmu *f, int *needed, int *terminate, int *next_defined, double *next)
{
#ifdef ME_HOST_FMI3
    fmi3Boolean update = fmi3False, stop = fmi3False, nominals = fmi3False, values = fmi3False,
                defined = fmi3False;
    int status = (int)f->update_discrete_states(f->c, &update, &stop, &nominals, &values, &defined, next);
    *needed = update, *terminate = stop, *next_defined = defined;
#else
    fmi2EventInfo info;
    int status = (int)f->update_discrete_states(f->c, &info);
    *needed = info.newDiscreteStatesNeeded, *terminate = info.terminateSimulation;
    *next_defined = info.nextEventTimeDefined, *next = info.nextEventTime;
#endif
    return status;
}

static int fmu_completed_step(Fmu *f, int *enter_event, int *terminate)
{
    FMI_TYPES(fmi2Boolean, fmi3Boolean) enter = 0, stop = 0;
    int status = (int)f->completed_step(f->c, 1, &enter, &stop);
    *enter_event = enter, *terminate = stop;
    return status;
}

static int fmu_get_reals(Fmu *f, const ValueRef vr[], size_t n, double values[])
{
    return (int)f->get_real(f->c, vr, n, values FMI_COUNT(n));
}

static int fmu_set_reals(Fmu *f, const ValueRef vr[], size_t n, const double values[])
{
    return (int)f->set_real(f->c, vr, n, values FMI_COUNT(n));
}

static int fmu_get_integers(Fmu *f, const ValueRef vr[], size_t n, Int values[])
{
    return (int)f->get_integer(f->c, vr, n, values FMI_COUNT(n));
}

static int fmu_set_integers(Fmu *f, const ValueRef vr[], size_t n, const Int values[])
{
    return (int)f->set_integer(f->c, vr, n, values FMI_COUNT(n));
}

#endif
