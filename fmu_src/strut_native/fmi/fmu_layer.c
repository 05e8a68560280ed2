/* The generic FMI 2.0 co-simulation layer (see fmu_layer.h): the native twin of
 * fmu_src/strut_fmi/runtime.py.
 *
 * Errors:
 *  - invalid parameters: fmi2Error at fmi2ExitInitializationMode with a message naming the
 *    parameter and its value; every later fmi2DoStep is refused with fmi2Error;
 *  - a step the physics refuses (a non-finite input, the stroke, bottoming, the gas range):
 *    fmi2Discard, the model stays at the last good communication point, outputs stay readable;
 *  - calls in the wrong mode, on the wrong type or an unknown value reference: fmi2Error;
 *  - outputs that cannot be evaluated at the current inputs hold their last valid values, with a
 *    warning (once per distinct reason).
 * Log messages are printf formats for the host: every '%' in them is doubled, no arguments.
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_layer.h"

#define FMU_STATE_MAGIC 0x53464d55u /* "SFMU" */
#define FMU_STATE_VERSION 1u
#define SERIAL_MAGIC 0x53464d53u    /* "SFMS" */
#define SERIAL_VERSION 1u
#define NOTE_LEN (MODEL_MSG_LEN + 128) /* a model message with a prefix */

typedef enum { MODE_INSTANTIATED = 0, MODE_INITIALISATION, MODE_STEP, MODE_TERMINATED, MODE_ERROR } Mode;

static const char *const MODE_NAMES[] = {"instantiated", "initialisation mode", "step mode", "terminated",
                                         "error (initialisation failed)"};

typedef struct Instance {
    const FmuVariableTable *table;
    const FmuModel *binding;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment environment;
    int logging_on;                /* fmi2OK messages too (there are none yet) */
    unsigned categories;           /* bit i: CATEGORIES[i] is logged */
    char *name;
    char *resource_dir;
    Mode mode;
    double start_time;
    double last_time;              /* end of the last successful step */
    unsigned char *values;         /* the binding's values struct */
    unsigned char *scratch;        /* outputs being evaluated */
    unsigned char *explicitly_set; /* by row */
    unsigned char *fresh;          /* by row: inputs set since the last step */
    size_t *outputs;               /* the rows of the outputs */
    size_t output_count;
    void *model;
    int parameters_changed;        /* before initialisation: the model lags the parameters */
    int outputs_stale;
    char failure[NOTE_LEN];        /* why initialisation failed ("" if it did not) */
    char reported[NOTE_LEN];       /* the last output problem warned about */
    char msg[MODEL_MSG_LEN];
} Instance;

/* A saved FMU state: everything that evolves. */
typedef struct FmuState {
    unsigned magic;
    const FmuVariableTable *table;
    Mode mode;
    double start_time, last_time;
    unsigned char *values;         /* string members point into `strings` */
    char **strings;                /* by row, owned (NULL for other types) */
    unsigned char *explicitly_set;
    unsigned char *fresh;
    int has_model;
    unsigned char *model_state;
    char failure[NOTE_LEN];
} FmuState;

/* ---- small helpers ----------------------------------------------------------------------------- */

static char *copy_string(const char *text)
{
    size_t n;
    char *copy;
    if (text == NULL) {
        text = "";
    }
    n = strlen(text) + 1;
    copy = malloc(n);
    if (copy != NULL) {
        memcpy(copy, text, n);
    }
    return copy;
}

const FmuVariable *fmu_variable(const FmuVariableTable *table, const char *name)
{
    size_t row = fmu_row(table, name);
    return row == (size_t)-1 ? NULL : &table->variables[row];
}

size_t fmu_row(const FmuVariableTable *table, const char *name)
{
    size_t i;
    for (i = 0; i < table->count; i++) {
        if (strcmp(table->variables[i].name, name) == 0) {
            return i;
        }
    }
    return (size_t)-1;
}

static double *real_at(unsigned char *values, const FmuVariable *v)
{
    return (double *)(void *)(values + v->offset);
}

static int *int_at(unsigned char *values, const FmuVariable *v)
{
    return (int *)(void *)(values + v->offset);
}

static const char **string_at(unsigned char *values, const FmuVariable *v)
{
    return (const char **)(void *)(values + v->offset);
}

static const char *type_name(FmuType type)
{
    static const char *const names[] = {"Real", "Integer", "Boolean", "String"};
    return names[type];
}

/* ---- logging ------------------------------------------------------------------------------------- */

/* The LogCategories of modelDescription.xml (cosim/fmu/model_description.py), in this order. */
static const char *const CATEGORIES[] = {"logStatusWarning", "logStatusDiscard", "logStatusError",
                                         "logStatusFatal", "logAll"};
#define CATEGORY_COUNT 5u
#define ALL_CATEGORIES ((1u << CATEGORY_COUNT) - 1u)

static unsigned category_of(fmi2Status status)
{
    switch (status) {
    case fmi2Warning: return 0;
    case fmi2Discard: return 1;
    case fmi2Error: return 2;
    case fmi2Fatal: return 3;
    default: return 4;
    }
}

