/* The FMI 3.0 twin of c_host.c: the native strut FMU on the native rig FMU, both FMI 3.0
 * co-simulation, loaded with dlopen and driven through function pointers in the same loop
 * (t_k = k h: road into the rig, rig x and v into the strut, strut F into the rig, then both step).
 *
 *   c_host_fmi3 STRUT_DIR STRUT_TOKEN RIG_DIR RIG_TOKEN ROAD_FILE H N SPRING DAMPER OUT_FILE|- [SPLIT]
 *
 * The arguments, the output file and the RESULT line are c_host.c's; *_DIR is an extracted FMI 3.0
 * FMU (binaries/x86_64-linux/<Model>.so, resources/), *_TOKEN its instantiationToken.
 *
 * Built with -DC_HOST_LINKED, the host loads nothing: both FMUs' sources are linked into it, built
 * with FMI3_FUNCTION_PREFIX Strut_ and Rig_ (tests/native/test_prefix_link.py). */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi3Functions.h"

typedef struct Fmu {
    void *library;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_initialization;
    fmi3ExitInitializationModeTYPE *exit_initialization;
    fmi3TerminateTYPE *terminate;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetFloat64TYPE *set_float64;
    fmi3SetInt32TYPE *set_int32;
    fmi3DoStepTYPE *do_step;
    fmi3Instance c;
} Fmu;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    fprintf(stderr, "[%s %d %s] %s\n", (const char *)env, (int)status, category, message);
}

#ifdef C_HOST_LINKED
typedef struct LinkedSymbol { const char *name; void *address; } LinkedSymbol;

