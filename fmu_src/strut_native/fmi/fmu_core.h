/* The version-neutral core of the native FMUs: what every FMI interface and version shares.
 *
 * One instance (fmu_instance.c): modes and their checks, values through the variable table,
 * logging, the resource location. One FMU state (fmu_state.c): capture, restore, serialisation.
 * The ABI files (fmi2_abi.c, fmi3_abi.c) are thin: they translate their version's types and
 * statuses to these calls and nothing else. Statuses here have the numbers both FMI 2 and FMI 3
 * give them (OK 0, Warning 1, Discard 2, Error 3, Fatal 4), so an ABI casts them.
 */
#ifndef STRUT_FMU_CORE_H
#define STRUT_FMU_CORE_H

#include <stddef.h>

#include "fmu_layer.h"

typedef enum {
    FMU_STATUS_OK = 0,
    FMU_STATUS_WARNING = 1,
    FMU_STATUS_DISCARD = 2,
    FMU_STATUS_ERROR = 3,
    FMU_STATUS_FATAL = 4
} FmuStatus;

/* The numbers are part of the serialised FMU state: new modes go at the end. */
typedef enum {
    MODE_INSTANTIATED = 0,
    MODE_INITIALISATION,
    MODE_STEP,        /* co-simulation: between steps */
    MODE_TERMINATED,
    MODE_ERROR,       /* initialisation failed */
    MODE_EVENT,       /* model exchange */
    MODE_CONTINUOUS,  /* model exchange */
    MODE_COUNT
} FmuMode;

#define M(mode) (1u << (mode))
#define ANY_MODE ((1u << MODE_COUNT) - 1u)

typedef enum { FMU_CO_SIMULATION = 0, FMU_MODEL_EXCHANGE } FmuInterface;

#define NOTE_LEN (MODEL_MSG_LEN + 128) /* a model message with a prefix */

typedef struct FmuInstance FmuInstance;

/* The ABI's bridge to its host's logger: the message is final (every '%' already doubled). */
typedef void (*FmuLogSink)(const FmuInstance *inst, FmuStatus status, const char *category, const char *message);

/* What an ABI hands over to make an instance. */
typedef struct FmuHost {
    FmuLogSink sink;
    void *logger;        /* the host's callback, for the sink to call */
    void *environment;   /* passed back to the host's callback */
    int logging_on;
} FmuHost;

struct FmuInstance {
    const FmuVariableTable *table;
    const FmuModel *binding;
    FmuInterface interface;
    FmuHost host;
    unsigned categories;           /* bit i: log category i is logged */
    char *name;
    char *resource_dir;
    FmuMode mode;
    double start_time;
    double last_time;              /* co-simulation: the end of the last successful step */
    unsigned char *values;         /* the binding's values struct */
    unsigned char *scratch;        /* outputs being evaluated */
    unsigned char *explicitly_set; /* by row */
    unsigned char *fresh;          /* by row: inputs set since the last step */
    const FmuVariable **outputs;   /* the outputs' variables, the Real ones first */
    size_t *output_offsets;        /* and their offsets in values: the hot path reads these */
    size_t output_count, real_output_count;
    void *model;
    int parameters_changed;        /* before initialisation: the model lags the parameters */
    int outputs_stale;
    char failure[NOTE_LEN];        /* why initialisation failed ("" if it did not) */
    char reported[NOTE_LEN];       /* the last output problem warned about */
    char msg[MODEL_MSG_LEN];
    /* Model Exchange (fmu_model_exchange.c) */
    double time;                   /* the time the master set */
    double *x;                     /* the continuous states the solver integrates */
    double *dx;                    /* their derivatives, for GetReal of a der(...) variable */
    unsigned char *before;         /* the values at the last completed step or event: their jumps */
    unsigned char *model_backup;   /* the model's state before an event, to put back if it fails */
    int event_changed;             /* this event mode's iterations changed a state or took a jump */
};