/* Sends "<model> '<instance>': <message>" with every '%' doubled (the host formats it). */
static void log_message(const Instance *inst, fmi2Status status, const char *format, ...)
{
    char text[2 * NOTE_LEN + 256], escaped[4 * NOTE_LEN + 512];
    size_t i, j, n;
    va_list args;
    unsigned category = category_of(status);
    if (inst == NULL || inst->logger == NULL || (status == fmi2OK && !inst->logging_on) ||
        !(inst->categories & (1u << category))) {
        return;
    }
    n = (size_t)snprintf(text, sizeof text, "%s '%s': ", inst->table->model_identifier, inst->name);
    if (n >= sizeof text) {
        n = sizeof text - 1;
    }
    va_start(args, format);
    vsnprintf(text + n, sizeof text - n, format, args);
    va_end(args);
    for (i = 0, j = 0; text[i] != '\0' && j + 2 < sizeof escaped; i++) {
        escaped[j++] = text[i];
        if (text[i] == '%') {
            escaped[j++] = '%';
        }
    }
    escaped[j] = '\0';
    inst->logger(inst->environment, inst->name, status, CATEGORIES[category], escaped);
}

static fmi2Status fail(const Instance *inst, fmi2Status status, const char *call, const char *format, ...)
{
    char text[2 * NOTE_LEN];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    log_message(inst, status, "%s: %s", call, text);
    return status;
}

/* fmi2Error unless the instance is in one of the allowed modes (a bit mask of 1 << Mode). */
static int mode_refused(const Instance *inst, unsigned allowed, const char *call)
{
    if (allowed & (1u << inst->mode)) {
        return 0;
    }
    log_message(inst, fmi2Error, "%s is not allowed in %s", call, MODE_NAMES[inst->mode]);
    return 1;
}

#define ANY_MODE 0x1fu
#define M(mode) (1u << (mode))

/* ---- values -------------------------------------------------------------------------------------- */

static void free_owned_strings(const FmuVariableTable *table, unsigned char *values)
{
    size_t i;
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].type == FMU_STRING) {
            const char **slot = string_at(values, &table->variables[i]);
            free((void *)*slot);
            *slot = NULL;
        }
    }
}

/* Every variable at its start value; strings are owned copies. Returns 0 when out of memory. */
static int set_start_values(Instance *inst)
{
    const FmuVariableTable *table = inst->table;
    size_t i;
    free_owned_strings(table, inst->values);
    memset(inst->values, 0, table->values_size);
    memset(inst->explicitly_set, 0, table->count);
    memset(inst->fresh, 0, table->count);
    for (i = 0; i < table->count; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->causality == FMU_OUTPUT) {
            continue;
        }
        switch (v->type) {
        case FMU_REAL: *real_at(inst->values, v) = v->start.real; break;
        case FMU_INTEGER:
        case FMU_BOOLEAN: *int_at(inst->values, v) = v->start.integer; break;
        case FMU_STRING:
            *string_at(inst->values, v) = copy_string(v->start.string);
            if (*string_at(inst->values, v) == NULL) {
                return 0;
            }
            break;
        }
    }
    return 1;
}

static FmuContext context_of(const Instance *inst)
{
    FmuContext context;
    context.table = inst->table;
    context.start_time = inst->start_time;
    context.resource_dir = inst->resource_dir;
    context.explicitly_set = inst->explicitly_set;
    return context;
}

static void destroy_model(Instance *inst)
{
    if (inst->model != NULL) {
        inst->binding->destroy(inst->model);
        inst->model = NULL;
    }
}

/* Before initialisation the outputs follow the parameters as they are set (as the Python
 * flavour does); a model that cannot be built from them keeps the one built before. */
static void rebuild_if_needed(Instance *inst)
{
    void *model = NULL;
    FmuContext context;
    if (inst->mode != MODE_INSTANTIATED && inst->mode != MODE_INITIALISATION) {
        return;
    }
    if (!inst->parameters_changed && inst->model != NULL) {
        return;
    }
    inst->parameters_changed = 0;
    inst->outputs_stale = 1;
    context = context_of(inst);
    if (inst->binding->create(&model, inst->values, &context, inst->msg) != MODEL_OK) {
        if (strcmp(inst->msg, inst->reported) != 0) {
            log_message(inst, fmi2Warning, "model not built from the parameters set so far: %s", inst->msg);
            memcpy(inst->reported, inst->msg, sizeof inst->reported);
        }
        return;
    }
    destroy_model(inst);
    inst->model = model;
}

static void copy_outputs(const Instance *inst, unsigned char *to, const unsigned char *from)
{
    size_t i;
    for (i = 0; i < inst->output_count; i++) {
        const FmuVariable *v = &inst->table->variables[inst->outputs[i]];
        memcpy(to + v->offset, from + v->offset, v->type == FMU_REAL ? sizeof(double) : sizeof(int));
    }
}

static void note_output_problem(Instance *inst, const char *problem)
{
    char text[NOTE_LEN];
    snprintf(text, sizeof text, "outputs held at their last valid values: %s", problem);
    if (strcmp(text, inst->reported) != 0) {
        log_message(inst, fmi2Warning, "%s", text);
        memcpy(inst->reported, text, sizeof inst->reported);
    }
}

/* Evaluate the outputs if the inputs or the state changed; non-finite results are not taken.
 * The binding writes every output member of scratch (its other members are not read). */
static void update_outputs(Instance *inst)
{
    size_t i;
    rebuild_if_needed(inst);
    if (!inst->outputs_stale || inst->model == NULL) {
        return;
    }
    if (inst->binding->outputs(inst->model, inst->values, inst->fresh, inst->scratch, inst->msg) != MODEL_OK) {
        note_output_problem(inst, inst->msg);
        return;
    }
    for (i = 0; i < inst->output_count; i++) {
        const FmuVariable *v = &inst->table->variables[inst->outputs[i]];
        if (v->type == FMU_REAL && !isfinite(*real_at(inst->scratch, v))) {
            char problem[128];
            snprintf(problem, sizeof problem, "non-finite output %s = %g", v->name, *real_at(inst->scratch, v));
            note_output_problem(inst, problem);
            return;
        }
    }
    copy_outputs(inst, inst->values, inst->scratch);
    inst->outputs_stale = 0;
    inst->reported[0] = '\0';
}

