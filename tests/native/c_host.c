/* A host without Python: the native strut FMU on the native rig FMU, both loaded with dlopen and
 * driven through function pointers, in the loop of cosim.fmu.hosting.run_sdof (t_k = k h: road into
 * the rig, rig x and v into the strut, strut F into the rig, then both step).
 *
 *   c_host STRUT_DIR STRUT_GUID RIG_DIR RIG_GUID ROAD_FILE H N SPRING DAMPER OUT_FILE|- [SPLIT]
 *
 * *_DIR: an extracted FMU (binaries/linux64/<Model>.so, resources/). ROAD_FILE: N + 1 lines
 * "z_road v_road" at t_k. Writes N + 1 lines "t z_road z_body a_body x v F" (%.17g) to OUT_FILE
 * ("-": none), then "RESULT {...}" on stdout with the wall-clock time of the loop and, with SPLIT = 1,
 * of the two FMUs' doStep calls in it (the clock reads then cost some 5 % of the loop). Exit code 0 on success, 1 on a failed call (its FMU's log is on stderr).
 *
 * Built with -DC_HOST_LINKED, the host loads nothing: both FMUs' sources are linked into it, built
 * with FMI2_FUNCTION_PREFIX Strut_ and Rig_ (tests/native/test_prefix_link.py), and the loop is the same. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

typedef struct Fmu {
    void *library;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization;
    fmi2ExitInitializationModeTYPE *exit_initialization;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2DoStepTYPE *do_step;
    fmi2Component c;
} Fmu;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)status, category, message);
}

#ifdef C_HOST_LINKED
typedef struct LinkedSymbol { const char *name; void *address; } LinkedSymbol;

#define LINKED(P)                                                                                                 \
    extern fmi2InstantiateTYPE P##fmi2Instantiate;                                                                \
    extern fmi2FreeInstanceTYPE P##fmi2FreeInstance;                                                              \
    extern fmi2SetupExperimentTYPE P##fmi2SetupExperiment;                                                        \
    extern fmi2EnterInitializationModeTYPE P##fmi2EnterInitializationMode;                                        \
    extern fmi2ExitInitializationModeTYPE P##fmi2ExitInitializationMode;                                          \
    extern fmi2TerminateTYPE P##fmi2Terminate;                                                                    \
    extern fmi2GetRealTYPE P##fmi2GetReal;                                                                        \
    extern fmi2SetRealTYPE P##fmi2SetReal;                                                                        \
    extern fmi2SetIntegerTYPE P##fmi2SetInteger;                                                                  \
    extern fmi2DoStepTYPE P##fmi2DoStep;                                                                          \
    static const LinkedSymbol P##symbols[] = {                                                                    \
        {"fmi2Instantiate", (void *)P##fmi2Instantiate}, {"fmi2FreeInstance", (void *)P##fmi2FreeInstance},       \
        {"fmi2SetupExperiment", (void *)P##fmi2SetupExperiment},                                                  \
        {"fmi2EnterInitializationMode", (void *)P##fmi2EnterInitializationMode},                                  \
        {"fmi2ExitInitializationMode", (void *)P##fmi2ExitInitializationMode},                                    \
        {"fmi2Terminate", (void *)P##fmi2Terminate}, {"fmi2GetReal", (void *)P##fmi2GetReal},                     \
        {"fmi2SetReal", (void *)P##fmi2SetReal}, {"fmi2SetInteger", (void *)P##fmi2SetInteger},                   \
        {"fmi2DoStep", (void *)P##fmi2DoStep}, {NULL, NULL}};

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

static void load(Fmu *fmu, const char *dir, const char *model, const char *guid, const char *instance,
                 const fmi2CallbackFunctions *callbacks)
{
    char path[4096], uri[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, model);
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
#ifdef C_HOST_LINKED
    fmu->library = (void *)(strcmp(model, "HydroPneumaticStrut") == 0 ? Strut_symbols : Rig_symbols);
#else
    fmu->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
    if (fmu->library == NULL) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        exit(1);
    }
    *(void **)&fmu->instantiate = symbol(fmu->library, "fmi2Instantiate");
    *(void **)&fmu->free_instance = symbol(fmu->library, "fmi2FreeInstance");
    *(void **)&fmu->setup_experiment = symbol(fmu->library, "fmi2SetupExperiment");
    *(void **)&fmu->enter_initialization = symbol(fmu->library, "fmi2EnterInitializationMode");
    *(void **)&fmu->exit_initialization = symbol(fmu->library, "fmi2ExitInitializationMode");
    *(void **)&fmu->terminate = symbol(fmu->library, "fmi2Terminate");
    *(void **)&fmu->get_real = symbol(fmu->library, "fmi2GetReal");
    *(void **)&fmu->set_real = symbol(fmu->library, "fmi2SetReal");
    *(void **)&fmu->set_integer = symbol(fmu->library, "fmi2SetInteger");
    *(void **)&fmu->do_step = symbol(fmu->library, "fmi2DoStep");
    fmu->c = fmu->instantiate(instance, fmi2CoSimulation, guid, uri, callbacks, fmi2False, fmi2False);
    if (fmu->c == NULL) {
        fprintf(stderr, "fmi2Instantiate %s failed\n", model);
        exit(1);
    }
}

static void check(fmi2Status status, const char *call, double t)
{
    if (status != fmi2OK) {
        fprintf(stderr, "%s failed with status %d at t = %.17g s\n", call, (int)status, t);
        exit(1);
    }
}

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Value references: the snapshot tests pin them (tests/snapshots/). */
enum { S_X = 0, S_V = 1, S_SPRING = 2, S_DAMPER = 3, S_F = 4 };
enum { R_F_STRUT = 0, R_Z_ROAD = 1, R_V_ROAD = 2, R_Z_BODY = 3, R_A_BODY = 5, R_X = 6, R_V = 7 };

