/* The instance of a native FMU, the same for every FMI version and interface (see fmu_core.h):
 * the native twin of fmu_src/strut_fmi/runtime.py.
 *
 * Errors:
 *  - invalid parameters: Error at the exit of initialisation mode with a message naming the
 *    parameter and its value; every later step is refused with Error;
 *  - a step the physics refuses (a non-finite input, the stroke, bottoming, the gas range):
 *    Discard, the model stays at the last good communication point, outputs stay readable;
 *  - calls in the wrong mode, on the wrong type or an unknown value reference: Error;
 *  - outputs that cannot be evaluated at the current inputs hold their last valid values, with a
 *    warning (once per distinct reason).
 * Log messages are printf formats for the host: every '%' in them is doubled, no arguments.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_core.h"

static const char *const MODE_NAMES[] = {"instantiated", "initialisation mode", "step mode", "terminated",
                                         "error (initialisation failed)", "event mode", "continuous-time mode"};

/* ---- small helpers ----------------------------------------------------------------------------- */

char *fmu_copy_string(const char *text)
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

const char **fmu_string_slot(unsigned char *values, const FmuVariable *v)
{
    return (const char **)(void *)(values + v->offset);
}

static const char *type_name(FmuType type)
{
    static const char *const names[] = {"Real", "Integer", "Boolean", "String"};
    return names[type];
}

/* ---- logging ------------------------------------------------------------------------------------- */

static unsigned category_of(FmuStatus status)
{
    switch (status) {
    case FMU_STATUS_WARNING: return 0;
    case FMU_STATUS_DISCARD: return 1;
    case FMU_STATUS_ERROR: return 2;
    case FMU_STATUS_FATAL: return 3;
    default: return FMU_LOG_CATEGORY_COUNT - 1u;  /* logAll */
    }
}

#define ALL_CATEGORIES ((1u << FMU_LOG_CATEGORY_COUNT) - 1u)

static void vlog(const FmuInstance *inst, FmuStatus status, const char *format, va_list args)
{
    char text[2 * NOTE_LEN + 256], escaped[4 * NOTE_LEN + 512];
    size_t i, j, n;
    unsigned category = category_of(status);
    if (inst == NULL || inst->host.sink == NULL || (status == FMU_STATUS_OK && !inst->host.logging_on) ||
        !(inst->categories & (1u << category))) {
        return;
    }
    n = (size_t)snprintf(text, sizeof text, "%s '%s': ", inst->table->model_identifier, inst->name);
    if (n >= sizeof text) {
        n = sizeof text - 1;
    }
    vsnprintf(text + n, sizeof text - n, format, args);
    for (i = 0, j = 0; text[i] != '\0' && j + 2 < sizeof escaped; i++) {
        escaped[j++] = text[i];
        if (text[i] == '%') {
            escaped[j++] = '%';
        }
    }
    escaped[j] = '\0';
    inst->host.sink(inst, status, FMU_LOG_CATEGORIES[category], escaped);
}

/* Sends "<model> '<instance>': <message>" with every '%' doubled (the host formats it). */
void fmu_log(const FmuInstance *inst, FmuStatus status, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vlog(inst, status, format, args);
    va_end(args);
}

FmuStatus fmu_fail(const FmuInstance *inst, FmuStatus status, const char *call, const char *format, ...)
{
    char text[2 * NOTE_LEN];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    fmu_log(inst, status, "%s: %s", call, text);
    return status;
}

int fmu_mode_refused(const FmuInstance *inst, unsigned allowed, const char *call)
{
    if (allowed & (1u << inst->mode)) {
        return 0;
    }
    fmu_log(inst, FMU_STATUS_ERROR, "%s is not allowed in %s", call, MODE_NAMES[inst->mode]);
    return 1;
}

/* loggingOn governs the OK messages only: warnings and errors are not debug logging.
 * Categories, if given, choose which of the model description's LogCategories reach the logger. */