/* The row of a value reference of the given type, or (size_t)-1 after logging why not. */
static size_t checked_row(const Instance *inst, fmi2ValueReference vr, FmuType type, const char *call)
{
    const FmuVariable *v;
    if (vr >= inst->table->count) {
        log_message(inst, fmi2Error, "%s: value reference %u is not a variable of %s (0 .. %u)", call, vr,
                    inst->table->model_identifier, (unsigned)inst->table->count - 1u);
        return (size_t)-1;
    }
    v = &inst->table->variables[vr];
    if (v->type != type) {
        log_message(inst, fmi2Error, "%s: value reference %u (%s) is a %s, not a %s", call, vr, v->name,
                    type_name(v->type), type_name(type));
        return (size_t)-1;
    }
    return vr;
}

/* Whether a variable may be set now; logs why not. */
static int settable(const Instance *inst, const FmuVariable *v, const char *call)
{
    if (v->causality == FMU_OUTPUT) {
        log_message(inst, fmi2Error, "%s: %s is an output and cannot be set", call, v->name);
        return 0;
    }
    if (v->causality == FMU_PARAMETER && inst->mode != MODE_INSTANTIATED && inst->mode != MODE_INITIALISATION) {
        log_message(inst, fmi2Error, "%s: parameter %s is fixed after initialisation", call, v->name);
        return 0;
    }
    return 1;
}

static void mark_set(Instance *inst, size_t row)
{
    inst->explicitly_set[row] = 1;
    if (inst->table->variables[row].causality == FMU_INPUT) {
        inst->fresh[row] = 1;
    } else {
        inst->parameters_changed = 1;
    }
    inst->outputs_stale = 1;
}

/* ---- resource location --------------------------------------------------------------------------- */

static int hex_value(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* A file: URI as a path (percent-decoded); NULL if it is no file URI. */
static char *path_of_uri(const char *uri)
{
    const char *p;
    char *path, *out;
    if (uri == NULL || strncmp(uri, "file:", 5) != 0) {
        return NULL;
    }
    p = uri + 5;
    if (strncmp(p, "///", 3) == 0) {
        p += 2;                          /* file:///path -> /path */
    } else if (strncmp(p, "//localhost/", 12) == 0) {
        p += 11;
    } else if (strncmp(p, "//", 2) == 0) {
        return NULL;                     /* another host */
    }
#ifdef _WIN32
    if (p[0] == '/' && p[1] != '\0' && p[2] == ':') {
        p++;                             /* /C:/dir -> C:/dir */
    }
#endif
    path = malloc(strlen(p) + 1);
    if (path == NULL) {
        return NULL;
    }
    for (out = path; *p != '\0'; p++) {
        if (*p == '%' && hex_value(p[1]) >= 0 && hex_value(p[2]) >= 0) {
            *out++ = (char)(hex_value(p[1]) * 16 + hex_value(p[2]));
            p += 2;
        } else {
            *out++ = *p;
        }
    }
    *out = '\0';
    return path;
}

/* ---- instances ----------------------------------------------------------------------------------- */

static void free_instance(Instance *inst)
{
    if (inst == NULL) {
        return;
    }
    destroy_model(inst);
    if (inst->values != NULL) {
        free_owned_strings(inst->table, inst->values);
    }
    free(inst->values);
    free(inst->scratch);
    free(inst->explicitly_set);
    free(inst->fresh);
    free(inst->outputs);
    free(inst->name);
    free(inst->resource_dir);
    free(inst);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    const FmuVariableTable *table = &FMU_VARIABLES;
    Instance probe, *inst;
    size_t i;
    (void)visible;
    memset(&probe, 0, sizeof probe);
    probe.table = table;
    probe.categories = ALL_CATEGORIES;
    probe.name = (char *)(instanceName != NULL ? instanceName : "?");
    probe.logger = functions != NULL ? functions->logger : NULL;
    probe.environment = functions != NULL ? functions->componentEnvironment : NULL;
    if (instanceName == NULL || instanceName[0] == '\0') {
        log_message(&probe, fmi2Error, "fmi2Instantiate: the instance name is missing");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        log_message(&probe, fmi2Error, "fmi2Instantiate: %s is a co-simulation FMU; Model Exchange is not "
                    "implemented", table->model_identifier);
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, table->guid) != 0) {
        log_message(&probe, fmi2Error, "fmi2Instantiate: GUID %s is not this binary's %s (modelDescription.xml "
                    "and binary from different builds?)", fmuGUID != NULL ? fmuGUID : "(null)", table->guid);
        return NULL;
    }
    inst = calloc(1, sizeof *inst);
    if (inst == NULL) {
        log_message(&probe, fmi2Error, "fmi2Instantiate: out of memory");
        return NULL;
    }
    inst->table = table;
    inst->binding = &FMU_MODEL;
    inst->logger = probe.logger;
    inst->environment = probe.environment;
    inst->logging_on = loggingOn ? 1 : 0;
    inst->categories = ALL_CATEGORIES;
    inst->name = copy_string(instanceName);
    inst->resource_dir = path_of_uri(fmuResourceLocation);
    inst->values = calloc(1, table->values_size);
    inst->scratch = calloc(1, table->values_size);
    inst->explicitly_set = calloc(1, table->count);
    inst->fresh = calloc(1, table->count);
    inst->outputs = calloc(table->count, sizeof(size_t));
    if (inst->name == NULL || inst->values == NULL || inst->scratch == NULL || inst->explicitly_set == NULL ||
        inst->fresh == NULL || inst->outputs == NULL || !set_start_values(inst)) {
        log_message(&probe, fmi2Error, "fmi2Instantiate: out of memory");
        free_instance(inst);
        return NULL;
    }
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].causality == FMU_OUTPUT) {
            inst->outputs[inst->output_count++] = i;
        }
    }
    inst->mode = MODE_INSTANTIATED;
    inst->parameters_changed = 1;
    inst->outputs_stale = 1;
    return inst;
}

