/* A host without Python: the native strut FMU on the native rig FMU, both loaded with dlopen and
 * driven through function pointers, in the loop of cosim.fmu.hosting.run_sdof (t_k = k h: road into
 * the rig, rig x and v into the strut, strut F into the rig, then both step). FMI 2.0
 * co-simulation by default; compiled with -DC_HOST_FMI3, the same loop through FMI 3.0's.
 *
 *   c_host STRUT_DIR STRUT_TOKEN RIG_DIR RIG_TOKEN ROAD_FILE H N SPRING DAMPER OUT_FILE|- [SPLIT]
 *
 * *_DIR: an extracted FMU (binaries/linux64/<Model>.so, FMI 3.0: binaries/x86_64-linux/, and
 * resources/); *_TOKEN its GUID (FMI 3.0: instantiationToken). ROAD_FILE: N + 1 lines
 * "z_road v_road" at t_k. Writes N + 1 lines "t z_road z_body a_body x v F" (%.17g) to OUT_FILE
 * ("-": none), then "RESULT {...}" on stdout with the wall-clock time of the loop and, with
 * SPLIT = 1, of the two FMUs' doStep calls in it (the clock reads then cost some 5 % of the loop).
 * Exit code 0 on success, 1 on a failed call (its FMU's log is on stderr).
 *
 * Built with -DC_HOST_LINKED, the host loads nothing: both FMUs' sources are linked into it, built
 * with FMI2_FUNCTION_PREFIX (FMI3_FUNCTION_PREFIX) Strut_ and Rig_ (tests/native/test_prefix_link.py),
 * and the loop is the same. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* What differs between the versions: the header, the binary's folder, the names of the
 * instantiation and of the Real and Integer accessors (FMI 3.0's take the number of values after
 * the values), fmi2SetupExperiment, the instantiation's arguments and fmi3DoStep's out-arguments. */
#ifdef C_HOST_FMI3
#include "fmi3Functions.h"
#define FMI_PREFIX fmi3
#define PLATFORM "x86_64-linux"
#define INSTANTIATE InstantiateCoSimulation
#define GET_REAL GetFloat64
#define SET_REAL SetFloat64
#define SET_INTEGER SetInt32
#define COUNT(n) , n
typedef fmi3Instance Instance;
typedef fmi3Status Status;
typedef fmi3ValueReference ValueRef;
typedef fmi3Int32 Int;
#define STATUS_OK fmi3OK
#define SETUP_EXPERIMENT(X, P)
#else
#include "fmi2Functions.h"
#define FMI_PREFIX fmi2
#define PLATFORM "linux64"
#define INSTANTIATE Instantiate
#define GET_REAL GetReal
#define SET_REAL SetReal
#define SET_INTEGER SetInteger
#define COUNT(n)
typedef fmi2Component Instance;
typedef fmi2Status Status;
typedef fmi2ValueReference ValueRef;
typedef fmi2Integer Int;
#define STATUS_OK fmi2OK
#define SETUP_EXPERIMENT(X, P) X(P, SetupExperiment)
#endif

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define STR_(x) #x
#define STR(x) STR_(x)
#define FMI(call) CAT(FMI_PREFIX, call)     /* fmi2DoStep, fmi3DoStep */
#define FMI_TYPE(call) CAT(FMI(call), TYPE) /* its function type */
#define FMI_NAME(call) STR(FMI(call))       /* its name */

/* The calls the host makes, for the symbol table of a linked build: X(P, call) for each. */
#define FUNCTIONS(X, P)                                                                                       \
    X(P, INSTANTIATE) X(P, FreeInstance) SETUP_EXPERIMENT(X, P) X(P, EnterInitializationMode)                 \
    X(P, ExitInitializationMode) X(P, Terminate) X(P, GET_REAL) X(P, SET_REAL) X(P, SET_INTEGER) X(P, DoStep)

