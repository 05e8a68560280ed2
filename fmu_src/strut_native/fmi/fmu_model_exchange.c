/* Model Exchange of the native FMUs, the same for every FMI version (see fmu_core.h).
 *
 * The master's solver integrates the continuous states the binding names; the core keeps them
 * (inst->x) and puts them into the model, at the current inputs, before every evaluation. Events:
 * the discrete inputs (the valve commands) change in event mode only; a delayed valve switch is a
 * state event (an indicator of the binding's crosses zero); a binding may also name a time event;
 * the jumps of the continuous inputs at an event are handled against the values of the last
 * completed step (inst->before). A failed evaluation is an Error naming the quantity and its
 * value; a failed event leaves the model as it was before it.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_core.h"

#define ME_MODES (M(MODE_EVENT) | M(MODE_CONTINUOUS))

int fmu_me_supported(void)
{
    return FMU_CONTINUOUS_STATES > 0 && FMU_MODEL.me_get_states != NULL && FMU_MODEL.me_set_states != NULL &&
           FMU_MODEL.me_nominals != NULL && FMU_MODEL.me_derivatives != NULL;
}

int fmu_me_allocate(FmuInstance *inst)
{
    size_t n = FMU_CONTINUOUS_STATES > 0 ? FMU_CONTINUOUS_STATES : 1;
    inst->x = calloc(n, sizeof(double));
    inst->dx = calloc(n, sizeof(double));
    inst->before = calloc(1, inst->table->values_size);
    inst->model_backup = calloc(1, inst->binding->state_size() > 0 ? inst->binding->state_size() : 1);
    return inst->x != NULL && inst->dx != NULL && inst->before != NULL && inst->model_backup != NULL;
}

void fmu_me_free(FmuInstance *inst)
{
    free(inst->x);
    free(inst->dx);
    free(inst->before);
    free(inst->model_backup);
}

/* The string members of before are never read: a plain copy of the values will do. */
static void remember_values(FmuInstance *inst)
{
    memcpy(inst->before, inst->values, inst->table->values_size);
}

void fmu_me_start(FmuInstance *inst)
{
    inst->time = inst->start_time;
    if (fmu_me_supported() && inst->model != NULL) {
        inst->binding->me_get_states(inst->model, inst->values, inst->x);
    }
    remember_values(inst);
}

int fmu_me_sync(FmuInstance *inst)
{
    if (inst->binding->me_set_states(inst->model, inst->values, inst->x, inst->msg) != MODEL_OK) {
        fmu_log(inst, FMU_STATUS_ERROR, "at t = %.17g s: %s", inst->time, inst->msg);
        return 0;
    }
    return 1;
}

/* In co-simulation the states are the model's own; in Model Exchange the solver's. */
void fmu_me_refresh(FmuInstance *inst)
{
    if (inst->model == NULL) {
        return;
    }
    if (inst->interface == FMU_CO_SIMULATION || !(ME_MODES & M(inst->mode))) {
        inst->binding->me_get_states(inst->model, inst->values, inst->x);
    } else if (!fmu_me_sync(inst)) {
        return;
    }
    if (inst->binding->me_derivatives(inst->model, inst->values, inst->dx, inst->msg) != MODEL_OK) {
        fmu_log(inst, FMU_STATUS_WARNING, "derivatives held at their last values: %s", inst->msg);
    }
}

double fmu_me_real(const FmuInstance *inst, unsigned vr)
{
    size_t i = vr - inst->table->count;
    return i < FMU_CONTINUOUS_STATES ? inst->x[i] : inst->dx[i - FMU_CONTINUOUS_STATES];
}

/* Error (logged) unless this is a Model Exchange instance in one of the modes. */
static int me_refused(const FmuInstance *inst, unsigned modes, const char *call)
{
    if (inst->interface != FMU_MODEL_EXCHANGE) {
        fmu_log(inst, FMU_STATUS_ERROR, "%s: this instance is a co-simulation one (instantiated as such)", call);
        return 1;
    }
    return fmu_mode_refused(inst, modes, call);
}