int main(int argc, char **argv)
{
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    Fmu strut, rig;
    FILE *road, *out = NULL;
    double h, *z_road, *v_road, start, elapsed, t0, t1, strut_seconds = 0.0, rig_seconds = 0.0;
    long n, k;
    int cmd[2];
    const fmi2ValueReference vr_road[2] = {R_Z_ROAD, R_V_ROAD}, vr_xv[2] = {R_X, R_V}, vr_body[2] = {R_Z_BODY, R_A_BODY};
    const fmi2ValueReference vr_F_strut[1] = {R_F_STRUT}, vr_strut_xv[2] = {S_X, S_V};
    const fmi2ValueReference vr_cmd[2] = {S_SPRING, S_DAMPER}, vr_F[1] = {S_F};
    int split;
    if (argc != 11 && argc != 12) {
        fprintf(stderr, "usage: %s STRUT_DIR STRUT_GUID RIG_DIR RIG_GUID ROAD_FILE H N SPRING DAMPER OUT|- [SPLIT]\n",
                argv[0]);
        return 2;
    }
    split = argc == 12 && atoi(argv[11]) == 1;
    h = atof(argv[6]);
    n = atol(argv[7]);
    cmd[0] = atoi(argv[8]);
    cmd[1] = atoi(argv[9]);
    z_road = malloc((size_t)(n + 1) * sizeof *z_road);
    v_road = malloc((size_t)(n + 1) * sizeof *v_road);
    road = fopen(argv[5], "r");
    if (road == NULL || z_road == NULL || v_road == NULL) {
        fprintf(stderr, "cannot read %s\n", argv[5]);
        return 1;
    }
    for (k = 0; k <= n; k++) {
        if (fscanf(road, "%lf %lf", &z_road[k], &v_road[k]) != 2) {
            fprintf(stderr, "%s: line %ld unreadable\n", argv[5], k + 1);
            return 1;
        }
    }
    fclose(road);
    if (strcmp(argv[10], "-") != 0) {
        out = fopen(argv[10], "w");
    }
    load(&strut, argv[1], "HydroPneumaticStrut", argv[2], "strut", &callbacks);
    load(&rig, argv[3], "SprungMassRig", argv[4], "rig", &callbacks);
    check(strut.setup_experiment(strut.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "strut setupExperiment", 0.0);
    check(rig.setup_experiment(rig.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "rig setupExperiment", 0.0);
    check(strut.enter_initialization(strut.c), "strut enterInitializationMode", 0.0);
    check(rig.enter_initialization(rig.c), "rig enterInitializationMode", 0.0);
    check(strut.exit_initialization(strut.c), "strut exitInitializationMode", 0.0);
    check(rig.exit_initialization(rig.c), "rig exitInitializationMode", 0.0);
    check(strut.set_integer(strut.c, vr_cmd, 2, cmd), "strut setInteger", 0.0);
    start = seconds();
    for (k = 0; k <= n; k++) {
        double t = (double)k * h, road_values[2], xv[2], F[1], body[2];
        road_values[0] = z_road[k];
        road_values[1] = v_road[k];
        check(rig.set_real(rig.c, vr_road, 2, road_values), "rig setReal", t);
        check(rig.get_real(rig.c, vr_xv, 2, xv), "rig getReal", t);
        check(strut.set_real(strut.c, vr_strut_xv, 2, xv), "strut setReal", t);
        check(strut.get_real(strut.c, vr_F, 1, F), "strut getReal", t);
        check(rig.set_real(rig.c, vr_F_strut, 1, F), "rig setReal", t);
        check(rig.get_real(rig.c, vr_body, 2, body), "rig getReal", t);
        if (out != NULL) {
            fprintf(out, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t, z_road[k], body[0], body[1], xv[0], xv[1],
                    F[0]);
        }
        if (k == n) {
            break;
        }
        if (split) {
            t0 = seconds();
            check(strut.do_step(strut.c, t, h, fmi2True), "strut doStep", t);
            t1 = seconds();
            check(rig.do_step(rig.c, t, h, fmi2True), "rig doStep", t);
            strut_seconds += t1 - t0;
            rig_seconds += seconds() - t1;
        } else {
            check(strut.do_step(strut.c, t, h, fmi2True), "strut doStep", t);
            check(rig.do_step(rig.c, t, h, fmi2True), "rig doStep", t);
        }
    }
    elapsed = seconds() - start;
    check(strut.terminate(strut.c), "strut terminate", (double)n * h);
    check(rig.terminate(rig.c), "rig terminate", (double)n * h);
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