typedef struct Fmu {
    void *library;
    FMI_TYPE(INSTANTIATE) *instantiate;
    FMI_TYPE(FreeInstance) *free_instance;
#ifndef C_HOST_FMI3
    fmi2SetupExperimentTYPE *setup_experiment;
#endif
    FMI_TYPE(EnterInitializationMode) *enter_initialization;
    FMI_TYPE(ExitInitializationMode) *exit_initialization;
    FMI_TYPE(Terminate) *terminate;
    FMI_TYPE(GET_REAL) *get_real;
    FMI_TYPE(SET_REAL) *set_real;
    FMI_TYPE(SET_INTEGER) *set_integer;
    FMI_TYPE(DoStep) *do_step;
    Instance c;
} Fmu;

#ifdef C_HOST_LINKED
typedef struct LinkedSymbol { const char *name; void *address; } LinkedSymbol;

#define DECLARE(P, call) extern FMI_TYPE(call) CAT(P, FMI(call));
#define ENTRY(P, call) {FMI_NAME(call), (void *)CAT(P, FMI(call))},
#define LINKED(P)                                                                                             \
    FUNCTIONS(DECLARE, P)                                                                                     \
    static const LinkedSymbol P##symbols[] = {FUNCTIONS(ENTRY, P){NULL, NULL}};

LINKED(Strut_)
LINKED(Rig_)
#endif

static void *symbol(void *library, const char *name)
{
#ifdef C_HOST_LINKED
    const LinkedSymbol *s = library;
    void *p = NULL;
    for (; s->name != NULL && p == NULL; s++) {
        p = strcmp(s->name, name) == 0 ? s->address : NULL;
    }
#else
    void *p = dlsym(library, name);
#endif
    if (p == NULL) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(1);
    }
    return p;
}

static void check(Status status, const char *call, double t)
{
    if (status != STATUS_OK) {
        fprintf(stderr, "%s failed with status %d at t = %.17g s\n", call, (int)status, t);
        exit(1);
    }
}

#ifdef C_HOST_FMI3
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    fprintf(stderr, "[%s %d %s] %s\n", (const char *)env, (int)status, category, message);
}

static Instance instantiate(Fmu *fmu, const char *dir, const char *token, const char *instance)
{
    char resources[4096];
    snprintf(resources, sizeof resources, "%s/resources/", dir);
    return fmu->instantiate(instance, token, resources, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                            (fmi3InstanceEnvironment)instance, logger, NULL);
}

static void enter_initialization(Fmu *fmu, const char *name)
{
    check(fmu->enter_initialization(fmu->c, fmi3False, 0.0, 0.0, fmi3False, 0.0), name, 0.0);
}

static void step(Fmu *fmu, double t, double h, const char *call)
{
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    check(fmu->do_step(fmu->c, t, h, fmi3True, &event, &terminate, &early, &last), call, t);
}
#else
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)status, category, message);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static Instance instantiate(Fmu *fmu, const char *dir, const char *token, const char *instance)
{
    char uri[4096];
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    return fmu->instantiate(instance, fmi2CoSimulation, token, uri, &callbacks, fmi2False, fmi2False);
}

static void enter_initialization(Fmu *fmu, const char *name)
{
    check(fmu->setup_experiment(fmu->c, fmi2False, 0.0, 0.0, fmi2False, 0.0), name, 0.0);
    check(fmu->enter_initialization(fmu->c), name, 0.0);
}

static void step(Fmu *fmu, double t, double h, const char *call)
{
    check(fmu->do_step(fmu->c, t, h, fmi2True), call, t);
}
#endif

static void load(Fmu *fmu, const char *dir, const char *model, const char *token, const char *instance)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s.so", dir, model);
#ifdef C_HOST_LINKED
    fmu->library = (void *)(strcmp(model, "HydroPneumaticStrut") == 0 ? Strut_symbols : Rig_symbols);