void fmi2FreeInstance(fmi2Component c)
{
    free_instance((Instance *)c);
}

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

/* loggingOn governs the fmi2OK messages only: warnings and errors are not debug logging.
 * Categories, if given, choose which of the model description's LogCategories reach the logger. */
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Instance *inst = (Instance *)c;
    unsigned chosen = 0, j;
    size_t i;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (nCategories > 0 && categories == NULL) {
        return fail(inst, fmi2Error, "fmi2SetDebugLogging", "%lu categories but no array", (unsigned long)nCategories);
    }
    for (i = 0; i < nCategories; i++) {
        for (j = 0; j < CATEGORY_COUNT; j++) {
            if (categories[i] != NULL && strcmp(categories[i], CATEGORIES[j]) == 0) {
                break;
            }
        }
        if (j == CATEGORY_COUNT) {
            return fail(inst, fmi2Error, "fmi2SetDebugLogging", "unknown log category %s (the model description "
                        "lists logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal, logAll)",
                        categories[i] != NULL ? categories[i] : "(null)");
        }
        chosen |= 1u << j;
    }
    inst->logging_on = loggingOn ? 1 : 0;
    inst->categories = nCategories == 0 || (chosen & (1u << 4)) ? ALL_CATEGORIES : chosen;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Instance *inst = (Instance *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (inst == NULL || mode_refused(inst, M(MODE_INSTANTIATED), "fmi2SetupExperiment")) {
        return fmi2Error;
    }
    if (!isfinite(startTime)) {
        return fail(inst, fmi2Error, "fmi2SetupExperiment", "start time %g s is not finite", startTime);
    }
    inst->start_time = startTime;
    inst->last_time = startTime;
    inst->parameters_changed = 1;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (inst == NULL || mode_refused(inst, M(MODE_INSTANTIATED), "fmi2EnterInitializationMode")) {
        return fmi2Error;
    }
    inst->mode = MODE_INITIALISATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    FmuContext context;
    void *model = NULL;
    if (inst == NULL || mode_refused(inst, M(MODE_INITIALISATION), "fmi2ExitInitializationMode")) {
        return fmi2Error;
    }
    context = context_of(inst);
    if (inst->binding->create(&model, inst->values, &context, inst->msg) != MODEL_OK) {
        destroy_model(inst);
        snprintf(inst->failure, sizeof inst->failure, "initialisation failed: %s", inst->msg);
        inst->mode = MODE_ERROR;
        log_message(inst, fmi2Error, "%s; every doStep will be refused", inst->failure);
        return fmi2Error;
    }
    destroy_model(inst);
    inst->model = model;
    inst->binding->initial_inputs(inst->model, inst->values, &context);
    inst->failure[0] = '\0';
    inst->parameters_changed = 0;
    inst->outputs_stale = 1;
    inst->last_time = inst->start_time;
    inst->mode = MODE_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (inst == NULL) {  /* any mode: many hosts terminate whatever happened before */
        return fmi2Error;
    }
    inst->mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (inst == NULL) {
        return fmi2Error;
    }
    destroy_model(inst);
    if (!set_start_values(inst)) {
        return fail(inst, fmi2Fatal, "fmi2Reset", "out of memory");
    }
    inst->mode = MODE_INSTANTIATED;
    inst->start_time = 0.0;
    inst->last_time = 0.0;
    inst->parameters_changed = 1;
    inst->outputs_stale = 1;
    inst->failure[0] = '\0';
    inst->reported[0] = '\0';
    return fmi2OK;
}

/* ---- get and set --------------------------------------------------------------------------------- */

#define GETTABLE ANY_MODE

