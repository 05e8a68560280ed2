/* A timing host without Python: the CPU time of the native strut FMU's co-simulation step.
 *
 *   cpu_host STRUT_DIR STRUT_GUID RIG_DIR RIG_GUID ROAD_FILE H N SPRING DAMPER REPEAT
 *
 * *_DIR: an extracted FMU (binaries/linux64/<Model>.so, resources/). ROAD_FILE: N + 1 lines
 * "z_road v_road" at t_k = k h. Two loops, each run REPEAT times on fresh instances:
 *
 * - coupled: the loop of cosim.fmu.hosting.run_sdof (road into the rig, the rig's x and v into the
 *   strut, the strut's F into the rig, then both doStep), which records x, v and F;
 * - strut alone: the strut driven by the recorded x and v, per step the calls a co-simulation
 *   master makes of it (setReal x and v, getReal F, doStep), checked to give the recorded F.
 *
 * Prints "RESULT {...}" with the best CPU time (CLOCK_PROCESS_CPUTIME_ID: what the process ran, not
 * what a loaded machine made it wait) of each loop. Under callgrind, the inclusive instruction
 * counts of coupled_loop and strut_loop are the two loops' costs, whatever the machine's load.
 * Exit code 0 on success, 1 on a failed call (its FMU's log is on stderr) or a differing force. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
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
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2DoStepTYPE *do_step;
    fmi2Component c;
} Fmu;

typedef struct Case {
    const char *dir[2], *guid[2];
    double h, *z_road, *v_road, *x, *v, *F;
    long n;
    int cmd[2];
} Case;

/* Value references: the snapshot tests pin them (tests/snapshots/). */
enum { S_X = 0, S_V = 1, S_SPRING = 2, S_DAMPER = 3, S_F = 4 };
enum { R_F_STRUT = 0, R_Z_ROAD = 1, R_V_ROAD = 2, R_X = 6, R_V = 7 };
static const char *const MODELS[2] = {"HydroPneumaticStrut", "SprungMassRig"};

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    fprintf(stderr, "[%s %d %s] %s\n", name, (int)status, category, message);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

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

static void open_library(Fmu *fmu, const char *dir, const char *model)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, model);
    fmu->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (fmu->library == NULL) {
        fprintf(stderr, "dlopen %s: %s\n", path, dlerror());
        exit(1);
    }
    *(void **)&fmu->instantiate = symbol(fmu->library, "fmi2Instantiate");
    *(void **)&fmu->free_instance = symbol(fmu->library, "fmi2FreeInstance");
    *(void **)&fmu->setup_experiment = symbol(fmu->library, "fmi2SetupExperiment");
    *(void **)&fmu->enter_initialization = symbol(fmu->library, "fmi2EnterInitializationMode");
    *(void **)&fmu->exit_initialization = symbol(fmu->library, "fmi2ExitInitializationMode");
    *(void **)&fmu->get_real = symbol(fmu->library, "fmi2GetReal");
    *(void **)&fmu->set_real = symbol(fmu->library, "fmi2SetReal");
    *(void **)&fmu->set_integer = symbol(fmu->library, "fmi2SetInteger");
    *(void **)&fmu->do_step = symbol(fmu->library, "fmi2DoStep");
}

