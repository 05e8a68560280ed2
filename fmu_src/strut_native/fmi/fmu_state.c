/* The FMU state of a native FMU, the same for every FMI version (see fmu_core.h): a copy of all
 * that evolves in an instance, and its serialisation.
 *
 * Serialised layout (native byte order, for the same build):
 *   u32 magic, u32 version, u32 guid length, guid bytes, u64 values size, u64 row count,
 *   u64 model state size, i32 mode, f64 start time, f64 last time, i32 has model,
 *   values bytes (string members zeroed), explicitly_set, fresh, model state, failure[NOTE_LEN],
 *   per String row: u32 length, bytes; f64 time (Model Exchange), u64 state count, the continuous
 *   states (f64 each); then u64 FNV-1a checksum of everything before it.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_core.h"

#define FMU_STATE_MAGIC 0x53464d55u /* "SFMU" */
#define SERIAL_MAGIC 0x53464d53u    /* "SFMS" */
#define SERIAL_VERSION 2u  /* 2: with the Model Exchange time and states */

typedef struct FmuState {
    unsigned magic;
    const FmuVariableTable *table;
    FmuMode mode;
    double start_time, last_time;
    unsigned char *values;         /* string members point into `strings` */
    char **strings;                /* by row, owned (NULL for other types) */
    unsigned char *explicitly_set;
    unsigned char *fresh;
    int has_model;
    unsigned char *model_state;
    char failure[NOTE_LEN];
    double time;                   /* Model Exchange: the time and the solver's states */
    double *x;
} FmuState;

static size_t model_state_size(const FmuInstance *inst)
{
    size_t n = inst->binding->state_size();
    return n > 0 ? n : 1;
}

/* ---- the one guard ------------------------------------------------------------------------------- */

/* The state if it is one of this FMU's; NULL after logging "<call>: <what> <model><tail>" if not. */
static FmuState *guard(const FmuInstance *inst, const void *state, const char *call, const char *what,
                       const char *tail)
{
    FmuState *s = (FmuState *)state;
    if (s == NULL || s->magic != FMU_STATE_MAGIC || s->table != inst->table) {
        fmu_fail(inst, FMU_STATUS_ERROR, call, "%s %s%s", what, inst->table->model_identifier, tail);
        return NULL;
    }
    return s;
}

/* ---- life cycle ---------------------------------------------------------------------------------- */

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
    free(state->x);
    free(state);
}

static FmuState *new_state(const FmuInstance *inst)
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
    state->model_state = calloc(1, model_state_size(inst));
    state->x = calloc(FMU_CONTINUOUS_STATES > 0 ? FMU_CONTINUOUS_STATES : 1, sizeof(double));
    if (state->values == NULL || state->strings == NULL || state->explicitly_set == NULL || state->fresh == NULL ||
        state->model_state == NULL || state->x == NULL) {
        free_state(state);
        return NULL;
    }
    return state;
}

/* Copies the instance into state (allocated by new_state); 0 when out of memory. */
static int capture(const FmuInstance *inst, FmuState *state)
{
    const FmuVariableTable *table = inst->table;
    size_t i;
    memcpy(state->values, inst->values, table->values_size);
    for (i = 0; i < table->count; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->type == FMU_STRING) {
            free(state->strings[i]);
            state->strings[i] = fmu_copy_string(*fmu_string_slot(inst->values, v));
            if (state->strings[i] == NULL) {
                return 0;
            }
            *fmu_string_slot(state->values, v) = state->strings[i];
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
    state->time = inst->time;
    memcpy(state->x, inst->x, FMU_CONTINUOUS_STATES * sizeof(double));
    return 1;
}

/* ---- restore ------------------------------------------------------------------------------------- */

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

/* The state's values with owned copies of its strings; NULL when out of memory. */
static unsigned char *copy_values(const FmuVariableTable *table, const FmuState *state)
{
    unsigned char *values = malloc(table->values_size);
    size_t i;
    int ok = 1;
    if (values == NULL) {
        return NULL;
    }
    memcpy(values, state->values, table->values_size);
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].type == FMU_STRING) {
            *fmu_string_slot(values, &table->variables[i]) = NULL;
        }
    }
    for (i = 0; i < table->count && ok; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->type == FMU_STRING) {
            *fmu_string_slot(values, v) = fmu_copy_string(state->strings[i]);
            ok = *fmu_string_slot(values, v) != NULL;
        }
    }
    if (!ok) {
        fmu_free_owned_strings(table, values);
        free(values);
        return NULL;
    }
    return values;
}