/* What an event iteration tells the master (the members of FMI's event info). */
typedef struct FmuEventInfo {
    int new_discrete_states_needed, terminate, nominals_changed, values_changed, next_event_defined;
    double next_event_time;
} FmuEventInfo;

/* The counts of the model description (generated with the table; 0 for a co-simulation-only FMU). */
FMU_INTERNAL extern const size_t FMU_CONTINUOUS_STATES;
FMU_INTERNAL extern const size_t FMU_EVENT_INDICATORS;

/* The LogCategories of modelDescription.xml, generated with the variable table from the one list
 * in cosim/fmu/model_description.py: the four of the statuses Warning, Discard, Error, Fatal in
 * that order, then logAll. FMU_LOG_CATEGORY_LIST names them all for messages. */
FMU_INTERNAL extern const char *const FMU_LOG_CATEGORIES[];
FMU_INTERNAL extern const unsigned FMU_LOG_CATEGORY_COUNT;
FMU_INTERNAL extern const char FMU_LOG_CATEGORY_LIST[];

/* ---- the instance (fmu_instance.c) ---- */

/* NULL after logging why (through host) if the name or the token is wrong or memory is short. */
FMU_INTERNAL FmuInstance *fmu_instance_new(const char *name, FmuInterface interface, const char *token,
                                           const char *resource_uri, const FmuHost *host, const char *call);
FMU_INTERNAL void fmu_instance_free(FmuInstance *inst);

FMU_INTERNAL void fmu_log(const FmuInstance *inst, FmuStatus status, const char *format, ...);
/* Logs "<call>: <message>" and returns status. */
FMU_INTERNAL FmuStatus fmu_fail(const FmuInstance *inst, FmuStatus status, const char *call, const char *format,
                                ...);
/* 1 after logging an error unless the instance is in one of the allowed modes (a mask of M(mode)). */
FMU_INTERNAL int fmu_mode_refused(const FmuInstance *inst, unsigned allowed, const char *call);

FMU_INTERNAL FmuStatus fmu_set_debug_logging(FmuInstance *inst, int logging_on, size_t n,
                                             const char *const categories[], const char *call);
FMU_INTERNAL FmuStatus fmu_setup_experiment(FmuInstance *inst, double start_time, const char *call);
FMU_INTERNAL FmuStatus fmu_enter_initialisation(FmuInstance *inst, const char *call);
FMU_INTERNAL FmuStatus fmu_exit_initialisation(FmuInstance *inst, const char *call);
FMU_INTERNAL FmuStatus fmu_terminate(FmuInstance *inst);
FMU_INTERNAL FmuStatus fmu_reset(FmuInstance *inst, const char *call);

/* Getting: fmu_begin_get checks every reference against the type (logging why not) and brings
 * the outputs up to date if one is asked for; then fmu_real/fmu_int/fmu_string read by reference. */
FMU_INTERNAL FmuStatus fmu_begin_get(FmuInstance *inst, const unsigned vr[], size_t n, FmuType type,
                                     const void *out, const char *call);
FMU_INTERNAL double fmu_real(const FmuInstance *inst, unsigned vr);
FMU_INTERNAL int fmu_int(const FmuInstance *inst, unsigned vr);
FMU_INTERNAL const char *fmu_string(const FmuInstance *inst, unsigned vr);

/* Setting: fmu_begin_set checks the mode and the arrays; fmu_settable checks one reference (the
 * row, or NULL after logging why not); fmu_put_* write it and mark it set. */
FMU_INTERNAL FmuStatus fmu_begin_set(FmuInstance *inst, const unsigned vr[], size_t n, const void *in,
                                     const char *call);
FMU_INTERNAL const FmuVariable *fmu_settable(FmuInstance *inst, unsigned vr, FmuType type, const char *call);
FMU_INTERNAL void fmu_put_real(FmuInstance *inst, const FmuVariable *v, double value);
FMU_INTERNAL FmuStatus fmu_put_int(FmuInstance *inst, const FmuVariable *v, int value, const char *call);
FMU_INTERNAL FmuStatus fmu_put_string(FmuInstance *inst, const FmuVariable *v, const char *value,
                                      const char *call);

