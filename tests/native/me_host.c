/* A Model Exchange master without Python: one FMI 2.0 ME FMU loaded with dlopen, its continuous
 * states integrated by this file's own fixed-step classical RK4, with the standard's event handling:
 * time events (the FMU's nextEventTime, each landed on exactly), state events (a sign change of an
 * event indicator, located by bisection of the step), and step events (the inputs of each
 * communication point set in event mode). It is a second master beside fmpy's CVode and the
 * co-simulation hosts, and it shares no code with any of them.
 *
 *   me_host FMU_DIR MODEL GUID INPUT_FILE OUT_FILE|- H N SUBSTEPS NX NZ
 *
 * NX, NZ: the FMU's numbers of continuous states and event indicators (its modelDescription's).
 *
 * INPUT_FILE: a header of three lines, then N + 1 rows of input values at t_k = k H:
 *   reals R vr_1 rate_1 ... vr_R rate_R   (rate_i: the 0-based column of the real that is
 *                                          input i's rate, or -1: input i is held over the step)
 *   integers I vr_1 ... vr_I
 *   outputs O vr_1 ... vr_O               (Real outputs)
 *   int_outputs P vr_1 ... vr_P           (Integer outputs)
 *   then per row: R reals, I integers.
 * An input with a rate column moves as u(t) = u_k + r_k (t - t_k) over [t_k, t_k + H), as a
 * co-simulation step with its rate held carries it; at t_k the new values are set in event mode.
 * OUT_FILE gets N + 1 rows "t out_1 ... out_O int_1 ... int_P" (%.17g) at t_k, after the event at t_k. stdout ends
 * with "RESULT {...}": the steps, events of each kind, the RK4 steps taken and the loop's wall time.
 * Exit code 0, or 1 on a failed call (the FMU's log is on stderr) and 2 on bad arguments. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define MAX_VARS 64
#define BISECTIONS 60

typedef struct Api {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2EnterEventModeTYPE *enter_event_mode;
    fmi2NewDiscreteStatesTYPE *new_discrete_states;
    fmi2EnterContinuousTimeModeTYPE *enter_continuous_mode;
    fmi2CompletedIntegratorStepTYPE *completed_step;
    fmi2SetTimeTYPE *set_time;
    fmi2SetContinuousStatesTYPE *set_states;
    fmi2GetContinuousStatesTYPE *get_states;
    fmi2GetDerivativesTYPE *get_derivatives;
    fmi2GetEventIndicatorsTYPE *get_indicators;
} Api;

typedef struct Inputs {
    size_t n_real, n_int, n_out, n_int_out;
    fmi2ValueReference vr_real[MAX_VARS], vr_int[MAX_VARS], vr_out[MAX_VARS], vr_int_out[MAX_VARS];
    int rate[MAX_VARS];
    double *reals;  /* (N + 1) x n_real */
    int *ints;      /* (N + 1) x n_int */
} Inputs;

typedef struct Host {
    Api api;
    fmi2Component c;
    const Inputs *in;
    size_t nx, nz;
    double x[MAX_VARS], z[MAX_VARS];
    double t_k;              /* the communication point the held inputs belong to */
    long k;
    int next_event_defined;
    double next_event;
    long time_events, state_events, rk4_steps;
} Host;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)status, category, message);
}

static void check(fmi2Status status, const char *call, double t)
{
    if (status != fmi2OK) {
        fprintf(stderr, "%s failed with status %d at t = %.17g s\n", call, (int)status, t);
        exit(1);
    }
}

static void *symbol(void *library, const char *name)
{
    void *p = dlsym(library, name);
    if (p == NULL) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(1);
    }
    return p;
}

static void bind(Api *api, void *library)
{
    *(void **)&api->instantiate = symbol(library, "fmi2Instantiate");
    *(void **)&api->free_instance = symbol(library, "fmi2FreeInstance");
    *(void **)&api->setup_experiment = symbol(library, "fmi2SetupExperiment");
    *(void **)&api->enter_initialization = symbol(library, "fmi2EnterInitializationMode");
    *(void **)&api->exit_initialization = symbol(library, "fmi2ExitInitializationMode");
    *(void **)&api->terminate = symbol(library, "fmi2Terminate");
    *(void **)&api->get_real = symbol(library, "fmi2GetReal");
    *(void **)&api->get_integer = symbol(library, "fmi2GetInteger");
    *(void **)&api->set_real = symbol(library, "fmi2SetReal");
    *(void **)&api->set_integer = symbol(library, "fmi2SetInteger");
    *(void **)&api->enter_event_mode = symbol(library, "fmi2EnterEventMode");
    *(void **)&api->new_discrete_states = symbol(library, "fmi2NewDiscreteStates");
    *(void **)&api->enter_continuous_mode = symbol(library, "fmi2EnterContinuousTimeMode");
    *(void **)&api->completed_step = symbol(library, "fmi2CompletedIntegratorStep");
    *(void **)&api->set_time = symbol(library, "fmi2SetTime");
    *(void **)&api->set_states = symbol(library, "fmi2SetContinuousStates");
    *(void **)&api->get_states = symbol(library, "fmi2GetContinuousStates");
    *(void **)&api->get_derivatives = symbol(library, "fmi2GetDerivatives");
    *(void **)&api->get_indicators = symbol(library, "fmi2GetEventIndicators");
}