FmuStatus fmu_set_debug_logging(FmuInstance *inst, int logging_on, size_t n, const char *const categories[],
                                const char *call)
{
    unsigned chosen = 0, j;
    size_t i;
    if (n > 0 && categories == NULL) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "%lu categories but no array", (unsigned long)n);
    }
    for (i = 0; i < n; i++) {
        for (j = 0; j < FMU_LOG_CATEGORY_COUNT; j++) {
            if (categories[i] != NULL && strcmp(categories[i], FMU_LOG_CATEGORIES[j]) == 0) {
                break;
            }
        }
        if (j == FMU_LOG_CATEGORY_COUNT) {
            return fmu_fail(inst, FMU_STATUS_ERROR, call, "unknown log category %s (the model description lists %s)",
                            categories[i] != NULL ? categories[i] : "(null)", FMU_LOG_CATEGORY_LIST);
        }
        chosen |= 1u << j;
    }
    inst->host.logging_on = logging_on ? 1 : 0;
    inst->categories = n == 0 || (chosen & (1u << (FMU_LOG_CATEGORY_COUNT - 1u))) ? ALL_CATEGORIES : chosen;
    return FMU_STATUS_OK;
}

/* ---- values -------------------------------------------------------------------------------------- */

void fmu_free_owned_strings(const FmuVariableTable *table, unsigned char *values)
{
    size_t i;
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].type == FMU_STRING) {
            const char **slot = fmu_string_slot(values, &table->variables[i]);
            free((void *)*slot);
            *slot = NULL;
        }
    }
}

/* Every variable at its start value; strings are owned copies. Returns 0 when out of memory. */
static int set_start_values(FmuInstance *inst)
{
    const FmuVariableTable *table = inst->table;
    size_t i;
    fmu_free_owned_strings(table, inst->values);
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
            *fmu_string_slot(inst->values, v) = fmu_copy_string(v->start.string);
            if (*fmu_string_slot(inst->values, v) == NULL) {
                return 0;
            }
            break;
        }
    }
    return 1;
}

FmuContext fmu_context_of(const FmuInstance *inst)
{
    FmuContext context;
    context.table = inst->table;
    context.start_time = inst->start_time;
    context.resource_dir = inst->resource_dir;
    context.explicitly_set = inst->explicitly_set;
    return context;
}

void fmu_destroy_model(FmuInstance *inst)
{
    if (inst->model != NULL) {
        inst->binding->destroy(inst->model);
        inst->model = NULL;
    }
}

/* Before initialisation the outputs follow the parameters as they are set (as the Python
 * flavour does); a model that cannot be built from them keeps the one built before. */
static void rebuild_if_needed(FmuInstance *inst)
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
    context = fmu_context_of(inst);
    if (inst->binding->create(&model, inst->values, &context, inst->msg) != MODEL_OK) {
        if (strcmp(inst->msg, inst->reported) != 0) {
            fmu_log(inst, FMU_STATUS_WARNING, "model not built from the parameters set so far: %s", inst->msg);
            memcpy(inst->reported, inst->msg, sizeof inst->reported);
        }
        return;
    }
    fmu_destroy_model(inst);
    inst->model = model;
}

/* The Real outputs first, then the others (inst->outputs' order), each by type: not memcpy of a size
 * known at run time, which gcc makes a rep movsb. The list is read into locals once: stores through
 * unsigned char may alias anything. */
static void copy_outputs(const FmuInstance *inst, unsigned char *to, unsigned char *from)
{
    const size_t *offsets = inst->output_offsets;
    size_t i, n_real = inst->real_output_count, n = inst->output_count;
    for (i = 0; i < n_real; i++) {
        *(double *)(void *)(to + offsets[i]) = *(const double *)(void *)(from + offsets[i]);
    }
    for (; i < n; i++) {
        *(int *)(void *)(to + offsets[i]) = *(const int *)(void *)(from + offsets[i]);
    }
}

/* The first Real output of scratch that is not finite, or NULL. */
static const FmuVariable *non_finite_output(const FmuInstance *inst)
{
    const size_t *offsets = inst->output_offsets;
    unsigned char *scratch = inst->scratch;
    size_t i, n_real = inst->real_output_count;
    for (i = 0; i < n_real; i++) {
        if (!isfinite(*(const double *)(void *)(scratch + offsets[i]))) {
            return inst->outputs[i];
        }
    }
    return NULL;
}