static int count_refused(const FmuInstance *inst, size_t n, size_t expected, const void *array, const char *call)
{
    if (n != expected || (n > 0 && array == NULL)) {
        fmu_log(inst, FMU_STATUS_ERROR, "%s: %lu values asked for, %s has %lu", call, (unsigned long)n,
                inst->table->model_identifier, (unsigned long)expected);
        return 1;
    }
    return 0;
}

FmuStatus fmu_me_enter_event_mode(FmuInstance *inst, const char *call)
{
    if (me_refused(inst, ME_MODES, call)) {
        return FMU_STATUS_ERROR;
    }
    inst->mode = MODE_EVENT;
    return FMU_STATUS_OK;
}

FmuStatus fmu_me_enter_continuous_mode(FmuInstance *inst, const char *call)
{
    if (me_refused(inst, M(MODE_EVENT), call)) {
        return FMU_STATUS_ERROR;
    }
    inst->mode = MODE_CONTINUOUS;
    inst->event_changed = 0;
    remember_values(inst);
    return FMU_STATUS_OK;
}

/* Whether an input differs from its value at the last completed step or event: the derivatives
 * jump with it, so the solver must restart from the event even where no state changed. */
static int inputs_jumped(const FmuInstance *inst)
{
    size_t i;
    for (i = 0; i < inst->table->count; i++) {
        const FmuVariable *v = &inst->table->variables[i];
        size_t size = v->type == FMU_REAL ? sizeof(double) : sizeof(int);
        if (v->causality == FMU_INPUT && v->type != FMU_STRING &&
            memcmp(inst->values + v->offset, inst->before + v->offset, size) != 0) {
            return 1;
        }
    }
    return 0;
}

/* One event iteration: the model takes the discrete inputs and the jumps; the states it changed
 * are the solver's from now on. On failure the model is as before and the call is an Error.
 * valuesOfContinuousStatesChanged is set where an input jumped too: a master that restarts its
 * solver only on that flag (Reference-FMUs' fmusim) would integrate on across the jump. */
FmuStatus fmu_me_new_discrete_states(FmuInstance *inst, FmuEventInfo *info, const char *call)
{
    double next = INFINITY;
    char spare[MODEL_MSG_LEN];
    size_t i;
    if (me_refused(inst, M(MODE_EVENT), call) || info == NULL || !fmu_me_sync(inst)) {
        return FMU_STATUS_ERROR;
    }
    memset(info, 0, sizeof *info);
    if (inst->binding->me_event != NULL) {
        inst->binding->get_state(inst->model, inst->model_backup);
        if (inst->binding->me_event(inst->model, inst->time, inst->before, inst->values, &next,
                                    &info->new_discrete_states_needed, inst->msg) != MODEL_OK) {
            inst->binding->set_state(inst->model, inst->model_backup, spare);
            return fmu_fail(inst, FMU_STATUS_ERROR, call, "event at t = %.17g s: %s", inst->time, inst->msg);
        }
    }
    inst->binding->me_get_states(inst->model, inst->values, inst->dx);  /* dx: scratch for the new states */
    inst->event_changed |= inputs_jumped(inst);
    for (i = 0; i < FMU_CONTINUOUS_STATES; i++) {
        inst->event_changed |= memcmp(&inst->dx[i], &inst->x[i], sizeof(double)) != 0;
        inst->x[i] = inst->dx[i];
    }
    /* Said at every step of the iteration, not only at the one that changed them: a master may
     * read the flag of the last step only (the jump is taken a step before the switches). */
    info->values_changed = inst->event_changed;
    info->next_event_defined = isfinite(next);
    info->next_event_time = info->next_event_defined ? next : 0.0;
    remember_values(inst);
    inst->outputs_stale = 1;
    return FMU_STATUS_OK;
}