/* ---- the input file ---- */

static int read_header_line(FILE *f, const char *word, size_t *n, fmi2ValueReference vr[], int rate[])
{
    char got[32];
    size_t i;
    if (fscanf(f, "%31s %zu", got, n) != 2 || strcmp(got, word) != 0 || *n > MAX_VARS) {
        fprintf(stderr, "input header: expected '%s COUNT ...' (COUNT <= %d)\n", word, MAX_VARS);
        return 0;
    }
    for (i = 0; i < *n; i++) {
        if (fscanf(f, "%u", &vr[i]) != 1 || (rate != NULL && fscanf(f, "%d", &rate[i]) != 1)) {
            fprintf(stderr, "input header '%s': entry %zu unreadable\n", word, i + 1);
            return 0;
        }
    }
    return 1;
}

static int read_inputs(const char *path, long n, Inputs *in)
{
    FILE *f = fopen(path, "r");
    long k;
    size_t i;
    if (f == NULL || !read_header_line(f, "reals", &in->n_real, in->vr_real, in->rate) ||
        !read_header_line(f, "integers", &in->n_int, in->vr_int, NULL) ||
        !read_header_line(f, "outputs", &in->n_out, in->vr_out, NULL) ||
        !read_header_line(f, "int_outputs", &in->n_int_out, in->vr_int_out, NULL)) {
        fprintf(stderr, "cannot read the input file %s\n", path);
        return 0;
    }
    in->reals = malloc((size_t)(n + 1) * (in->n_real + 1) * sizeof(double));
    in->ints = malloc((size_t)(n + 1) * (in->n_int + 1) * sizeof(int));
    for (k = 0; k <= n && in->reals != NULL && in->ints != NULL; k++) {
        for (i = 0; i < in->n_real; i++) {
            if (fscanf(f, "%lf", &in->reals[(size_t)k * in->n_real + i]) != 1) {
                fprintf(stderr, "%s: row %ld, real %zu unreadable\n", path, k + 1, i + 1);
                return 0;
            }
        }
        for (i = 0; i < in->n_int; i++) {
            if (fscanf(f, "%d", &in->ints[(size_t)k * in->n_int + i]) != 1) {
                fprintf(stderr, "%s: row %ld, integer %zu unreadable\n", path, k + 1, i + 1);
                return 0;
            }
        }
    }
    fclose(f);
    return in->reals != NULL && in->ints != NULL;
}

/* ---- the model at a time: inputs, states, derivatives ---- */

/* The continuous inputs at t within the step of t_k: held, or carried along their rate. */
static void set_continuous_inputs(Host *h, double t)
{
    const Inputs *in = h->in;
    const double *row = &in->reals[(size_t)h->k * in->n_real];
    double u[MAX_VARS];
    size_t i;
    for (i = 0; i < in->n_real; i++) {
        u[i] = in->rate[i] >= 0 ? row[i] + row[in->rate[i]] * (t - h->t_k) : row[i];
    }
    if (in->n_real > 0) {
        check(h->api.set_real(h->c, in->vr_real, in->n_real, u), "fmi2SetReal", t);
    }
}

static void derivatives(Host *h, double t, const double x[], double dx[])
{
    check(h->api.set_time(h->c, t), "fmi2SetTime", t);
    set_continuous_inputs(h, t);
    check(h->api.set_states(h->c, x, h->nx), "fmi2SetContinuousStates", t);
    check(h->api.get_derivatives(h->c, dx, h->nx), "fmi2GetDerivatives", t);
}

