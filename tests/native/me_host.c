/* A Model Exchange master without Python: one FMI 2.0 ME FMU (built with -DME_HOST_FMI3: FMI 3.0;
 * the calls of each version in me_host_fmi.h, the loop the same) loaded with dlopen, its continuous
 * states integrated by this file's own fixed-step classical RK4, with the standard's event handling:
 * time events (the FMU's nextEventTime, each landed on exactly), state events (a sign change of an
 * event indicator, located by bisection of the step), and step events (the inputs of each
 * communication point set in event mode). It is a second master beside fmpy's CVode and the
 * co-simulation hosts, and it shares no code with any of them.
 *
 *   me_host FMU_DIR MODEL GUID INPUT_FILE OUT_FILE|- H N SUBSTEPS NX NZ
 *
 * NX, NZ: the FMU's numbers of continuous states and event indicators (its modelDescription's).
 * FMU_DIR: the extracted FMU (binaries/linux64/, FMI 3.0: binaries/x86_64-linux/); GUID: FMI 3.0's
 * instantiationToken.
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

#include "me_host_fmi.h"

#define MAX_VARS 64
#define BISECTIONS 60

typedef struct Inputs {
    size_t n_real, n_int, n_out, n_int_out;
    ValueRef vr_real[MAX_VARS], vr_int[MAX_VARS], vr_out[MAX_VARS], vr_int_out[MAX_VARS];
    int rate[MAX_VARS];
    double *reals;  /* (N + 1) x n_real */
    Int *ints;      /* (N + 1) x n_int */
} Inputs;

typedef struct Host {
    Fmu api;
    const Inputs *in;
    size_t nx, nz;
    double x[MAX_VARS], z[MAX_VARS];
    double t_k;              /* the communication point the held inputs belong to */
    long k;
    int next_event_defined;
    double next_event;
    long time_events, state_events, rk4_steps;
} Host;

static void check(int status, const char *call, double t)
{
    if (status != 0) {
        fprintf(stderr, "%s failed with status %d at t = %.17g s\n", call, status, t);
        exit(1);
    }
}

/* ---- the input file ---- */

static int read_header_line(FILE *f, const char *word, size_t *n, ValueRef vr[], int rate[])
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
    in->ints = malloc((size_t)(n + 1) * (in->n_int + 1) * sizeof(Int));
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
        check(fmu_set_reals(&h->api, in->vr_real, in->n_real, u), FMI_NAME("Set" FMI_REAL), t);
    }
}

static void derivatives(Host *h, double t, const double x[], double dx[])
{
    check(h->api.set_time(h->api.c, t), FMI_NAME("SetTime"), t);
    set_continuous_inputs(h, t);
    check(h->api.set_states(h->api.c, x, h->nx), FMI_NAME("SetContinuousStates"), t);
    check(h->api.get_derivatives(h->api.c, dx, h->nx), FMI_DERIVATIVES, t);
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
    check(h->api.set_time(h->api.c, t + dt), FMI_NAME("SetTime"), t + dt);
    set_continuous_inputs(h, t + dt);
    check(h->api.set_states(h->api.c, x1, h->nx), FMI_NAME("SetContinuousStates"), t + dt);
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
        check(h->api.get_indicators(h->api.c, z, h->nz), FMI_NAME("GetEventIndicators"), t);
    }
}

/* ---- events ---- */

/* The event iteration at t until the FMU needs no more; its next time event kept; back to
 * continuous time with the states and indicators as the event left them. */
static void event_iteration(Host *h, double t)
{
    int needed = 0, terminate = 0;
    do {
        check(fmu_update_discrete_states(&h->api, &needed, &terminate, &h->next_event_defined, &h->next_event),
              FMI_UPDATE, t);
        if (terminate) {
            fprintf(stderr, "the FMU asked to terminate at t = %.17g s\n", t);
            exit(1);
        }
    } while (needed);
    check(h->api.enter_continuous_mode(h->api.c), FMI_NAME("EnterContinuousTimeMode"), t);
    check(h->api.get_states(h->api.c, h->x, h->nx), FMI_NAME("GetContinuousStates"), t);
    indicators(h, h->z, t);
}

/* Event mode at t: the row's discrete inputs (at a communication point), the event iteration. */
static void event(Host *h, double t, int set_row)
{
    const Inputs *in = h->in;
    check(h->api.enter_event_mode(h->api.c), FMI_NAME("EnterEventMode"), t);
    if (set_row) {
        set_continuous_inputs(h, t);
        if (in->n_int > 0) {
            check(fmu_set_integers(&h->api, in->vr_int, in->n_int, &in->ints[(size_t)h->k * in->n_int]),
                  FMI_NAME("Set" FMI_INTEGER), t);
        }
    }
    event_iteration(h, t);
}

/* After an accepted step to t: the FMU may ask for an event of its own (step event). */
static void completed(Host *h, double t)
{
    int enter_event = 0, terminate = 0;
    check(fmu_completed_step(&h->api, &enter_event, &terminate), FMI_NAME("CompletedIntegratorStep"), t);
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
    Int iy[MAX_VARS];
    size_t i;
    if (out == NULL) {
        return;
    }
    if (h->in->n_out > 0) {
        check(fmu_get_reals(&h->api, h->in->vr_out, h->in->n_out, y), FMI_NAME("Get" FMI_REAL), t);
    }
    if (h->in->n_int_out > 0) {
        check(fmu_get_integers(&h->api, h->in->vr_int_out, h->in->n_int_out, iy), FMI_NAME("Get" FMI_INTEGER), t);
    }
    fprintf(out, "%.17g", t);
    for (i = 0; i < h->in->n_out; i++) fprintf(out, " %.17g", y[i]);
    for (i = 0; i < h->in->n_int_out; i++) fprintf(out, " %d", (int)iy[i]);
    fputc('\n', out);
}

static void initialise(Host *h)
{
    const Inputs *in = h->in;
    check(fmu_enter_initialization(&h->api), FMI_NAME("EnterInitializationMode"), 0.0);
    set_continuous_inputs(h, 0.0);
    if (in->n_int > 0) {
        check(fmu_set_integers(&h->api, in->vr_int, in->n_int, in->ints), FMI_NAME("Set" FMI_INTEGER), 0.0);
    }
    check(h->api.exit_initialization(h->api.c), FMI_NAME("ExitInitializationMode"), 0.0);
    event_iteration(h, 0.0);  /* after initialisation a Model Exchange FMU is in event mode */
}

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    Inputs in;
    Host h;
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
    if (!fmu_open(&h.api, argv[1], argv[2], argv[3])) {
        return 1;
    }
    h.in = &in;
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
    check(h.api.terminate(h.api.c), FMI_NAME("Terminate"), (double)n * H);
    fmu_close(&h.api);
    if (out != NULL) {
        fclose(out);
    }
    free(in.reals);
    free(in.ints);
    printf("RESULT {\"steps\": %ld, \"time_events\": %ld, \"state_events\": %ld, \"rk4_steps\": %ld, "
           "\"loop_seconds\": %.9g}\n", steps, h.time_events, h.state_events, h.rk4_steps, start);
    return 0;
}