FmuStatus fmu_me_completed_step(FmuInstance *inst, int *enter_event, int *terminate, const char *call)
{
    if (me_refused(inst, M(MODE_CONTINUOUS), call)) {
        return FMU_STATUS_ERROR;
    }
    if (enter_event != NULL) {
        *enter_event = 0;  /* every event of these models is a time or state event the master sees */
    }
    if (terminate != NULL) {
        *terminate = 0;
    }
    remember_values(inst);
    return FMU_STATUS_OK;
}

FmuStatus fmu_me_set_time(FmuInstance *inst, double t, const char *call)
{
    if (me_refused(inst, ME_MODES, call)) {
        return FMU_STATUS_ERROR;
    }
    if (!isfinite(t)) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "time %g s is not finite", t);
    }
    inst->time = t;
    inst->outputs_stale = 1;
    return FMU_STATUS_OK;
}

FmuStatus fmu_me_set_states(FmuInstance *inst, const double x[], size_t n, const char *call)
{
    size_t i;
    if (me_refused(inst, M(MODE_CONTINUOUS), call) || count_refused(inst, n, FMU_CONTINUOUS_STATES, x, call)) {
        return FMU_STATUS_ERROR;
    }
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i])) {
            return fmu_fail(inst, FMU_STATUS_ERROR, call, "continuous state %lu = %g is not finite; the states stay "
                            "as they were", (unsigned long)i, x[i]);
        }
    }
    memcpy(inst->x, x, n * sizeof(double));
    inst->outputs_stale = 1;
    return FMU_STATUS_OK;
}

FmuStatus fmu_me_get_states(FmuInstance *inst, double x[], size_t n, const char *call)
{
    if (me_refused(inst, ME_MODES | M(MODE_INITIALISATION), call) ||
        count_refused(inst, n, FMU_CONTINUOUS_STATES, x, call)) {
        return FMU_STATUS_ERROR;
    }
    if (inst->mode == MODE_INITIALISATION) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "the states are known once initialisation mode is left");
    }
    memcpy(x, inst->x, n * sizeof(double));
    return FMU_STATUS_OK;
}

FmuStatus fmu_me_nominals(FmuInstance *inst, double x[], size_t n, const char *call)
{
    size_t i;
    if (count_refused(inst, n, FMU_CONTINUOUS_STATES, x, call)) {
        return FMU_STATUS_ERROR;
    }
    if (inst->model == NULL) {
        for (i = 0; i < n; i++) {
            x[i] = 1.0;  /* before the model is built the standard's default */
        }
        return FMU_STATUS_OK;
    }
    inst->binding->me_nominals(inst->model, x);
    return FMU_STATUS_OK;
}

FmuStatus fmu_me_derivatives(FmuInstance *inst, double dx[], size_t n, const char *call)
{
    if (me_refused(inst, ME_MODES, call) || count_refused(inst, n, FMU_CONTINUOUS_STATES, dx, call) ||
        !fmu_me_sync(inst)) {
        return FMU_STATUS_ERROR;
    }
    if (inst->binding->me_derivatives(inst->model, inst->values, dx, inst->msg) != MODEL_OK) {
        return fmu_fail(inst, FMU_STATUS_ERROR, call, "at t = %.17g s: %s", inst->time, inst->msg);
    }
    return FMU_STATUS_OK;
}

FmuStatus fmu_me_event_indicators(FmuInstance *inst, double z[], size_t n, const char *call)
{
    if (me_refused(inst, ME_MODES, call) || count_refused(inst, n, FMU_EVENT_INDICATORS, z, call)) {
        return FMU_STATUS_ERROR;
    }
    if (n > 0) {
        if (!fmu_me_sync(inst)) {
            return FMU_STATUS_ERROR;
        }
        if (inst->binding->me_event_indicators(inst->model, inst->time, inst->values, z, inst->msg) != MODEL_OK) {
            return fmu_fail(inst, FMU_STATUS_ERROR, call, "at t = %.17g s: %s", inst->time, inst->msg);
        }
    }
    return FMU_STATUS_OK;
}