#else
    fmu->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
    if (fmu->library == NULL) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        exit(1);
    }
    *(void **)&fmu->instantiate = symbol(fmu->library, FMI_NAME(INSTANTIATE));
    *(void **)&fmu->free_instance = symbol(fmu->library, FMI_NAME(FreeInstance));
#ifndef C_HOST_FMI3
    *(void **)&fmu->setup_experiment = symbol(fmu->library, FMI_NAME(SetupExperiment));
#endif
    *(void **)&fmu->enter_initialization = symbol(fmu->library, FMI_NAME(EnterInitializationMode));
    *(void **)&fmu->exit_initialization = symbol(fmu->library, FMI_NAME(ExitInitializationMode));
    *(void **)&fmu->terminate = symbol(fmu->library, FMI_NAME(Terminate));
    *(void **)&fmu->get_real = symbol(fmu->library, FMI_NAME(GET_REAL));
    *(void **)&fmu->set_real = symbol(fmu->library, FMI_NAME(SET_REAL));
    *(void **)&fmu->set_integer = symbol(fmu->library, FMI_NAME(SET_INTEGER));
    *(void **)&fmu->do_step = symbol(fmu->library, FMI_NAME(DoStep));
    fmu->c = instantiate(fmu, dir, token, instance);
    if (fmu->c == NULL) {
        fprintf(stderr, FMI_NAME(INSTANTIATE) " %s failed\n", model);
        exit(1);
    }
}

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Value references: the snapshot tests pin them (tests/snapshots/); FMI 3.0 keeps FMI 2.0's. */
enum { S_X = 0, S_V = 1, S_SPRING = 2, S_DAMPER = 3, S_F = 4 };
enum { R_F_STRUT = 0, R_Z_ROAD = 1, R_V_ROAD = 2, R_Z_BODY = 3, R_A_BODY = 5, R_X = 6, R_V = 7 };

static void get_reals(Fmu *fmu, const ValueRef vr[], size_t n, double values[], const char *who, double t)
{
    check(fmu->get_real(fmu->c, vr, n, values COUNT(n)), who, t);
}

static void set_reals(Fmu *fmu, const ValueRef vr[], size_t n, const double values[], const char *who, double t)
{
    check(fmu->set_real(fmu->c, vr, n, values COUNT(n)), who, t);
}

/* The loop; returns the seconds it took (the doStep calls' in *strut_s, *rig_s with split). */
static double run(Fmu *strut, Fmu *rig, const double *z_road, const double *v_road, double h, long n, FILE *out,
                  int split, double *strut_s, double *rig_s)
{
    const ValueRef vr_road[2] = {R_Z_ROAD, R_V_ROAD}, vr_xv[2] = {R_X, R_V}, vr_body[2] = {R_Z_BODY, R_A_BODY};
    const ValueRef vr_F_strut[1] = {R_F_STRUT}, vr_strut_xv[2] = {S_X, S_V}, vr_F[1] = {S_F};
    double start = seconds(), t0, t1;
    long k;
    for (k = 0; k <= n; k++) {
        double t = (double)k * h, road_values[2], xv[2], F[1], body[2];
        road_values[0] = z_road[k];
        road_values[1] = v_road[k];
        set_reals(rig, vr_road, 2, road_values, "rig " FMI_NAME(SET_REAL), t);
        get_reals(rig, vr_xv, 2, xv, "rig " FMI_NAME(GET_REAL), t);
        set_reals(strut, vr_strut_xv, 2, xv, "strut " FMI_NAME(SET_REAL), t);
        get_reals(strut, vr_F, 1, F, "strut " FMI_NAME(GET_REAL), t);
        set_reals(rig, vr_F_strut, 1, F, "rig " FMI_NAME(SET_REAL), t);
        get_reals(rig, vr_body, 2, body, "rig " FMI_NAME(GET_REAL), t);
        if (out != NULL) {
            fprintf(out, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t, z_road[k], body[0], body[1], xv[0], xv[1],
                    F[0]);
        }
        if (k == n) {
            break;
        }
        t0 = split ? seconds() : 0.0;
        step(strut, t, h, "strut " FMI_NAME(DoStep));
        t1 = split ? seconds() : 0.0;
        step(rig, t, h, "rig " FMI_NAME(DoStep));
        if (split) {
            *strut_s += t1 - t0;
            *rig_s += seconds() - t1;
        }
    }
    return seconds() - start;
}