static void note_output_problem(FmuInstance *inst, const char *problem)
{
    char text[NOTE_LEN];
    snprintf(text, sizeof text, "outputs held at their last valid values: %s", problem);
    if (strcmp(text, inst->reported) != 0) {
        fmu_log(inst, FMU_STATUS_WARNING, "%s", text);
        memcpy(inst->reported, text, sizeof inst->reported);
    }
}

/* Evaluate the outputs if the inputs or the state changed; non-finite results are not taken.
 * The binding writes every output member of scratch (its other members are not read). */
static void update_outputs(FmuInstance *inst)
{
    const FmuVariable *v;
    rebuild_if_needed(inst);
    if (!inst->outputs_stale || inst->model == NULL) {
        return;
    }
    if (inst->interface == FMU_MODEL_EXCHANGE && (M(inst->mode) & (M(MODE_EVENT) | M(MODE_CONTINUOUS))) &&
        !fmu_me_sync(inst)) {
        return;
    }
    if (inst->binding->outputs(inst->model, inst->values, inst->fresh, inst->scratch, inst->msg) != MODEL_OK) {
        note_output_problem(inst, inst->msg);
        return;
    }
    v = non_finite_output(inst);
    if (v != NULL) {
        char problem[128];
        snprintf(problem, sizeof problem, "non-finite output %s = %g", v->name, *real_at(inst->scratch, v));
        note_output_problem(inst, problem);
        return;
    }
    copy_outputs(inst, inst->values, inst->scratch);
    inst->outputs_stale = 0;
    inst->reported[0] = '\0';
}

/* The variable of a value reference of the given type, or NULL after logging why not. */
static const FmuVariable *checked_variable(const FmuInstance *inst, unsigned vr, FmuType type, const char *call)
{
    const FmuVariable *v;
    if (vr >= inst->table->count) {
        fmu_log(inst, FMU_STATUS_ERROR, "%s: value reference %u is not a variable of %s (0 .. %u)", call, vr,
                inst->table->model_identifier, (unsigned)inst->table->count - 1u);
        return NULL;
    }
    v = &inst->table->variables[vr];
    if (v->type != type) {
        fmu_log(inst, FMU_STATUS_ERROR, "%s: value reference %u (%s) is a %s, not a %s", call, vr, v->name,
                type_name(v->type), type_name(type));
        return NULL;
    }
    return v;
}

FmuStatus fmu_begin_get(FmuInstance *inst, const unsigned vr[], size_t n, FmuType type, const void *out,
                        const char *call)
{
    size_t i;
    int outputs_needed = 0, states_needed = 0;
    if (n > 0 && (vr == NULL || out == NULL)) {
        return FMU_STATUS_ERROR;
    }
    for (i = 0; i < n; i++) {
        const FmuVariable *v;
        if (type == FMU_REAL && fmu_me_reference(inst, vr[i])) {
            states_needed = 1;
            continue;
        }
        v = checked_variable(inst, vr[i], type, call);
        if (v == NULL) {
            return FMU_STATUS_ERROR;
        }
        if (v->causality == FMU_OUTPUT) {
            outputs_needed = 1;
        }
    }
    if (outputs_needed) {
        update_outputs(inst);
    }
    if (states_needed) {
        fmu_me_refresh(inst);
    }
    return FMU_STATUS_OK;
}

double fmu_real(const FmuInstance *inst, unsigned vr)
{
    if (vr >= inst->table->count) {
        return fmu_me_real(inst, vr);  /* fmu_begin_get let only a state or a derivative through */
    }
    return *real_at(inst->values, &inst->table->variables[vr]);
}

int fmu_int(const FmuInstance *inst, unsigned vr)
{
    return *int_at(inst->values, &inst->table->variables[vr]);
}

const char *fmu_string(const FmuInstance *inst, unsigned vr)
{
    return *fmu_string_slot(inst->values, &inst->table->variables[vr]);
}