/* A fresh instance, initialised and in step mode. */
static void start(Fmu *fmu, const char *dir, const char *model, const char *guid)
{
    char uri[4096];
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    fmu->c = fmu->instantiate(model, fmi2CoSimulation, guid, uri, &CALLBACKS, fmi2False, fmi2False);
    if (fmu->c == NULL) {
        fprintf(stderr, "fmi2Instantiate %s failed\n", model);
        exit(1);
    }
    check(fmu->setup_experiment(fmu->c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "setupExperiment", 0.0);
    check(fmu->enter_initialization(fmu->c), "enterInitializationMode", 0.0);
    check(fmu->exit_initialization(fmu->c), "exitInitializationMode", 0.0);
}

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The loop of run_sdof; records x, v and F at every t_k. */
__attribute__((noinline)) static void coupled_loop(Fmu *strut, Fmu *rig, Case *cs)
{
    const fmi2ValueReference vr_road[2] = {R_Z_ROAD, R_V_ROAD}, vr_xv[2] = {R_X, R_V};
    const fmi2ValueReference vr_F_strut[1] = {R_F_STRUT}, vr_strut_xv[2] = {S_X, S_V}, vr_F[1] = {S_F};
    long k;
    for (k = 0; k <= cs->n; k++) {
        double t = (double)k * cs->h, road[2], xv[2], F[1];
        road[0] = cs->z_road[k];
        road[1] = cs->v_road[k];
        check(rig->set_real(rig->c, vr_road, 2, road), "rig setReal", t);
        check(rig->get_real(rig->c, vr_xv, 2, xv), "rig getReal", t);
        check(strut->set_real(strut->c, vr_strut_xv, 2, xv), "strut setReal", t);
        check(strut->get_real(strut->c, vr_F, 1, F), "strut getReal", t);
        check(rig->set_real(rig->c, vr_F_strut, 1, F), "rig setReal", t);
        cs->x[k] = xv[0];
        cs->v[k] = xv[1];
        cs->F[k] = F[0];
        if (k == cs->n) {
            break;
        }
        check(strut->do_step(strut->c, t, cs->h, fmi2True), "strut doStep", t);
        check(rig->do_step(rig->c, t, cs->h, fmi2True), "rig doStep", t);
    }
}

/* The strut alone on the recorded x and v: the calls a master makes of it per step. Returns the
 * number of steps whose force differs from the recorded one (0: the same run). */
__attribute__((noinline)) static long strut_loop(Fmu *strut, const Case *cs)
{
    const fmi2ValueReference vr_strut_xv[2] = {S_X, S_V}, vr_F[1] = {S_F};
    long k, differing = 0;
    for (k = 0; k <= cs->n; k++) {
        double t = (double)k * cs->h, xv[2], F[1];
        xv[0] = cs->x[k];
        xv[1] = cs->v[k];
        check(strut->set_real(strut->c, vr_strut_xv, 2, xv), "strut setReal", t);
        check(strut->get_real(strut->c, vr_F, 1, F), "strut getReal", t);
        differing += F[0] != cs->F[k];
        if (k == cs->n) {
            break;
        }
        check(strut->do_step(strut->c, t, cs->h, fmi2True), "strut doStep", t);
    }
    return differing;
}

static void read_road(Case *cs, const char *file)
{
    FILE *road = fopen(file, "r");
    long k;
    size_t size = (size_t)(cs->n + 1) * sizeof(double);
    cs->z_road = malloc(size);
    cs->v_road = malloc(size);
    cs->x = malloc(size);
    cs->v = malloc(size);
    cs->F = malloc(size);
    if (road == NULL || !cs->z_road || !cs->v_road || !cs->x || !cs->v || !cs->F) {
        fprintf(stderr, "cannot read %s\n", file);
        exit(1);
    }
    for (k = 0; k <= cs->n; k++) {
        if (fscanf(road, "%lf %lf", &cs->z_road[k], &cs->v_road[k]) != 2) {
            fprintf(stderr, "%s: line %ld unreadable\n", file, k + 1);
            exit(1);
        }
    }
    fclose(road);
}

int main(int argc, char **argv)
{
    Fmu fmu[2];
    Case cs;
    double coupled_best = 1e300, strut_best = 1e300, t0;
    long differing = 0;
    int i, r, repeat;
    const fmi2ValueReference vr_cmd[2] = {S_SPRING, S_DAMPER};
    if (argc != 11) {
        fprintf(stderr, "usage: %s STRUT_DIR STRUT_GUID RIG_DIR RIG_GUID ROAD_FILE H N SPRING DAMPER REPEAT\n", argv[0]);
        return 2;
    }
    for (i = 0; i < 2; i++) {
        cs.dir[i] = argv[1 + 2 * i];
        cs.guid[i] = argv[2 + 2 * i];
        open_library(&fmu[i], cs.dir[i], MODELS[i]);
    }
    cs.h = atof(argv[6]);
    cs.n = atol(argv[7]);
    cs.cmd[0] = atoi(argv[8]);
    cs.cmd[1] = atoi(argv[9]);
    repeat = atoi(argv[10]);
    read_road(&cs, argv[5]);
    for (r = 0; r < repeat; r++) {
        for (i = 0; i < 2; i++) {
            start(&fmu[i], cs.dir[i], MODELS[i], cs.guid[i]);
        }
        check(fmu[0].set_integer(fmu[0].c, vr_cmd, 2, cs.cmd), "strut setInteger", 0.0);
        t0 = cpu_seconds();
        coupled_loop(&fmu[0], &fmu[1], &cs);
        t0 = cpu_seconds() - t0;
        coupled_best = t0 < coupled_best ? t0 : coupled_best;
        for (i = 0; i < 2; i++) {
            fmu[i].free_instance(fmu[i].c);
        }
    }
    for (r = 0; r < repeat; r++) {
        start(&fmu[0], cs.dir[0], MODELS[0], cs.guid[0]);
        check(fmu[0].set_integer(fmu[0].c, vr_cmd, 2, cs.cmd), "strut setInteger", 0.0);
        t0 = cpu_seconds();
        differing += strut_loop(&fmu[0], &cs);
        t0 = cpu_seconds() - t0;
        strut_best = t0 < strut_best ? t0 : strut_best;
        fmu[0].free_instance(fmu[0].c);
    }
    printf("RESULT {\"steps\": %ld, \"h\": %.17g, \"repeat\": %d, \"coupled_cpu_seconds\": %.9g, "
           "\"strut_cpu_seconds\": %.9g, \"differing_forces\": %ld}\n", cs.n, cs.h, repeat, coupled_best, strut_best,
           differing);
    return differing != 0;
}