static int read_road(const char *file, long n, double *z_road, double *v_road)
{
    FILE *road = fopen(file, "r");
    long k;
    if (road == NULL) {
        fprintf(stderr, "cannot read %s\n", file);
        return 0;
    }
    for (k = 0; k <= n; k++) {
        if (fscanf(road, "%lf %lf", &z_road[k], &v_road[k]) != 2) {
            fprintf(stderr, "%s: line %ld unreadable\n", file, k + 1);
            fclose(road);
            return 0;
        }
    }
    fclose(road);
    return 1;
}

int main(int argc, char **argv)
{
    Fmu strut, rig;
    FILE *out = NULL;
    double h, *z_road, *v_road, elapsed, strut_seconds = 0.0, rig_seconds = 0.0;
    long n;
    Int cmd[2];
    const ValueRef vr_cmd[2] = {S_SPRING, S_DAMPER};
    if (argc != 11 && argc != 12) {
        fprintf(stderr, "usage: %s STRUT_DIR STRUT_TOKEN RIG_DIR RIG_TOKEN ROAD_FILE H N SPRING DAMPER OUT|- [SPLIT]\n",
                argv[0]);
        return 2;
    }
    h = atof(argv[6]);
    n = atol(argv[7]);
    cmd[0] = atoi(argv[8]);
    cmd[1] = atoi(argv[9]);
    z_road = malloc((size_t)(n + 1) * sizeof *z_road);
    v_road = malloc((size_t)(n + 1) * sizeof *v_road);
    if (z_road == NULL || v_road == NULL || !read_road(argv[5], n, z_road, v_road)) {
        return 1;
    }
    if (strcmp(argv[10], "-") != 0) {
        out = fopen(argv[10], "w");
    }
    load(&strut, argv[1], "HydroPneumaticStrut", argv[2], "strut");
    load(&rig, argv[3], "SprungMassRig", argv[4], "rig");
    enter_initialization(&strut, "strut " FMI_NAME(EnterInitializationMode));
    enter_initialization(&rig, "rig " FMI_NAME(EnterInitializationMode));
    check(strut.exit_initialization(strut.c), "strut " FMI_NAME(ExitInitializationMode), 0.0);
    check(rig.exit_initialization(rig.c), "rig " FMI_NAME(ExitInitializationMode), 0.0);
    check(strut.set_integer(strut.c, vr_cmd, 2, cmd COUNT(2)), "strut " FMI_NAME(SET_INTEGER), 0.0);
    elapsed = run(&strut, &rig, z_road, v_road, h, n, out, argc == 12 && atoi(argv[11]) == 1, &strut_seconds,
                  &rig_seconds);
    check(strut.terminate(strut.c), "strut " FMI_NAME(Terminate), (double)n * h);
    check(rig.terminate(rig.c), "rig " FMI_NAME(Terminate), (double)n * h);
    strut.free_instance(strut.c);
    rig.free_instance(rig.c);
#ifndef C_HOST_LINKED
    dlclose(strut.library);
    dlclose(rig.library);
#endif
    if (out != NULL) {
        fclose(out);
    }
    free(z_road);
    free(v_road);
    printf("RESULT {\"steps\": %ld, \"h\": %.17g, \"loop_seconds\": %.9g, \"strut_step_seconds\": %.9g, "
           "\"rig_step_seconds\": %.9g}\n", n, h, elapsed, strut_seconds, rig_seconds);
    return 0;
}