/* The instance's own model takes the state; if the model refuses it, the model is put back. */
static model_status set_in_place(FmuInstance *inst, const FmuState *state, char *msg)
{
    model_status status;
    unsigned char *before = malloc(model_state_size(inst));
    if (before == NULL) {
        return model_fail(msg, MODEL_INVALID_INPUT, "out of memory");
    }
    inst->binding->get_state(inst->model, before);
    status = inst->binding->set_state(inst->model, state->model_state, msg);
    if (status != MODEL_OK) {
        inst->binding->set_state(inst->model, before, inst->msg);
    }
    free(before);
    return status;
}

/* The model of the state: built anew (into *model) when the parameters or the start time differ, else the
 * instance's own; the instance's model is touched only once the state is known to be good. */
static model_status restore_model(FmuInstance *inst, const FmuState *state, const unsigned char *values,
                                  void **model, char *msg)
{
    model_status status;
    FmuContext context;
    *model = NULL;
    if (inst->model != NULL && same_parameters(inst->table, values, inst->values) &&
        inst->start_time == state->start_time) {
        return set_in_place(inst, state, msg);
    }
    context = fmu_context_of(inst);
    context.start_time = state->start_time;
    context.explicitly_set = state->explicitly_set;
    status = inst->binding->create(model, values, &context, msg);
    if (status == MODEL_OK) {
        status = inst->binding->set_state(*model, state->model_state, msg);
    }
    if (status != MODEL_OK && *model != NULL) {
        inst->binding->destroy(*model);
        *model = NULL;
    }
    return status;
}

/* Puts the instance into `state`; on failure the instance is as it was and msg says why. */
static model_status restore(FmuInstance *inst, const FmuState *state, char *msg)
{
    const FmuVariableTable *table = inst->table;
    void *model = NULL;
    model_status status = MODEL_OK;
    unsigned char *values = copy_values(table, state);
    if (values == NULL) {
        return model_fail(msg, MODEL_INVALID_INPUT, "out of memory");
    }
    if (state->has_model) {
        status = restore_model(inst, state, values, &model, msg);
    }
    if (status != MODEL_OK) {
        fmu_free_owned_strings(table, values);
        free(values);
        return status;
    }
    if (!state->has_model || model != NULL) {
        fmu_destroy_model(inst);
        inst->model = model;
    }
    fmu_free_owned_strings(table, inst->values);
    free(inst->values);
    inst->values = values;
    memcpy(inst->explicitly_set, state->explicitly_set, table->count);
    memcpy(inst->fresh, state->fresh, table->count);
    inst->mode = state->mode;
    inst->start_time = state->start_time;
    inst->last_time = state->last_time;
    memcpy(inst->failure, state->failure, sizeof inst->failure);
    inst->time = state->time;
    memcpy(inst->x, state->x, FMU_CONTINUOUS_STATES * sizeof(double));
    memcpy(inst->before, inst->values, table->values_size);
    inst->parameters_changed = 0;
    inst->outputs_stale = 1;
    return MODEL_OK;
}

/* ---- get, set, free ------------------------------------------------------------------------------ */

FmuStatus fmu_state_get(FmuInstance *inst, void **out, const char *call)
{
    FmuState *state;
    if (out == NULL) {
        return FMU_STATUS_ERROR;
    }
    state = (FmuState *)*out;
    if (state != NULL && guard(inst, state, call, "the state to overwrite is not one of", "") == NULL) {
        return FMU_STATUS_ERROR;
    }
    if (state == NULL) {
        state = new_state(inst);
    }
    if (state == NULL || !capture(inst, state)) {
        if (*out == NULL) {
            free_state(state);
        }
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "out of memory");
    }
    *out = state;
    return FMU_STATUS_OK;
}

FmuStatus fmu_state_set(FmuInstance *inst, const void *state, const char *call)
{
    const FmuState *s = guard(inst, state, call, "not a state of", "; the instance keeps the state it had");
    if (s == NULL) {
        return FMU_STATUS_ERROR;
    }
    if (restore(inst, s, inst->msg) != MODEL_OK) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "%s; the instance keeps the state it had", inst->msg);
    }
    return FMU_STATUS_OK;
}

FmuStatus fmu_state_free(FmuInstance *inst, void **state, const char *call)
{
    FmuState *s;
    if (state == NULL) {
        return FMU_STATUS_ERROR;
    }
    s = (FmuState *)*state;
    if (s != NULL && guard(inst, s, call, "not a state of", "") == NULL) {
        return FMU_STATUS_ERROR;
    }
    if (s != NULL) {
        s->magic = 0;
    }
    free_state(s);
    *state = NULL;
    return FMU_STATUS_OK;
}