#define SETTABLE (M(MODE_INSTANTIATED) | M(MODE_INITIALISATION) | M(MODE_STEP) | M(MODE_EVENT) | M(MODE_CONTINUOUS))

FmuStatus fmu_begin_set(FmuInstance *inst, const unsigned vr[], size_t n, const void *in, const char *call)
{
    if (fmu_mode_refused(inst, SETTABLE, call)) {
        return FMU_STATUS_ERROR;
    }
    if (n > 0 && (vr == NULL || in == NULL)) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "NULL value reference or value array");
    }
    return FMU_STATUS_OK;
}

/* Whether a variable may be set now; logs why not. */
const FmuVariable *fmu_settable(FmuInstance *inst, unsigned vr, FmuType type, const char *call)
{
    const FmuVariable *v;
    if (fmu_me_reference(inst, vr)) {
        fmu_log(inst, FMU_STATUS_ERROR, "%s: value reference %u is a continuous state or its derivative: the "
                "solver sets the states through SetContinuousStates", call, vr);
        return NULL;
    }
    v = checked_variable(inst, vr, type, call);
    if (v == NULL) {
        return NULL;
    }
    if (v->causality == FMU_OUTPUT) {
        fmu_log(inst, FMU_STATUS_ERROR, "%s: %s is an output and cannot be set", call, v->name);
        return NULL;
    }
    if (v->causality == FMU_PARAMETER && inst->mode != MODE_INSTANTIATED && inst->mode != MODE_INITIALISATION) {
        fmu_log(inst, FMU_STATUS_ERROR, "%s: parameter %s is fixed after initialisation", call, v->name);
        return NULL;
    }
    return v;
}

static void mark_set(FmuInstance *inst, const FmuVariable *v)
{
    size_t row = (size_t)(v - inst->table->variables);
    inst->explicitly_set[row] = 1;
    if (v->causality == FMU_INPUT) {
        inst->fresh[row] = 1;
    } else {
        inst->parameters_changed = 1;
    }
    inst->outputs_stale = 1;
}

void fmu_put_real(FmuInstance *inst, const FmuVariable *v, double value)
{
    *real_at(inst->values, v) = value;
    mark_set(inst, v);
}

/* A discrete input changes in event mode only (set again to the value it has, it may be set in
 * continuous-time mode too: some masters set every input at every step). */
FmuStatus fmu_put_int(FmuInstance *inst, const FmuVariable *v, int value, const char *call)
{
    if (inst->mode == MODE_CONTINUOUS && v->causality == FMU_INPUT && *int_at(inst->values, v) != value) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "the discrete input %s = %d changes in event mode only, not "
                        "in continuous-time mode (it stays %d)", v->name, value, *int_at(inst->values, v));
    }
    *int_at(inst->values, v) = value;
    mark_set(inst, v);
    return FMU_STATUS_OK;
}

FmuStatus fmu_put_string(FmuInstance *inst, const FmuVariable *v, const char *value, const char *call)
{
    char *copy = fmu_copy_string(value);
    if (copy == NULL) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "out of memory setting %s", v->name);
    }
    free((void *)*fmu_string_slot(inst->values, v));
    *fmu_string_slot(inst->values, v) = copy;
    mark_set(inst, v);
    return FMU_STATUS_OK;
}

/* ---- resource location --------------------------------------------------------------------------- */