static fmi2Status get_values(Instance *inst, const fmi2ValueReference vr[], size_t nvr, FmuType type, void *out,
                             const char *call)
{
    size_t i, row;
    int outputs_needed = 0;
    if (inst == NULL || (nvr > 0 && (vr == NULL || out == NULL))) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        row = checked_row(inst, vr[i], type, call);
        if (row == (size_t)-1) {
            return fmi2Error;
        }
        if (inst->table->variables[row].causality == FMU_OUTPUT) {
            outputs_needed = 1;
        }
    }
    if (outputs_needed) {
        update_outputs(inst);
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v = &inst->table->variables[vr[i]];
        switch (type) {
        case FMU_REAL: ((fmi2Real *)out)[i] = *real_at(inst->values, v); break;
        case FMU_INTEGER: ((fmi2Integer *)out)[i] = *int_at(inst->values, v); break;
        case FMU_BOOLEAN: ((fmi2Boolean *)out)[i] = *int_at(inst->values, v) ? fmi2True : fmi2False; break;
        case FMU_STRING: ((fmi2String *)out)[i] = *string_at(inst->values, v); break;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    return get_values((Instance *)c, vr, nvr, FMU_REAL, value, "fmi2GetReal");
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    return get_values((Instance *)c, vr, nvr, FMU_INTEGER, value, "fmi2GetInteger");
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    return get_values((Instance *)c, vr, nvr, FMU_BOOLEAN, value, "fmi2GetBoolean");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    return get_values((Instance *)c, vr, nvr, FMU_STRING, value, "fmi2GetString");
}

#define SETTABLE (M(MODE_INSTANTIATED) | M(MODE_INITIALISATION) | M(MODE_STEP))

/* Sets value by value; a refused one stops there with fmi2Error (the earlier ones stay set). */
static fmi2Status set_values(Instance *inst, const fmi2ValueReference vr[], size_t nvr, FmuType type,
                             const void *in, const char *call)
{
    size_t i, row;
    if (inst == NULL || mode_refused(inst, SETTABLE, call)) {
        return fmi2Error;
    }
    if (nvr > 0 && (vr == NULL || in == NULL)) {
        return fail(inst, fmi2Error, call, "NULL value reference or value array");
    }
    for (i = 0; i < nvr; i++) {
        const FmuVariable *v;
        row = checked_row(inst, vr[i], type, call);
        if (row == (size_t)-1) {
            return fmi2Error;
        }
        v = &inst->table->variables[row];
        if (!settable(inst, v, call)) {
            return fmi2Error;
        }
        switch (type) {
        case FMU_REAL: *real_at(inst->values, v) = ((const fmi2Real *)in)[i]; break;
        case FMU_INTEGER: *int_at(inst->values, v) = ((const fmi2Integer *)in)[i]; break;
        case FMU_BOOLEAN: *int_at(inst->values, v) = ((const fmi2Boolean *)in)[i] ? 1 : 0; break;
        case FMU_STRING: {
            char *copy = copy_string(((const fmi2String *)in)[i]);
            if (copy == NULL) {
                return fail(inst, fmi2Error, call, "out of memory setting %s", v->name);
            }
            free((void *)*string_at(inst->values, v));
            *string_at(inst->values, v) = copy;
            break;
        }
        }
        mark_set(inst, row);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    return set_values((Instance *)c, vr, nvr, FMU_REAL, value, "fmi2SetReal");
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    return set_values((Instance *)c, vr, nvr, FMU_INTEGER, value, "fmi2SetInteger");
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    return set_values((Instance *)c, vr, nvr, FMU_BOOLEAN, value, "fmi2SetBoolean");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    return set_values((Instance *)c, vr, nvr, FMU_STRING, value, "fmi2SetString");
}

/* ---- stepping ------------------------------------------------------------------------------------ */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Instance *inst = (Instance *)c;
    char t[32], h[32];
    model_status status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (inst->mode == MODE_ERROR) {
        log_message(inst, fmi2Error, "doStep at t = %s s refused: %s", model_repr(t, currentCommunicationPoint),
                    inst->failure);
        return fmi2Error;
    }
    if (mode_refused(inst, M(MODE_STEP), "fmi2DoStep")) {
        return fmi2Error;
    }
    if (inst->model == NULL) {
        return fail(inst, fmi2Error, "fmi2DoStep", "no model (a restored state without one?)");
    }
    status = inst->binding->step(inst->model, currentCommunicationPoint, communicationStepSize, inst->values,
                                 inst->msg);
    if (status != MODEL_OK) {
        model_repr(t, currentCommunicationPoint);  /* formatted only when needed: it costs microseconds */
        model_repr(h, communicationStepSize);
        log_message(inst, fmi2Discard, "doStep from t = %s s over h = %s s failed, state kept at t = %s s: %s: %s",
                    t, h, t, model_status_name(status), inst->msg);
        return fmi2Discard;
    }
    memset(inst->fresh, 0, inst->table->count);
    inst->outputs_stale = 1;
    inst->last_time = currentCommunicationPoint + communicationStepSize;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return fail((Instance *)c, fmi2Error, "fmi2CancelStep", "steps are never asynchronous here: nothing to cancel");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fail((Instance *)c, fmi2Error, "fmi2SetRealInputDerivatives",
                "not supported (canInterpolateInputs is false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fail((Instance *)c, fmi2Error, "fmi2GetRealOutputDerivatives",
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
    return fail((Instance *)c, fmi2Error, "fmi2GetDirectionalDerivative",
                "not supported (providesDirectionalDerivative is false)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return fail((Instance *)c, fmi2Discard, "fmi2GetStatus", "no asynchronous step: no status to report");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    Instance *inst = (Instance *)c;
    if (inst == NULL || value == NULL) {
        return fmi2Error;
    }
    if (s == fmi2LastSuccessfulTime) {
        *value = inst->last_time;
        return fmi2OK;
    }
    return fail(inst, fmi2Discard, "fmi2GetRealStatus", "status kind %d has no real value here", (int)s);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)value;
    return fail((Instance *)c, fmi2Discard, "fmi2GetIntegerStatus", "status kind %d has no integer value", (int)s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    Instance *inst = (Instance *)c;
    if (inst == NULL || value == NULL) {
        return fmi2Error;
    }
    if (s == fmi2Terminated) {
        *value = fmi2False;  /* the FMU never asks to end the simulation */
        return fmi2OK;
    }
    return fail(inst, fmi2Discard, "fmi2GetBooleanStatus", "status kind %d has no boolean value here", (int)s);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)value;
    return fail((Instance *)c, fmi2Discard, "fmi2GetStringStatus", "status kind %d has no string value", (int)s);
}

/* ---- FMU state ----------------------------------------------------------------------------------- */

static void free_state(FmuState *state)
{
    size_t i;
    if (state == NULL) {
        return;
    }
    if (state->strings != NULL) {
        for (i = 0; i < state->table->count; i++) {
            free(state->strings[i]);
        }
    }
    free(state->strings);
    free(state->values);
    free(state->explicitly_set);
    free(state->fresh);
    free(state->model_state);
    free(state);
}

static FmuState *new_state(const Instance *inst)
{
    const FmuVariableTable *table = inst->table;
    FmuState *state = calloc(1, sizeof *state);
    if (state == NULL) {
        return NULL;
    }
    state->magic = FMU_STATE_MAGIC;
    state->table = table;
    state->values = calloc(1, table->values_size);
    state->strings = calloc(table->count, sizeof(char *));
    state->explicitly_set = calloc(1, table->count);
    state->fresh = calloc(1, table->count);
    state->model_state = calloc(1, inst->binding->state_size() > 0 ? inst->binding->state_size() : 1);
    if (state->values == NULL || state->strings == NULL || state->explicitly_set == NULL || state->fresh == NULL ||
        state->model_state == NULL) {
        free_state(state);
        return NULL;
    }
    return state;
}

/* Copies the instance into state (allocated by new_state); 0 when out of memory. */
static int capture(const Instance *inst, FmuState *state)
{
    const FmuVariableTable *table = inst->table;
    size_t i;
    memcpy(state->values, inst->values, table->values_size);
    for (i = 0; i < table->count; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->type == FMU_STRING) {
            free(state->strings[i]);
            state->strings[i] = copy_string(*string_at(inst->values, v));
            if (state->strings[i] == NULL) {
                return 0;
            }
            *string_at(state->values, v) = state->strings[i];
        }
    }
    memcpy(state->explicitly_set, inst->explicitly_set, table->count);
    memcpy(state->fresh, inst->fresh, table->count);
    state->mode = inst->mode;
    state->start_time = inst->start_time;
    state->last_time = inst->last_time;
    state->has_model = inst->model != NULL;
    if (state->has_model) {
        inst->binding->get_state(inst->model, state->model_state);
    }
    memcpy(state->failure, inst->failure, sizeof state->failure);
    return 1;
}

static int same_parameters(const FmuVariableTable *table, const unsigned char *a, const unsigned char *b)
{
    size_t i;
    for (i = 0; i < table->count; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->causality != FMU_PARAMETER) {
            continue;
        }
        if (v->type == FMU_STRING) {
            if (strcmp(*(const char *const *)(const void *)(a + v->offset),
                       *(const char *const *)(const void *)(b + v->offset)) != 0) {
                return 0;
            }
        } else if (memcmp(a + v->offset, b + v->offset, v->type == FMU_REAL ? sizeof(double) : sizeof(int)) != 0) {
            return 0;
        }
    }
    return 1;
}

