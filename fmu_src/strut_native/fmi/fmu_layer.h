/* The binding interface of the native FMUs: what a model gives the generic FMI layer.
 *
 * The layer is a version-neutral core (fmu_core.h: the instance in fmu_instance.c, the FMU state
 * in fmu_state.c) under thin ABI files (fmi2_abi.c; fmi3_abi.c): instances, modes and their
 * checks, logging, get/set by value reference through the variable table, FMU state and its
 * serialisation are written once. What differs between FMUs comes from two places, both linked
 * into each FMU's binary exactly once:
 *
 *  - FMU_VARIABLES, the variable table, generated at build time by cosim/fmu/native_codegen.py
 *    from fmu_src/strut_fmi/table.py (the same table the Python flavour registers from). Each row
 *    says where the variable's value lives in the binding's values struct (an offsetof).
 *  - FMU_MODEL, the binding (strut_fmu.c, rig_fmu.c): how to build the physics from the values,
 *    step it, evaluate the outputs and copy its state.
 *
 * Only the fmi* functions are exported (build with -fvisibility=hidden; the FMI headers mark
 * them for export). There is no global mutable state: everything lives in the instance.
 */
#ifndef STRUT_FMU_LAYER_H
#define STRUT_FMU_LAYER_H

#include <stddef.h>

#include "model_status.h"

typedef enum { FMU_REAL = 0, FMU_INTEGER, FMU_BOOLEAN, FMU_STRING } FmuType;
typedef enum { FMU_INPUT = 0, FMU_OUTPUT, FMU_PARAMETER } FmuCausality;

/* Start values by type (the member of the variable's type is used). */
typedef struct FmuStart {
    double real;
    int integer;  /* Integer and Boolean */
    const char *string;
} FmuStart;

/* One row of the variable table. The value lives at `offset` in the binding's values struct:
 * a double (Real), an int (Integer, Boolean) or a const char * (String, owned by the instance). */
typedef struct FmuVariable {
    unsigned value_reference;
    const char *name;
    FmuType type;
    FmuCausality causality;
    size_t offset;
    FmuStart start;
} FmuVariable;

typedef struct FmuVariableTable {
    const char *model_identifier;
    const char *guid;
    size_t values_size;  /* sizeof the binding's values struct */
    size_t count;        /* rows; row i has value reference i */
    const FmuVariable *variables;
} FmuVariableTable;

/* What a binding gets to read while it builds its model: the start time, where the FMU's
 * resources are, and which variables the master set (the others hold their start values). */
typedef struct FmuContext {
    const FmuVariableTable *table;
    double start_time;
    const char *resource_dir;          /* NULL if the host gave no usable resource location */
    const unsigned char *explicitly_set;  /* by table row */
} FmuContext;

/* The binding of one FMU onto its physics. Every function that can fail writes a message naming
 * the quantity and the value into msg (MODEL_MSG_LEN bytes) and returns its status. */
typedef struct FmuModel {
    size_t (*state_size)(void);  /* bytes of the model's state blob */
    /* Build the model from the parameter and input values at the start time. */
    model_status (*create)(void **model, const void *values, const FmuContext *context, char *msg);
    void (*destroy)(void *model);
    /* Inputs the master has not set by the end of initialisation get their values from the model. */
    void (*initial_inputs)(const void *model, void *values, const FmuContext *context);
    /* Outputs at the model's state and the inputs in values, written into result's output members.
     * fresh (by table row) marks the inputs set since the last step. */
    model_status (*outputs)(const void *model, const void *values, const unsigned char *fresh, void *result,
                            char *msg);
    /* Advance from t to t + h; on error the state stays as it was at t. */
    model_status (*step)(void *model, double t, double h, const void *values, char *msg);
    void (*get_state)(const void *model, void *blob);
    model_status (*set_state)(void *model, const void *blob, char *msg);  /* refuses a malformed blob */

    /* Model Exchange: optional, appended. A binding that leaves them out (NULL) is co-simulation only.
     * The counts are the generated FMU_CONTINUOUS_STATES and FMU_EVENT_INDICATORS of the table. */
    /* The continuous states as the model holds them, at the inputs in values. */
    void (*me_get_states)(const void *model, const void *values, double x[]);
    /* The solver's states into the model, at the inputs in values; refuses non-finite ones. */
    model_status (*me_set_states)(void *model, const void *values, const double x[], char *msg);
    void (*me_nominals)(const void *model, double nominal[]);
    model_status (*me_derivatives)(const void *model, const void *values, double dx[], char *msg);
    /* The event indicators at time t, the model's state and the inputs in values. NULL: none. */
    model_status (*me_event_indicators)(const void *model, double t, const void *values, double z[], char *msg);
    /* Event mode at t, one step of the event iteration: the discrete inputs in values take effect,
     * the inputs' jumps since before_values (the values at the last completed step or event
     * iteration) are handled, due switches apply; *next_event is the next time event (INFINITY if
     * none); *again = 1 asks for another step at the same time (newDiscreteStatesNeeded), as the
     * strut does after a jump so that the switches it makes due come a step later. NULL: nothing
     * discrete. */
    model_status (*me_event)(void *model, double t, const void *before_values, const void *values,
                             double *next_event, int *again, char *msg);
} FmuModel;

/* Hidden even where the build does not pass -fvisibility=hidden (a rebuild from sources/ with
 * another tool): each FMU has its own FMU_VARIABLES and FMU_MODEL, and a host that loads two
 * FMUs with RTLD_GLOBAL must not bind one FMU's references to the other's. */
#if defined(__GNUC__) && !defined(_WIN32)
#define FMU_INTERNAL __attribute__((visibility("hidden")))
#else
#define FMU_INTERNAL
#endif

FMU_INTERNAL extern const FmuVariableTable FMU_VARIABLES;  /* generated */
FMU_INTERNAL extern const FmuModel FMU_MODEL;              /* the binding */

/* The table row of a variable by name (NULL if none): bindings resolve the rows they need once. */
FMU_INTERNAL const FmuVariable *fmu_variable(const FmuVariableTable *table, const char *name);
FMU_INTERNAL size_t fmu_row(const FmuVariableTable *table, const char *name);  /* (size_t)-1 if none */

#endif