/* One classical RK4 step of length dt from (t, x0) into x1; the FMU is left at (t + dt, x1). */
static void rk4(Host *h, double t, double dt, const double x0[], double x1[])
{
    double k1[MAX_VARS], k2[MAX_VARS], k3[MAX_VARS], k4[MAX_VARS], xs[MAX_VARS];
    size_t i;
    derivatives(h, t, x0, k1);
    for (i = 0; i < h->nx; i++) xs[i] = x0[i] + 0.5 * dt * k1[i];
    derivatives(h, t + 0.5 * dt, xs, k2);
    for (i = 0; i < h->nx; i++) xs[i] = x0[i] + 0.5 * dt * k2[i];
    derivatives(h, t + 0.5 * dt, xs, k3);
    for (i = 0; i < h->nx; i++) xs[i] = x0[i] + dt * k3[i];
    derivatives(h, t + dt, xs, k4);
    for (i = 0; i < h->nx; i++) x1[i] = x0[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    check(h->api.set_time(h->c, t + dt), "fmi2SetTime", t + dt);
    set_continuous_inputs(h, t + dt);
    check(h->api.set_states(h->c, x1, h->nx), "fmi2SetContinuousStates", t + dt);
    h->rk4_steps++;
}

static int crossed(const Host *h, const double z[])
{
    size_t i;
    for (i = 0; i < h->nz; i++) {
        if ((h->z[i] > 0.0) != (z[i] > 0.0)) {
            return 1;
        }
    }
    return 0;
}

static void indicators(Host *h, double z[], double t)
{
    if (h->nz > 0) {
        check(h->api.get_indicators(h->c, z, h->nz), "fmi2GetEventIndicators", t);
    }
}

/* ---- events ---- */

/* Event mode at t: the row's discrete inputs (at a communication point), the event iteration,
 * back to continuous time with the states and indicators as the event left them. */
static void event(Host *h, double t, int set_row)
{
    fmi2EventInfo info;
    const Inputs *in = h->in;
    check(h->api.enter_event_mode(h->c), "fmi2EnterEventMode", t);
    if (set_row) {
        set_continuous_inputs(h, t);
        if (in->n_int > 0) {
            check(h->api.set_integer(h->c, in->vr_int, in->n_int, &in->ints[(size_t)h->k * in->n_int]),
                  "fmi2SetInteger", t);
        }
    }
    do {
        check(h->api.new_discrete_states(h->c, &info), "fmi2NewDiscreteStates", t);
        if (info.terminateSimulation) {
            fprintf(stderr, "the FMU asked to terminate at t = %.17g s\n", t);
            exit(1);
        }
    } while (info.newDiscreteStatesNeeded);
    h->next_event_defined = info.nextEventTimeDefined;
    h->next_event = info.nextEventTime;
    check(h->api.enter_continuous_mode(h->c), "fmi2EnterContinuousTimeMode", t);
    check(h->api.get_states(h->c, h->x, h->nx), "fmi2GetContinuousStates", t);
    indicators(h, h->z, t);
}

/* After an accepted step to t: the FMU may ask for an event of its own (step event). */
static void completed(Host *h, double t)
{
    fmi2Boolean enter_event = fmi2False, terminate = fmi2False;
    check(h->api.completed_step(h->c, fmi2True, &enter_event, &terminate), "fmi2CompletedIntegratorStep", t);
    if (terminate) {
        fprintf(stderr, "the FMU asked to terminate at t = %.17g s\n", t);
        exit(1);
    }
    if (enter_event) {
        event(h, t, 0);
    }
}

/* A step from t of at most dt that stops at the first zero crossing of an indicator (found by
 * bisection of the step length, landing just after it) and handles its event; returns the time reached. */
static double step_with_state_events(Host *h, double t, double dt)
{
    double x1[MAX_VARS], z1[MAX_VARS], lo = 0.0, hi = dt;
    int i;
    rk4(h, t, dt, h->x, x1);
    indicators(h, z1, t + dt);
    if (!crossed(h, z1)) {
        memcpy(h->x, x1, h->nx * sizeof(double));
        memcpy(h->z, z1, h->nz * sizeof(double));
        completed(h, t + dt);
        return t + dt;
    }
    for (i = 0; i < BISECTIONS && hi - lo > 1e-12 * (1.0 + fabs(t)); i++) {
        double mid = 0.5 * (lo + hi);
        rk4(h, t, mid, h->x, x1);
        indicators(h, z1, t + mid);
        if (crossed(h, z1)) hi = mid; else lo = mid;
    }
    rk4(h, t, hi, h->x, x1);  /* the FMU left just past the crossing */
    memcpy(h->x, x1, h->nx * sizeof(double));
    completed(h, t + hi);
    h->state_events++;
    event(h, t + hi, 0);
    return t + hi;
}

/* From t_k to t_k + H in steps of at most H / substeps, each shortened to land on a time event. */
static void interval(Host *h, double H, long substeps)
{
    double t = h->t_k, t_end = h->t_k + H, dt_max = H / (double)substeps;
    int events_here = 0;
    while (t_end - t > 1e-12 * (1.0 + fabs(t_end))) {
        double dt = fmin(dt_max, t_end - t);
        int time_event = h->next_event_defined && h->next_event <= t + dt && h->next_event < t_end;
        if (time_event) {
            dt = h->next_event - t;
        }
        if (dt > 0.0) {
            t = step_with_state_events(h, t, dt);
        }
        if (time_event && t >= h->next_event) {
            if (dt <= 0.0 && ++events_here > 100) {  /* an FMU that keeps scheduling the past */
                fprintf(stderr, "time events do not advance at t = %.17g s\n", t);
                exit(1);
            }
            h->time_events++;
            event(h, t, 0);
        }
    }
}

/* ---- the run ---- */

static void write_outputs(Host *h, FILE *out, double t)
{
    double y[MAX_VARS];
    fmi2Integer iy[MAX_VARS];
    size_t i;
    if (out == NULL) {
        return;
    }
    if (h->in->n_out > 0) {
        check(h->api.get_real(h->c, h->in->vr_out, h->in->n_out, y), "fmi2GetReal", t);
    }
    if (h->in->n_int_out > 0) {
        check(h->api.get_integer(h->c, h->in->vr_int_out, h->in->n_int_out, iy), "fmi2GetInteger", t);
    }
    fprintf(out, "%.17g", t);
    for (i = 0; i < h->in->n_out; i++) fprintf(out, " %.17g", y[i]);
    for (i = 0; i < h->in->n_int_out; i++) fprintf(out, " %d", (int)iy[i]);
    fputc('\n', out);
}

static void initialise(Host *h)
{
    const Inputs *in = h->in;
    fmi2EventInfo info;
    check(h->api.setup_experiment(h->c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment", 0.0);
    check(h->api.enter_initialization(h->c), "fmi2EnterInitializationMode", 0.0);
    set_continuous_inputs(h, 0.0);
    if (in->n_int > 0) {
        check(h->api.set_integer(h->c, in->vr_int, in->n_int, in->ints), "fmi2SetInteger", 0.0);
    }
    check(h->api.exit_initialization(h->c), "fmi2ExitInitializationMode", 0.0);
    do {  /* after initialisation a Model Exchange FMU is in event mode */
        check(h->api.new_discrete_states(h->c, &info), "fmi2NewDiscreteStates", 0.0);
    } while (info.newDiscreteStatesNeeded);
    h->next_event_defined = info.nextEventTimeDefined;
    h->next_event = info.nextEventTime;
    check(h->api.enter_continuous_mode(h->c), "fmi2EnterContinuousTimeMode", 0.0);
    check(h->api.get_states(h->c, h->x, h->nx), "fmi2GetContinuousStates", 0.0);
    indicators(h, h->z, 0.0);
}

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    Inputs in;
    Host h;
    char path[4096], uri[4096];
    void *library;
    FILE *out = NULL;
    double H, start;
    long n, substeps, steps = 0;
    if (argc != 11) {
        fprintf(stderr, "usage: %s FMU_DIR MODEL GUID INPUT_FILE OUT_FILE|- H N SUBSTEPS NX NZ\n", argv[0]);
        return 2;
    }
    memset(&in, 0, sizeof in);
    memset(&h, 0, sizeof h);
    H = atof(argv[6]);
    n = atol(argv[7]);
    substeps = atol(argv[8]);
    h.nx = (size_t)atol(argv[9]);
    h.nz = (size_t)atol(argv[10]);
    if (!(H > 0.0) || n < 1 || substeps < 1 || h.nx > MAX_VARS || h.nz > MAX_VARS) {
        fprintf(stderr, "bad arguments: H = %s, N = %s, SUBSTEPS = %s, NX = %s, NZ = %s\n", argv[6], argv[7],
                argv[8], argv[9], argv[10]);
        return 2;
    }
    if (!read_inputs(argv[4], n, &in)) {
        return 2;
    }
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        return 1;
    }
    bind(&h.api, library);
    h.in = &in;
    h.c = h.api.instantiate(argv[2], fmi2ModelExchange, argv[3], uri, &callbacks, fmi2False, fmi2False);
    if (h.c == NULL) {
        fprintf(stderr, "fmi2Instantiate %s (Model Exchange) failed\n", argv[2]);
        return 1;
    }
    if (strcmp(argv[5], "-") != 0) {
        out = fopen(argv[5], "w");
    }
    start = seconds();
    initialise(&h);
    for (h.k = 0; h.k <= n; h.k++) {
        h.t_k = (double)h.k * H;  /* t_k = k H, not a running sum */
        if (h.k > 0) {
            event(&h, h.t_k, 1);
        }
        write_outputs(&h, out, h.t_k);
        if (h.k < n) {
            interval(&h, H, substeps);
            steps++;
        }
    }
    start = seconds() - start;
    check(h.api.terminate(h.c), "fmi2Terminate", (double)n * H);
    h.api.free_instance(h.c);
    dlclose(library);
    if (out != NULL) {
        fclose(out);
    }
    free(in.reals);
    free(in.ints);
    printf("RESULT {\"steps\": %ld, \"time_events\": %ld, \"state_events\": %ld, \"rk4_steps\": %ld, "
           "\"loop_seconds\": %.9g}\n", steps, h.time_events, h.state_events, h.rk4_steps, start);
    return 0;
}