/* ---- typed writer and reader --------------------------------------------------------------------- */

typedef struct Writer { unsigned char *p; size_t n, capacity; } Writer;

static void put(Writer *w, const void *data, size_t n)
{
    if (w->p != NULL && w->n + n <= w->capacity) {
        memcpy(w->p + w->n, data, n);
    }
    w->n += n;
}

static void put_u32(Writer *w, uint32_t value)
{
    put(w, &value, 4);
}

static void put_u64(Writer *w, uint64_t value)
{
    put(w, &value, 8);
}

static void put_i32(Writer *w, int32_t value)
{
    put(w, &value, 4);
}

static void put_f64(Writer *w, double value)
{
    put(w, &value, 8);
}

static void put_text(Writer *w, const char *text)
{
    uint32_t n = (uint32_t)strlen(text);
    put_u32(w, n);
    put(w, text, n);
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

static uint32_t take_u32(Reader *r)
{
    uint32_t value;
    take(r, &value, 4);
    return value;
}

static uint64_t take_u64(Reader *r)
{
    uint64_t value;
    take(r, &value, 8);
    return value;
}

static int32_t take_i32(Reader *r)
{
    int32_t value;
    take(r, &value, 4);
    return value;
}

static double take_f64(Reader *r)
{
    double value;
    take(r, &value, 8);
    return value;
}

/* A length-prefixed text as an owned string; NULL (and short_read) if it runs past the end. */
static char *take_text(Reader *r)
{
    uint32_t n = take_u32(r);
    char *text;
    if (r->short_read || r->at + n > r->n) {
        r->short_read = 1;
        return NULL;
    }
    text = malloc((size_t)n + 1);
    if (text != NULL) {
        take(r, text, n);
        text[n] = '\0';
    }
    return text;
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

/* ---- serialisation ------------------------------------------------------------------------------- */

/* The values with their string members zeroed (pointers mean nothing in another process). */
static void put_values(Writer *w, const FmuVariableTable *table, const unsigned char *values)
{
    unsigned char *copy = malloc(table->values_size);
    size_t i;
    if (copy == NULL) {
        put(w, values, table->values_size);
        return;
    }
    memcpy(copy, values, table->values_size);
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].type == FMU_STRING) {
            memset(copy + table->variables[i].offset, 0, sizeof(const char *));
        }
    }
    put(w, copy, table->values_size);
    free(copy);
}

static void write_state(const FmuInstance *inst, const FmuState *state, Writer *w)
{
    const FmuVariableTable *table = inst->table;
    size_t i;
    put_u32(w, SERIAL_MAGIC);
    put_u32(w, SERIAL_VERSION);
    put_text(w, table->guid);
    put_u64(w, table->values_size);
    put_u64(w, table->count);
    put_u64(w, inst->binding->state_size());
    put_i32(w, (int32_t)state->mode);
    put_f64(w, state->start_time);
    put_f64(w, state->last_time);
    put_i32(w, state->has_model);
    put_values(w, table, state->values);
    put(w, state->explicitly_set, table->count);
    put(w, state->fresh, table->count);
    put(w, state->model_state, inst->binding->state_size());
    put(w, state->failure, sizeof state->failure);
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].type == FMU_STRING) {
            put_text(w, state->strings[i]);
        }
    }
    put_f64(w, state->time);
    put_u64(w, FMU_CONTINUOUS_STATES);
    for (i = 0; i < FMU_CONTINUOUS_STATES; i++) {
        put_f64(w, state->x[i]);
    }
    put_u64(w, w->p != NULL && w->n <= w->capacity ? fnv1a(w->p, w->n) : 0);
}

FmuStatus fmu_state_size(FmuInstance *inst, const void *state, size_t *size, const char *call)
{
    const FmuState *s;
    Writer w = {NULL, 0, 0};
    if (size == NULL) {
        return FMU_STATUS_ERROR;
    }
    s = guard(inst, state, call, "not a state of", "");
    if (s == NULL) {
        return FMU_STATUS_ERROR;
    }
    write_state(inst, s, &w);
    *size = w.n;
    return FMU_STATUS_OK;
}

FmuStatus fmu_state_serialize(FmuInstance *inst, const void *state, unsigned char *buffer, size_t size,
                              const char *call)
{
    const FmuState *s;
    Writer w;
    if (buffer == NULL) {
        return FMU_STATUS_ERROR;
    }
    s = guard(inst, state, call, "not a state of", "");
    if (s == NULL) {
        return FMU_STATUS_ERROR;
    }
    w.p = buffer;
    w.n = 0;
    w.capacity = size;
    write_state(inst, s, &w);
    if (w.n > size) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "buffer of %lu bytes is smaller than the %lu the state needs "
                        "(the serialised state size)", (unsigned long)size, (unsigned long)w.n);
    }
    return FMU_STATUS_OK;
}