/* Puts the instance into `state`; on failure the instance is as it was and msg says why. */
static model_status restore(Instance *inst, const FmuState *state, char *msg)
{
    const FmuVariableTable *table = inst->table;
    unsigned char *values;
    void *model = NULL;
    size_t i;
    model_status status = MODEL_OK;
    values = malloc(table->values_size);
    if (values == NULL) {
        return model_fail(msg, MODEL_INVALID_INPUT, "out of memory");
    }
    memcpy(values, state->values, table->values_size);
    for (i = 0; i < table->count; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->type == FMU_STRING) {
            *string_at(values, v) = NULL;
        }
    }
    for (i = 0; i < table->count && status == MODEL_OK; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->type == FMU_STRING) {
            *string_at(values, v) = copy_string(state->strings[i]);
            if (*string_at(values, v) == NULL) {
                status = model_fail(msg, MODEL_INVALID_INPUT, "out of memory");
            }
        }
    }
    if (status == MODEL_OK && state->has_model) {
        int rebuild = inst->model == NULL || !same_parameters(table, values, inst->values) ||
                      inst->start_time != state->start_time;
        if (rebuild) {
            FmuContext context = context_of(inst);
            context.start_time = state->start_time;
            context.explicitly_set = state->explicitly_set;
            status = inst->binding->create(&model, values, &context, msg);
        }
        if (status == MODEL_OK) {
            /* A rebuilt model takes the state first: the instance's own model is touched only once
             * the state is known to be good. */
            void *target = rebuild ? model : inst->model;
            unsigned char *before = NULL;
            if (!rebuild) {
                before = malloc(inst->binding->state_size() > 0 ? inst->binding->state_size() : 1);
                if (before == NULL) {
                    status = model_fail(msg, MODEL_INVALID_INPUT, "out of memory");
                } else {
                    inst->binding->get_state(inst->model, before);
                }
            }
            if (status == MODEL_OK) {
                status = inst->binding->set_state(target, state->model_state, msg);
                if (status != MODEL_OK && !rebuild) {
                    inst->binding->set_state(inst->model, before, inst->msg);
                }
            }
            free(before);
        }
    }
    if (status != MODEL_OK) {
        if (model != NULL) {
            inst->binding->destroy(model);
        }
        free_owned_strings(table, values);
        free(values);
        return status;
    }
    if (!state->has_model) {
        destroy_model(inst);
    } else if (model != NULL) {
        destroy_model(inst);
        inst->model = model;
    }
    free_owned_strings(table, inst->values);
    free(inst->values);
    inst->values = values;
    memcpy(inst->explicitly_set, state->explicitly_set, table->count);
    memcpy(inst->fresh, state->fresh, table->count);
    inst->mode = state->mode;
    inst->start_time = state->start_time;
    inst->last_time = state->last_time;
    memcpy(inst->failure, state->failure, sizeof inst->failure);
    inst->parameters_changed = 0;
    inst->outputs_stale = 1;
    return MODEL_OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Instance *inst = (Instance *)c;
    FmuState *state;
    if (inst == NULL || FMUstate == NULL) {
        return fmi2Error;
    }
    state = (FmuState *)*FMUstate;
    if (state != NULL && (state->magic != FMU_STATE_MAGIC || state->table != inst->table)) {
        return fail(inst, fmi2Error, "fmi2GetFMUstate", "the state to overwrite is not one of %s",
                    inst->table->model_identifier);
    }
    if (state == NULL) {
        state = new_state(inst);
    }
    if (state == NULL || !capture(inst, state)) {
        if (*FMUstate == NULL) {
            free_state(state);
        }
        return fail(inst, fmi2Error, "fmi2GetFMUstate", "out of memory");
    }
    *FMUstate = state;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    Instance *inst = (Instance *)c;
    const FmuState *state = (const FmuState *)FMUstate;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (state == NULL || state->magic != FMU_STATE_MAGIC || state->table != inst->table) {
        return fail(inst, fmi2Error, "fmi2SetFMUstate", "not a state of %s; the instance keeps the state it had",
                    inst->table->model_identifier);
    }
    if (restore(inst, state, inst->msg) != MODEL_OK) {
        return fail(inst, fmi2Error, "fmi2SetFMUstate", "%s; the instance keeps the state it had", inst->msg);
    }
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Instance *inst = (Instance *)c;
    FmuState *state;
    if (inst == NULL || FMUstate == NULL) {
        return fmi2Error;
    }
    state = (FmuState *)*FMUstate;
    if (state != NULL && (state->magic != FMU_STATE_MAGIC || state->table != inst->table)) {
        return fail(inst, fmi2Error, "fmi2FreeFMUstate", "not a state of %s", inst->table->model_identifier);
    }
    if (state != NULL) {
        state->magic = 0;
    }
    free_state(state);
    *FMUstate = NULL;
    return fmi2OK;
}