static int hex_value(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The part of a file: URI after the host, or NULL if it is no local file URI. */
static const char *uri_path(const char *uri)
{
    const char *p;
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
    return p;
}

/* A file: URI as a path (percent-decoded); NULL if it is no file URI. */
static char *path_of_uri(const char *uri)
{
    const char *p = uri_path(uri);
    char *path, *out;
    if (p == NULL) {
        return NULL;
    }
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

/* ---- life cycle ---------------------------------------------------------------------------------- */


void fmu_instance_free(FmuInstance *inst)
{
    if (inst == NULL) {
        return;
    }
    fmu_destroy_model(inst);
    if (inst->values != NULL) {
        fmu_free_owned_strings(inst->table, inst->values);
    }
    free(inst->values);
    free(inst->scratch);
    free(inst->explicitly_set);
    free(inst->fresh);
    free(inst->outputs);
    free(inst->output_offsets);
    free(inst->name);
    free(inst->resource_dir);
    fmu_me_free(inst);
    free(inst);
}

/* Allocates everything of an instance; 0 when out of memory (the caller frees what was made). */
static int allocate(FmuInstance *inst, const char *name, const char *resource_uri)
{
    const FmuVariableTable *table = inst->table;
    size_t i;
    inst->name = fmu_copy_string(name);
    inst->resource_dir = path_of_uri(resource_uri);
    inst->values = calloc(1, table->values_size);
    inst->scratch = calloc(1, table->values_size);
    inst->explicitly_set = calloc(1, table->count);
    inst->fresh = calloc(1, table->count);
    inst->outputs = calloc(table->count, sizeof *inst->outputs);
    inst->output_offsets = calloc(table->count, sizeof *inst->output_offsets);
    if (inst->name == NULL || inst->values == NULL || inst->scratch == NULL || inst->explicitly_set == NULL ||
        inst->fresh == NULL || inst->outputs == NULL || inst->output_offsets == NULL || !set_start_values(inst) ||
        !fmu_me_allocate(inst)) {
        return 0;
    }
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].causality == FMU_OUTPUT && table->variables[i].type == FMU_REAL) {
            inst->output_offsets[inst->output_count] = table->variables[i].offset;
            inst->outputs[inst->output_count++] = &table->variables[i];
        }
    }
    inst->real_output_count = inst->output_count;
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].causality == FMU_OUTPUT && table->variables[i].type != FMU_REAL) {
            inst->output_offsets[inst->output_count] = table->variables[i].offset;
            inst->outputs[inst->output_count++] = &table->variables[i];
        }
    }
    return 1;
}

FmuInstance *fmu_instance_new(const char *name, FmuInterface interface, const char *token,
                              const char *resource_uri, const FmuHost *host, const char *call)
{
    const FmuVariableTable *table = &FMU_VARIABLES;
    FmuInstance probe, *inst;
    memset(&probe, 0, sizeof probe);
    probe.table = table;
    probe.categories = ALL_CATEGORIES;
    probe.name = (char *)(name != NULL ? name : "?");
    probe.host = *host;
    if (name == NULL || name[0] == '\0') {
        fmu_log(&probe, FMU_STATUS_ERROR, "%s: the instance name is missing", call);
        return NULL;
    }
    if (interface == FMU_MODEL_EXCHANGE && !fmu_me_supported()) {
        fmu_log(&probe, FMU_STATUS_ERROR, "%s: %s is a co-simulation FMU; Model Exchange is not implemented", call,
                table->model_identifier);
        return NULL;
    }
    if (token == NULL || strcmp(token, table->guid) != 0) {
        fmu_log(&probe, FMU_STATUS_ERROR, "%s: GUID %s is not this binary's %s (modelDescription.xml and binary "
                "from different builds?)", call, token != NULL ? token : "(null)", table->guid);
        return NULL;
    }
    inst = calloc(1, sizeof *inst);
    if (inst == NULL) {
        fmu_log(&probe, FMU_STATUS_ERROR, "%s: out of memory", call);
        return NULL;
    }
    inst->table = table;
    inst->binding = &FMU_MODEL;
    inst->interface = interface;
    inst->host = *host;
    inst->categories = ALL_CATEGORIES;
    if (!allocate(inst, name, resource_uri)) {
        fmu_log(&probe, FMU_STATUS_ERROR, "%s: out of memory", call);
        fmu_instance_free(inst);
        return NULL;
    }
    inst->mode = MODE_INSTANTIATED;
    inst->parameters_changed = 1;
    inst->outputs_stale = 1;
    return inst;
}

/* ---- modes --------------------------------------------------------------------------------------- */

FmuStatus fmu_setup_experiment(FmuInstance *inst, double start_time, const char *call)
{
    if (fmu_mode_refused(inst, M(MODE_INSTANTIATED), call)) {
        return FMU_STATUS_ERROR;
    }
    if (!isfinite(start_time)) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "start time %g s is not finite", start_time);
    }
    inst->start_time = start_time;
    inst->last_time = start_time;
    inst->parameters_changed = 1;
    return FMU_STATUS_OK;
}