/* NULL if the header (magic, version, GUID, checksum, layout) is this build's, else why not. */
static const char *check_header(const FmuInstance *inst, Reader *r, char *why, size_t why_size)
{
    const FmuVariableTable *table = inst->table;
    uint32_t magic = take_u32(r), version = take_u32(r);
    uint64_t checksum, values_size, count, model_size;
    char *guid;
    if (magic != SERIAL_MAGIC || version != SERIAL_VERSION) {
        snprintf(why, why_size, "it is no native FMU state (magic 0x%08lx, version %lu)", (unsigned long)magic,
                 (unsigned long)version);
        return why;
    }
    guid = take_text(r);
    if (guid == NULL || strcmp(guid, table->guid) != 0) {
        snprintf(why, why_size, "it belongs to the FMU with GUID %.128s, not to this %s (%s)",
                 guid != NULL ? guid : "(cut short)", table->model_identifier, table->guid);
        free(guid);
        return why;
    }
    free(guid);
    memcpy(&checksum, r->p + r->n - 8, 8);
    if (fnv1a(r->p, r->n - 8) != checksum) {
        return "its checksum does not match (damaged or cut short)";
    }
    values_size = take_u64(r);
    count = take_u64(r);
    model_size = take_u64(r);
    if (values_size != table->values_size || count != table->count || model_size != inst->binding->state_size()) {
        return "its layout does not match this build";
    }
    return NULL;
}

/* The body after the header into a new state; 0 if it is malformed (state freed by the caller). */
static int read_body(const FmuInstance *inst, Reader *r, FmuState *state)
{
    const FmuVariableTable *table = inst->table;
    int32_t mode = take_i32(r), has_model;
    size_t i;
    state->start_time = take_f64(r);
    state->last_time = take_f64(r);
    has_model = take_i32(r);
    take(r, state->values, table->values_size);
    take(r, state->explicitly_set, table->count);
    take(r, state->fresh, table->count);
    take(r, state->model_state, inst->binding->state_size());
    take(r, state->failure, sizeof state->failure);
    state->failure[sizeof state->failure - 1] = '\0';
    for (i = 0; i < table->count; i++) {
        if (table->variables[i].type == FMU_STRING) {
            *fmu_string_slot(state->values, &table->variables[i]) = NULL;
        }
    }
    for (i = 0; i < table->count && !r->short_read; i++) {
        const FmuVariable *v = &table->variables[i];
        if (v->type == FMU_STRING) {
            state->strings[i] = take_text(r);
            *fmu_string_slot(state->values, v) = state->strings[i];
        }
    }
    state->time = take_f64(r);
    if (take_u64(r) != FMU_CONTINUOUS_STATES) {
        return 0;
    }
    for (i = 0; i < FMU_CONTINUOUS_STATES; i++) {
        state->x[i] = take_f64(r);
    }
    if (r->short_read || r->at + 8 != r->n || mode < MODE_INSTANTIATED || mode >= MODE_COUNT ||
        (has_model != 0 && has_model != 1) || ((mode == MODE_STEP || mode == MODE_EVENT ||
                                                 mode == MODE_CONTINUOUS) && !has_model)) {
        return 0;
    }
    state->mode = (FmuMode)mode;
    state->has_model = has_model;
    return 1;
}

FmuStatus fmu_state_deserialize(FmuInstance *inst, const unsigned char *buffer, size_t size, void **out,
                                const char *call)
{
    char why[256];
    const char *problem;
    Reader r;
    FmuState *state;
    if (out == NULL) {
        return FMU_STATUS_ERROR;
    }
    if (buffer == NULL || size < 20) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "%lu bytes are not a serialised state of %s",
                        (unsigned long)size, inst->table->model_identifier);
    }
    r.p = buffer;
    r.n = size;
    r.at = 0;
    r.short_read = 0;
    problem = check_header(inst, &r, why, sizeof why);
    if (problem != NULL) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "cannot read the serialised FMU state: %s", problem);
    }
    state = new_state(inst);
    if (state == NULL) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "out of memory");
    }
    if (!read_body(inst, &r, state)) {
        free_state(state);
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "cannot read the serialised FMU state: malformed");
    }
    *out = state;
    return FMU_STATUS_OK;
}