/* Serialised layout (native byte order, for the same build):
 *   u32 magic, u32 version, u32 guid length, guid bytes, u64 values size, u64 row count,
 *   u64 model state size, i32 mode, f64 start time, f64 last time, i32 has model,
 *   values bytes (string members zeroed), explicitly_set, fresh, model state, failure[NOTE_LEN],
 *   per String row: u32 length, bytes; then u64 FNV-1a checksum of everything before it. */
typedef struct Writer { unsigned char *p; size_t n, capacity; } Writer;

static void put(Writer *w, const void *data, size_t n)
{
    if (w->p != NULL && w->n + n <= w->capacity) {
        memcpy(w->p + w->n, data, n);
    }
    w->n += n;
}

static uint64_t fnv1a(const unsigned char *data, size_t n)
{
    uint64_t hash = 1469598103934665603ull;
    size_t i;
    for (i = 0; i < n; i++) {
        hash = (hash ^ data[i]) * 1099511628211ull;
    }
    return hash;
}

static void write_state(const Instance *inst, const FmuState *state, Writer *w)
{
    const FmuVariableTable *table = inst->table;
    uint32_t u32;
    uint64_t u64;
    int32_t i32;
    size_t i;
    unsigned char *values = malloc(table->values_size);
    u32 = SERIAL_MAGIC;
    put(w, &u32, 4);
    u32 = SERIAL_VERSION;
    put(w, &u32, 4);
    u32 = (uint32_t)strlen(table->guid);
    put(w, &u32, 4);
    put(w, table->guid, u32);
    u64 = table->values_size;
    put(w, &u64, 8);
    u64 = table->count;
    put(w, &u64, 8);
    u64 = inst->binding->state_size();
    put(w, &u64, 8);
    i32 = (int32_t)state->mode;
    put(w, &i32, 4);
    put(w, &state->start_time, 8);
    put(w, &state->last_time, 8);
    i32 = state->has_model;
    put(w, &i32, 4);
    if (values != NULL) {
        memcpy(values, state->values, table->values_size);
        for (i = 0; i < table->count; i++) {
            if (table->variables[i].type == FMU_STRING) {
                memset(values + table->variables[i].offset, 0, sizeof(const char *));
            }
        }
    }
    put(w, values != NULL ? values : state->values, table->values_size);
    free(values);
    put(w, state->explicitly_set, table->count);
    put(w, state->fresh, table->count);
    put(w, state->model_state, inst->binding->state_size());
    put(w, state->failure, sizeof state->failure);
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].type == FMU_STRING) {
            u32 = (uint32_t)strlen(state->strings[i]);
            put(w, &u32, 4);
            put(w, state->strings[i], u32);
        }
    }
    u64 = w->p != NULL && w->n <= w->capacity ? fnv1a(w->p, w->n) : 0;
    put(w, &u64, 8);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    Instance *inst = (Instance *)c;
    const FmuState *state = (const FmuState *)FMUstate;
    Writer w = {NULL, 0, 0};
    if (inst == NULL || size == NULL) {
        return fmi2Error;
    }
    if (state == NULL || state->magic != FMU_STATE_MAGIC || state->table != inst->table) {
        return fail(inst, fmi2Error, "fmi2SerializedFMUstateSize", "not a state of %s",
                    inst->table->model_identifier);
    }
    write_state(inst, state, &w);
    *size = w.n;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    Instance *inst = (Instance *)c;
    const FmuState *state = (const FmuState *)FMUstate;
    Writer w;
    if (inst == NULL || serializedState == NULL) {
        return fmi2Error;
    }
    if (state == NULL || state->magic != FMU_STATE_MAGIC || state->table != inst->table) {
        return fail(inst, fmi2Error, "fmi2SerializeFMUstate", "not a state of %s", inst->table->model_identifier);
    }
    w.p = (unsigned char *)serializedState;
    w.n = 0;
    w.capacity = size;
    write_state(inst, state, &w);
    if (w.n > size) {
        return fail(inst, fmi2Error, "fmi2SerializeFMUstate", "buffer of %lu bytes is smaller than the %lu the "
                    "state needs (fmi2SerializedFMUstateSize)", (unsigned long)size, (unsigned long)w.n);
    }
    return fmi2OK;
}