#define LINKED(P)                                                                                                 \
    extern fmi3InstantiateCoSimulationTYPE P##fmi3InstantiateCoSimulation;                                       \
    extern fmi3FreeInstanceTYPE P##fmi3FreeInstance;                                                              \
    extern fmi3EnterInitializationModeTYPE P##fmi3EnterInitializationMode;                                        \
    extern fmi3ExitInitializationModeTYPE P##fmi3ExitInitializationMode;                                          \
    extern fmi3TerminateTYPE P##fmi3Terminate;                                                                    \
    extern fmi3GetFloat64TYPE P##fmi3GetFloat64;                                                                  \
    extern fmi3SetFloat64TYPE P##fmi3SetFloat64;                                                                  \
    extern fmi3SetInt32TYPE P##fmi3SetInt32;                                                                      \
    extern fmi3DoStepTYPE P##fmi3DoStep;                                                                          \
    static const LinkedSymbol P##symbols[] = {                                                                    \
        {"fmi3InstantiateCoSimulation", (void *)P##fmi3InstantiateCoSimulation},                                  \
        {"fmi3FreeInstance", (void *)P##fmi3FreeInstance},                                                        \
        {"fmi3EnterInitializationMode", (void *)P##fmi3EnterInitializationMode},                                  \
        {"fmi3ExitInitializationMode", (void *)P##fmi3ExitInitializationMode},                                    \
        {"fmi3Terminate", (void *)P##fmi3Terminate}, {"fmi3GetFloat64", (void *)P##fmi3GetFloat64},               \
        {"fmi3SetFloat64", (void *)P##fmi3SetFloat64}, {"fmi3SetInt32", (void *)P##fmi3SetInt32},                 \
        {"fmi3DoStep", (void *)P##fmi3DoStep}, {NULL, NULL}};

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

static void load(Fmu *fmu, const char *dir, const char *model, const char *token, const char *instance)
{
    char path[4096], resources[4096];
    snprintf(path, sizeof path, "%s/binaries/x86_64-linux/%s.so", dir, model);
    snprintf(resources, sizeof resources, "%s/resources/", dir);
#ifdef C_HOST_LINKED
    fmu->library = (void *)(strcmp(model, "HydroPneumaticStrut") == 0 ? Strut_symbols : Rig_symbols);
#else
    fmu->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
    if (fmu->library == NULL) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        exit(1);
    }
    *(void **)&fmu->instantiate = symbol(fmu->library, "fmi3InstantiateCoSimulation");
    *(void **)&fmu->free_instance = symbol(fmu->library, "fmi3FreeInstance");
    *(void **)&fmu->enter_initialization = symbol(fmu->library, "fmi3EnterInitializationMode");
    *(void **)&fmu->exit_initialization = symbol(fmu->library, "fmi3ExitInitializationMode");
    *(void **)&fmu->terminate = symbol(fmu->library, "fmi3Terminate");
    *(void **)&fmu->get_float64 = symbol(fmu->library, "fmi3GetFloat64");
    *(void **)&fmu->set_float64 = symbol(fmu->library, "fmi3SetFloat64");
    *(void **)&fmu->set_int32 = symbol(fmu->library, "fmi3SetInt32");
    *(void **)&fmu->do_step = symbol(fmu->library, "fmi3DoStep");
    fmu->c = fmu->instantiate(instance, token, resources, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                              (fmi3InstanceEnvironment)instance, logger, NULL);
    if (fmu->c == NULL) {
        fprintf(stderr, "fmi3InstantiateCoSimulation %s failed\n", model);
        exit(1);
    }
}

static void check(fmi3Status status, const char *call, double t)
{
    if (status != fmi3OK) {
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

static void step(Fmu *fmu, double t, double h, const char *call)
{
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    check(fmu->do_step(fmu->c, t, h, fmi3True, &event, &terminate, &early, &last), call, t);
}

/* Value references: FMI 2's (the snapshot tests pin them, tests/snapshots/). */
enum { S_X = 0, S_V = 1, S_SPRING = 2, S_DAMPER = 3, S_F = 4 };
enum { R_F_STRUT = 0, R_Z_ROAD = 1, R_V_ROAD = 2, R_Z_BODY = 3, R_A_BODY = 5, R_X = 6, R_V = 7 };

/* The loop of c_host.c; returns the seconds it took (the doStep calls' in *strut_s, *rig_s with split). */
static double run(Fmu *strut, Fmu *rig, const double *z_road, const double *v_road, double h, long n, FILE *out,
                  int split, double *strut_s, double *rig_s)
{
    const fmi3ValueReference vr_road[2] = {R_Z_ROAD, R_V_ROAD}, vr_xv[2] = {R_X, R_V}, vr_body[2] = {R_Z_BODY, R_A_BODY};
    const fmi3ValueReference vr_F_strut[1] = {R_F_STRUT}, vr_strut_xv[2] = {S_X, S_V}, vr_F[1] = {S_F};
    double start = seconds(), t0, t1;
    long k;
    for (k = 0; k <= n; k++) {
        double t = (double)k * h, road_values[2], xv[2], F[1], body[2];
        road_values[0] = z_road[k];
        road_values[1] = v_road[k];
        check(rig->set_float64(rig->c, vr_road, 2, road_values, 2), "rig setFloat64", t);
        check(rig->get_float64(rig->c, vr_xv, 2, xv, 2), "rig getFloat64", t);
        check(strut->set_float64(strut->c, vr_strut_xv, 2, xv, 2), "strut setFloat64", t);
        check(strut->get_float64(strut->c, vr_F, 1, F, 1), "strut getFloat64", t);
        check(rig->set_float64(rig->c, vr_F_strut, 1, F, 1), "rig setFloat64", t);
        check(rig->get_float64(rig->c, vr_body, 2, body, 2), "rig getFloat64", t);
        if (out != NULL) {
            fprintf(out, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t, z_road[k], body[0], body[1], xv[0], xv[1],
                    F[0]);
        }
        if (k == n) {
            break;
        }
        t0 = split ? seconds() : 0.0;
        step(strut, t, h, "strut doStep");
        t1 = split ? seconds() : 0.0;
        step(rig, t, h, "rig doStep");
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
    fmi3Int32 cmd[2];
    const fmi3ValueReference vr_cmd[2] = {S_SPRING, S_DAMPER};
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
    check(strut.enter_initialization(strut.c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "strut enterInitializationMode",
          0.0);
    check(rig.enter_initialization(rig.c, fmi3False, 0.0, 0.0, fmi3False, 0.0), "rig enterInitializationMode", 0.0);
    check(strut.exit_initialization(strut.c), "strut exitInitializationMode", 0.0);
    check(rig.exit_initialization(rig.c), "rig exitInitializationMode", 0.0);
    check(strut.set_int32(strut.c, vr_cmd, 2, cmd, 2), "strut setInt32", 0.0);
    elapsed = run(&strut, &rig, z_road, v_road, h, n, out, argc == 12 && atoi(argv[11]) == 1, &strut_seconds,
                  &rig_seconds);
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