FmuStatus fmu_enter_initialisation(FmuInstance *inst, const char *call)
{
    if (fmu_mode_refused(inst, M(MODE_INSTANTIATED), call)) {
        return FMU_STATUS_ERROR;
    }
    inst->mode = MODE_INITIALISATION;
    return FMU_STATUS_OK;
}

FmuStatus fmu_exit_initialisation(FmuInstance *inst, const char *call)
{
    FmuContext context;
    void *model = NULL;
    if (fmu_mode_refused(inst, M(MODE_INITIALISATION), call)) {
        return FMU_STATUS_ERROR;
    }
    context = fmu_context_of(inst);
    if (inst->binding->create(&model, inst->values, &context, inst->msg) != MODEL_OK) {
        fmu_destroy_model(inst);
        snprintf(inst->failure, sizeof inst->failure, "initialisation failed: %s", inst->msg);
        inst->mode = MODE_ERROR;
        fmu_log(inst, FMU_STATUS_ERROR, "%s; every doStep will be refused", inst->failure);
        return FMU_STATUS_ERROR;
    }
    fmu_destroy_model(inst);
    inst->model = model;
    inst->binding->initial_inputs(inst->model, inst->values, &context);
    inst->failure[0] = '\0';
    inst->parameters_changed = 0;
    inst->outputs_stale = 1;
    inst->last_time = inst->start_time;
    inst->mode = inst->interface == FMU_MODEL_EXCHANGE ? MODE_EVENT : MODE_STEP;
    fmu_me_start(inst);
    return FMU_STATUS_OK;
}

FmuStatus fmu_terminate(FmuInstance *inst)
{
    inst->mode = MODE_TERMINATED;  /* any mode: many hosts terminate whatever happened before */
    return FMU_STATUS_OK;
}

FmuStatus fmu_reset(FmuInstance *inst, const char *call)
{
    fmu_destroy_model(inst);
    if (!set_start_values(inst)) {
        return fmu_fail(inst, FMU_STATUS_FATAL, call, "out of memory");
    }
    inst->mode = MODE_INSTANTIATED;
    inst->start_time = 0.0;
    inst->last_time = 0.0;
    inst->time = 0.0;
    inst->parameters_changed = 1;
    inst->outputs_stale = 1;
    inst->failure[0] = '\0';
    inst->reported[0] = '\0';
    return FMU_STATUS_OK;
}

/* ---- co-simulation ------------------------------------------------------------------------------- */

FmuStatus fmu_do_step(FmuInstance *inst, double t, double h, const char *call)
{
    char ts[32], hs[32];
    model_status status;
    if (inst->mode == MODE_ERROR) {
        fmu_log(inst, FMU_STATUS_ERROR, "doStep at t = %s s refused: %s", model_repr(ts, t), inst->failure);
        return FMU_STATUS_ERROR;
    }
    if (fmu_mode_refused(inst, M(MODE_STEP), call)) {
        return FMU_STATUS_ERROR;
    }
    if (inst->model == NULL) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "no model (a restored state without one?)");
    }
    status = inst->binding->step(inst->model, t, h, inst->values, inst->msg);
    if (status != MODEL_OK) {
        /* Times as a person writes them (15 digits: 0.001, not 0.0010000000000000009), as the Python
         * flavour does; formatted only when needed: it costs microseconds. */
        snprintf(ts, sizeof ts, "%.15g", t);
        snprintf(hs, sizeof hs, "%.15g", h);
        fmu_log(inst, FMU_STATUS_DISCARD, "doStep from t = %s s over h = %s s failed, state kept at t = %s s: %s: %s",
                ts, hs, ts, model_status_name(status), inst->msg);
        return FMU_STATUS_DISCARD;
    }
    memset(inst->fresh, 0, inst->table->count);
    inst->outputs_stale = 1;
    inst->last_time = t + h;
    return FMU_STATUS_OK;
}