typedef struct Reader { const unsigned char *p; size_t n, at; int short_read; } Reader;

static void take(Reader *r, void *data, size_t n)
{
    if (r->short_read || r->at + n > r->n) {
        r->short_read = 1;
        memset(data, 0, n);
        return;
    }
    memcpy(data, r->p + r->at, n);
    r->at += n;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    static const char *const call = "fmi2DeSerializeFMUstate";
    Instance *inst = (Instance *)c;
    const FmuVariableTable *table;
    Reader r;
    FmuState *state;
    uint32_t magic, version, guid_length, u32;
    uint64_t values_size, count, model_size, checksum;
    int32_t mode, has_model;
    size_t i;
    char guid[128];
    if (inst == NULL || FMUstate == NULL) {
        return fmi2Error;
    }
    table = inst->table;
    if (serializedState == NULL || size < 20) {
        return fail(inst, fmi2Error, call, "%lu bytes are not a serialised state of %s", (unsigned long)size,
                    table->model_identifier);
    }
    r.p = (const unsigned char *)serializedState;
    r.n = size;
    r.at = 0;
    r.short_read = 0;
    take(&r, &magic, 4);
    take(&r, &version, 4);
    take(&r, &guid_length, 4);
    if (magic != SERIAL_MAGIC || version != SERIAL_VERSION || guid_length >= sizeof guid) {
        return fail(inst, fmi2Error, call, "cannot read the serialised FMU state: it is no native FMU state "
                    "(magic 0x%08lx, version %lu)", (unsigned long)magic, (unsigned long)version);
    }
    take(&r, guid, guid_length);
    guid[guid_length] = '\0';
    if (strcmp(guid, table->guid) != 0) {
        return fail(inst, fmi2Error, call, "cannot read the serialised FMU state: it belongs to the FMU with GUID "
                    "%s, not to this %s (%s)", guid, table->model_identifier, table->guid);
    }
    if (size < 8 || fnv1a(r.p, size - 8) != (memcpy(&checksum, r.p + size - 8, 8), checksum)) {
        return fail(inst, fmi2Error, call, "cannot read the serialised FMU state: its checksum does not match "
                    "(damaged or cut short)");
    }
    take(&r, &values_size, 8);
    take(&r, &count, 8);
    take(&r, &model_size, 8);
    if (values_size != table->values_size || count != table->count || model_size != inst->binding->state_size()) {
        return fail(inst, fmi2Error, call, "cannot read the serialised FMU state: its layout does not match this "
                    "build");
    }
    state = new_state(inst);
    if (state == NULL) {
        return fail(inst, fmi2Error, call, "out of memory");
    }
    take(&r, &mode, 4);
    take(&r, &state->start_time, 8);
    take(&r, &state->last_time, 8);
    take(&r, &has_model, 4);
    take(&r, state->values, table->values_size);
    take(&r, state->explicitly_set, table->count);
    take(&r, state->fresh, table->count);
    take(&r, state->model_state, inst->binding->state_size());
    take(&r, state->failure, sizeof state->failure);
    state->failure[sizeof state->failure - 1] = '\0';
    for (i = 0; i < table->count && !r.short_read; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->type != FMU_STRING) {
            continue;
        }
        take(&r, &u32, 4);
        if (r.short_read || r.at + u32 > r.n) {
            r.short_read = 1;
            break;
        }
        state->strings[i] = malloc((size_t)u32 + 1);
        if (state->strings[i] == NULL) {
            free_state(state);
            return fail(inst, fmi2Error, call, "out of memory");
        }
        take(&r, state->strings[i], u32);
        state->strings[i][u32] = '\0';
        *string_at(state->values, v) = state->strings[i];
    }
    if (r.short_read || r.at + 8 != r.n || mode < MODE_INSTANTIATED || mode > MODE_ERROR ||
        (has_model != 0 && has_model != 1) || (mode == MODE_STEP && !has_model)) {
        free_state(state);
        return fail(inst, fmi2Error, call, "cannot read the serialised FMU state: malformed");
    }
    state->mode = (Mode)mode;
    state->has_model = has_model;
    *FMUstate = state;
    return fmi2OK;
}

/* ---- Model Exchange: not implemented ------------------------------------------------------------- */

static fmi2Status model_exchange(fmi2Component c, const char *call)
{
    return fail((Instance *)c, fmi2Error, call, "this is a co-simulation FMU; Model Exchange is not implemented");
}

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    return model_exchange(c, "fmi2EnterEventMode");
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *fmi2eventInfo)
{
    (void)fmi2eventInfo;
    return model_exchange(c, "fmi2NewDiscreteStates");
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    return model_exchange(c, "fmi2EnterContinuousTimeMode");
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    return model_exchange(c, "fmi2CompletedIntegratorStep");
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    (void)time;
    return model_exchange(c, "fmi2SetTime");
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    (void)x;
    (void)nx;
    return model_exchange(c, "fmi2SetContinuousStates");
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    (void)derivatives;
    (void)nx;
    return model_exchange(c, "fmi2GetDerivatives");
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    (void)eventIndicators;
    (void)ni;
    return model_exchange(c, "fmi2GetEventIndicators");
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    (void)x;
    (void)nx;
    return model_exchange(c, "fmi2GetContinuousStates");
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    (void)x_nominal;
    (void)nx;
    return model_exchange(c, "fmi2GetNominalsOfContinuousStates");
}