/* Co-simulation: one step from t over h (Discard with the state kept when the physics refuses it). */
FMU_INTERNAL FmuStatus fmu_do_step(FmuInstance *inst, double t, double h, const char *call);

/* ---- Model Exchange (fmu_model_exchange.c) ---- */
FMU_INTERNAL int fmu_me_supported(void);
FMU_INTERNAL int fmu_me_allocate(FmuInstance *inst);  /* 0 when out of memory */
FMU_INTERNAL void fmu_me_free(FmuInstance *inst);
FMU_INTERNAL void fmu_me_start(FmuInstance *inst);     /* at the exit of initialisation */
FMU_INTERNAL int fmu_me_sync(FmuInstance *inst);       /* the solver's states into the model; 0 if refused */
/* A state or derivative vr; inline, the range first: it is false for every variable of the table,
 * and each get and set asks. */
static inline int fmu_me_reference(const FmuInstance *inst, unsigned vr)
{
    return vr >= inst->table->count && vr < inst->table->count + 2 * FMU_CONTINUOUS_STATES && fmu_me_supported();
}
FMU_INTERNAL void fmu_me_refresh(FmuInstance *inst);  /* states and derivatives for GetReal */
FMU_INTERNAL double fmu_me_real(const FmuInstance *inst, unsigned vr);
FMU_INTERNAL FmuStatus fmu_me_enter_event_mode(FmuInstance *inst, const char *call);
FMU_INTERNAL FmuStatus fmu_me_new_discrete_states(FmuInstance *inst, FmuEventInfo *info, const char *call);
FMU_INTERNAL FmuStatus fmu_me_enter_continuous_mode(FmuInstance *inst, const char *call);
FMU_INTERNAL FmuStatus fmu_me_completed_step(FmuInstance *inst, int *enter_event, int *terminate, const char *call);
FMU_INTERNAL FmuStatus fmu_me_set_time(FmuInstance *inst, double t, const char *call);
FMU_INTERNAL FmuStatus fmu_me_set_states(FmuInstance *inst, const double x[], size_t n, const char *call);
FMU_INTERNAL FmuStatus fmu_me_get_states(FmuInstance *inst, double x[], size_t n, const char *call);
FMU_INTERNAL FmuStatus fmu_me_nominals(FmuInstance *inst, double x[], size_t n, const char *call);
FMU_INTERNAL FmuStatus fmu_me_derivatives(FmuInstance *inst, double dx[], size_t n, const char *call);
FMU_INTERNAL FmuStatus fmu_me_event_indicators(FmuInstance *inst, double z[], size_t n, const char *call);

/* ---- shared helpers (fmu_instance.c) ---- */
FMU_INTERNAL char *fmu_copy_string(const char *text);
FMU_INTERNAL void fmu_free_owned_strings(const FmuVariableTable *table, unsigned char *values);
FMU_INTERNAL FmuContext fmu_context_of(const FmuInstance *inst);
FMU_INTERNAL void fmu_destroy_model(FmuInstance *inst);
FMU_INTERNAL const char **fmu_string_slot(unsigned char *values, const FmuVariable *v);

/* ---- the FMU state (fmu_state.c) ---- */
FMU_INTERNAL FmuStatus fmu_state_get(FmuInstance *inst, void **state, const char *call);
FMU_INTERNAL FmuStatus fmu_state_set(FmuInstance *inst, const void *state, const char *call);
FMU_INTERNAL FmuStatus fmu_state_free(FmuInstance *inst, void **state, const char *call);
FMU_INTERNAL FmuStatus fmu_state_size(FmuInstance *inst, const void *state, size_t *size, const char *call);
FMU_INTERNAL FmuStatus fmu_state_serialize(FmuInstance *inst, const void *state, unsigned char *buffer, size_t size,
                                           const char *call);
FMU_INTERNAL FmuStatus fmu_state_deserialize(FmuInstance *inst, const unsigned char *buffer, size_t size,
                                             void **state, const char *call);

#endif
