/* Test-only driver of the native strut physics: reads a scenario on stdin, prints results.
 * Used by tests/native/test_physics_equivalence.py, which runs the same scenario through
 * strut_physics (Python) and compares. One command per line:
 *   preset sdof_rig|characterisation_rig      param NAME VALUE      resource_dir PATH
 *   create                                    reset t0 x0 v0        out x v
 *   step t h x v spring_cmd damper_cmd        xend
 *   trace N            then N rows "t h x v spring_cmd damper_cmd": outputs at (x, v), then step
 *   rig_param NAME VALUE   rig_create EXTRAPOLATE   rig_reset z0 v0   rig_step t h F   rig_out F z_road v_road
 *   rig_act h z_road v_road  (the actuator's lag over a step; no reply)
 *   sdof N h           then N + 1 rows "t z_road v_road spring_cmd damper_cmd": the co-simulation
 *                      loop of strut_physics/sdof.py (outputs, rig step, strut step; outputs only on the last)
 *   save SLOT   load SLOT   corrupt SLOT OFFSET VALUE (one byte)   same SLOT SLOT (blobs equal)   state_size
 *   repr x             model_repr(x), Python's repr(x)
 *   pow x y            model_pow(x, y), Python's x ** y
 *   timing N           N strut + rig steps of 1 ms (SDOF coupling, the current strut), prints ns per step
 * Replies: "ok", "err KIND MESSAGE", "out <17 numbers>", "sdof <17 + 3 numbers>", "rig <9 numbers>". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>

#include "rig.h"
#include "strut.h"
#include "vehicle.h"

#define LINE_LEN 8192
#define SLOTS 8

static StrutParameters params;
static char strings[2][LINE_LEN];
static char resource_dir[LINE_LEN];
static int have_resource_dir = 0;
static Strut *strut = NULL;
static RigParameters rig_params;
static SprungMass rig;
static void *slots[SLOTS];

static int vehicle_command(const char *cmd, const char *args);  /* veh_* commands, at the end */

static void print_err(model_status status, const char *msg)
{
    printf("err %s %s\n", model_status_name(status), msg);
}

static void print_outputs(const char *tag, const StrutOutputs *o)
{
    printf("%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %d %d %.17g", tag,
           o->F, o->F_gas, o->F_damper, o->F_friction, o->F_stop, o->p1, o->p2, o->p_junction, o->T1, o->T2, o->V1,
           o->V2, o->Q1, o->Q2, o->spring_state, o->damper_state, o->m_added);
}

static int set_param(const char *name, const char *value)
{
    const StrutParameterInfo *f = strut_parameter_info(name);
    char *base = (char *)&params;
    if (f == NULL) {
        printf("err driver unknown parameter %s\n", name);
        return 0;
    }
    switch (f->kind) {
    case PARAM_REAL:
        *(double *)(base + f->offset) = strtod(value, NULL);
        break;
    case PARAM_INT:
    case PARAM_BOOL:
        *(int *)(base + f->offset) = atoi(value);
        break;
    case PARAM_STR: {
        int k = strcmp(name, "gas_model") == 0 ? 0 : 1;
        snprintf(strings[k], LINE_LEN, "%s", value);
        *(const char **)(base + f->offset) = strings[k];
        break;
    }
    }
    return 1;
}

static int read_line(char *line)
{
    size_t n;
    if (fgets(line, LINE_LEN, stdin) == NULL) {
        return 0;
    }
    n = strlen(line);
    while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r')) {
        line[--n] = '\0';
    }
    return 1;
}

static void run_trace(long n)
{
    char line[LINE_LEN], msg[MODEL_MSG_LEN];
    long i;
    int failed = 0;
    for (i = 0; i < n; i++) {
        double t, h, x, v;
        int s, d;
        StrutOutputs o;
        model_status status;
        if (!read_line(line)) {
            break;
        }
        if (failed) {
            continue;
        }
        sscanf(line, "%lf %lf %lf %lf %d %d", &t, &h, &x, &v, &s, &d);
        status = strut_outputs(strut, x, v, &o, msg);
        if (status != MODEL_OK) {
            print_err(status, msg);
            failed = 1;
            continue;
        }
        print_outputs("out", &o);
        printf("\n");
        status = strut_step(strut, t, h, x, v, s, d, msg);
        if (status != MODEL_OK) {
            print_err(status, msg);
            failed = 1;
        }
    }
    printf("end\n");
}

static void run_sdof(long n, double h)
{
    char line[LINE_LEN], msg[MODEL_MSG_LEN];
    long k;
    int failed = 0;
    for (k = 0; k <= n; k++) {
        double t, z_road, v_road, x, v, a_body;
        int s, d;
        StrutOutputs o;
        model_status status;
        if (!read_line(line)) {
            break;
        }
        if (failed) {
            continue;
        }
        sscanf(line, "%lf %lf %lf %d %d", &t, &z_road, &v_road, &s, &d);
        x = rig.z - z_road;
        v = rig.vz - v_road;
        status = strut_outputs(strut, x, v, &o, msg);
        if (status != MODEL_OK) {
            print_err(status, msg);
            failed = 1;
            continue;
        }
        a_body = rig_acceleration(&rig, o.F, rig.vz);
        print_outputs("sdof", &o);
        printf(" %.17g %.17g %.17g\n", rig.z, rig.vz, a_body);
        if (k == n) {
            break;
        }
        status = rig_step(&rig, t, h, o.F, msg);
        if (status == MODEL_OK) {
            status = strut_step(strut, t, h, x, v, s, d, msg);
        }
        if (status != MODEL_OK) {
            print_err(status, msg);
            failed = 1;
        }
    }
    printf("end\n");
}

/* The cost of one 1 ms step of strut + rig in SDOF coupling (the driver's current strut). */
static void run_timing(long n)
{
    char msg[MODEL_MSG_LEN];
    const double h = 1e-3;
    double F_sum = 0.0, seconds;
    long k;
    clock_t start;
    SprungMass r;
    RigParameters rp;
    rig_parameters_default(&rp);
    rig_init(&r, &rp, 1, msg);
    strut_reset(strut, 0.0, 0.0, 0.0, msg);
    start = clock();
    for (k = 0; k < n; k++) {
        double t = (double)k * h;
        double z_road = 0.03 * sin(2.0 * 3.141592653589793 * 1.5 * t);
        double v_road = 0.03 * 2.0 * 3.141592653589793 * 1.5 * cos(2.0 * 3.141592653589793 * 1.5 * t);
        double x = r.z - z_road, v = r.vz - v_road;
        StrutOutputs o;
        if (strut_outputs(strut, x, v, &o, msg) != MODEL_OK || rig_step(&r, t, h, o.F, msg) != MODEL_OK ||
            strut_step(strut, t, h, x, v, (k / 700) % 2, (k / 300) % 2, msg) != MODEL_OK) {
            printf("err timing %s\n", msg);
            return;
        }
        F_sum += o.F;
    }
    seconds = (double)(clock() - start) / CLOCKS_PER_SEC;
    printf("timing %.6g ns_per_step over %ld steps (mean F %.6g N)\n", 1e9 * seconds / (double)n, n,
           F_sum / (double)n);
}

int main(void)
{
    char line[LINE_LEN], cmd[64], a[LINE_LEN], msg[MODEL_MSG_LEN];
    strut_parameters_default(&params);
    rig_parameters_default(&rig_params);
    memset(&rig, 0, sizeof rig);
    while (read_line(line)) {
        model_status status = MODEL_OK;
        int consumed = 0;
        cmd[0] = '\0';
        if (sscanf(line, "%63s %n", cmd, &consumed) < 1) {
            continue;
        }
        if (vehicle_command(cmd, line + consumed)) {
            continue;
        }
        if (strcmp(cmd, "preset") == 0) {
            if (strcmp(line + consumed, "characterisation_rig") == 0) {
                strut_parameters_characterisation_rig(&params);
            } else {
                strut_parameters_default(&params);
            }
            continue;
        }
        if (strcmp(cmd, "param") == 0) {
            char name[128];
            int used = 0;
            sscanf(line + consumed, "%127s%n", name, &used);
            {
                const char *value = line + consumed + used;
                if (*value == ' ') {
                    value++;
                }
                set_param(name, value);
            }
            continue;
        }
        if (strcmp(cmd, "resource_dir") == 0) {
            snprintf(resource_dir, sizeof resource_dir, "%s", line + consumed);
            have_resource_dir = 1;
            continue;
        }
        if (strut == NULL && (strcmp(cmd, "reset") == 0 || strcmp(cmd, "step") == 0 || strcmp(cmd, "out") == 0 ||
                              strcmp(cmd, "xend") == 0 || strcmp(cmd, "save") == 0 || strcmp(cmd, "load") == 0 ||
                              strcmp(cmd, "timing") == 0)) {
            printf("err driver no strut\n");
            continue;
        }
        if (strcmp(cmd, "trace") == 0 || strcmp(cmd, "sdof") == 0) {
            if (strut == NULL) {
                long n = atol(line + consumed) + (strcmp(cmd, "sdof") == 0);
                while (n-- > 0 && read_line(line)) {
                }
                printf("err driver no strut\nend\n");
                continue;
            }
        }
        if (strcmp(cmd, "create") == 0) {
            strut_free(strut);
            strut = NULL;
            status = strut_create(&strut, &params, have_resource_dir ? resource_dir : NULL, msg);
            if (status == MODEL_OK && strut == NULL) {
                printf("err driver strut_create returned OK without a strut\n");
                continue;
            }
            if (status != MODEL_OK && strut != NULL) {
                printf("err driver strut_create failed but left a strut\n");
                continue;
            }
        } else if (strcmp(cmd, "reset") == 0) {
            double t0, x0, v0;
            sscanf(line + consumed, "%lf %lf %lf", &t0, &x0, &v0);
            status = strut_reset(strut, t0, x0, v0, msg);
        } else if (strcmp(cmd, "step") == 0) {
            double t, h, x, v;
            int s, d;
            sscanf(line + consumed, "%lf %lf %lf %lf %d %d", &t, &h, &x, &v, &s, &d);
            status = strut_step(strut, t, h, x, v, s, d, msg);
        } else if (strcmp(cmd, "out") == 0) {
            double x, v;
            StrutOutputs o;
            sscanf(line + consumed, "%lf %lf", &x, &v);
            status = strut_outputs(strut, x, v, &o, msg);
            if (status == MODEL_OK) {
                print_outputs("out", &o);
                printf("\n");
                continue;
            }
        } else if (strcmp(cmd, "xend") == 0) {
            printf("xend %d %.17g\n", strut_has_x_end(strut), strut_has_x_end(strut) ? strut_x_end(strut) : 0.0);
            continue;
        } else if (strcmp(cmd, "trace") == 0) {
            run_trace(atol(line + consumed));
            continue;
        } else if (strcmp(cmd, "sdof") == 0) {
            long n;
            double h;
            sscanf(line + consumed, "%ld %lf", &n, &h);
            run_sdof(n, h);
            continue;
        } else if (strcmp(cmd, "rig_param") == 0) {
            char name[128];
            double value;
            sscanf(line + consumed, "%127s %s", name, a);
            value = strtod(a, NULL);
            if (strcmp(name, "m") == 0) {
                rig_params.m = value;
            } else if (strcmp(name, "g") == 0) {
                rig_params.g = value;
            } else if (strcmp(name, "F_static") == 0) {
                rig_params.F_static = value;
                rig_params.F_static_set = 1;
            } else if (strcmp(name, "F_bearing") == 0) {
                rig_params.F_bearing = value;
            } else if (strcmp(name, "v_bearing") == 0) {
                rig_params.v_bearing = value;
            } else if (strcmp(name, "tau_actuator") == 0) {
                rig_params.tau_actuator = value;
            } else if (strcmp(name, "F_actuator_max") == 0) {
                rig_params.F_actuator_max = value;
            }
            continue;
        } else if (strcmp(cmd, "rig_create") == 0) {
            status = rig_init(&rig, &rig_params, atoi(line + consumed), msg);
        } else if (strcmp(cmd, "rig_reset") == 0) {
            double z0, v0;
            sscanf(line + consumed, "%lf %lf", &z0, &v0);
            rig_reset(&rig, z0, v0);
        } else if (strcmp(cmd, "rig_step") == 0) {
            double t, h, F;
            sscanf(line + consumed, "%lf %lf %lf", &t, &h, &F);
            status = rig_step(&rig, t, h, F, msg);
        } else if (strcmp(cmd, "rig_act") == 0) {
            double h, z, v;
            sscanf(line + consumed, "%lf %lf %lf", &h, &z, &v);
            rig_step_actuator(&rig, h, z, v);
            continue;
        } else if (strcmp(cmd, "rig_out") == 0) {
            double F, z, v;
            RigOutputs o;
            sscanf(line + consumed, "%lf %lf %lf", &F, &z, &v);
            rig_outputs(&rig, F, z, v, &o);
            printf("rig %.17g %.17g %.17g %.17g %.17g %d %.17g %.17g %.17g\n", o.z_body, o.v_body, o.a_body, o.x, o.v,
                   rig_step_taken(&rig), rig_F_end(&rig), rig_h_prev(&rig), o.z_actuator);
            continue;
        } else if (strcmp(cmd, "save") == 0) {
            int k = atoi(line + consumed) % SLOTS;
            free(slots[k]);
            slots[k] = malloc(strut_state_size());
            strut_get_state(strut, slots[k]);
        } else if (strcmp(cmd, "load") == 0) {
            status = strut_set_state(strut, slots[atoi(line + consumed) % SLOTS], msg);
        } else if (strcmp(cmd, "corrupt") == 0) {
            int k, value;
            long offset;
            sscanf(line + consumed, "%d %ld %d", &k, &offset, &value);
            ((unsigned char *)slots[k % SLOTS])[offset] = (unsigned char)value;
        } else if (strcmp(cmd, "same") == 0) {
            int k1, k2;
            sscanf(line + consumed, "%d %d", &k1, &k2);
            printf("same %d\n", memcmp(slots[k1 % SLOTS], slots[k2 % SLOTS], strut_state_size()) == 0);
            continue;
        } else if (strcmp(cmd, "state_size") == 0) {
            printf("state_size %lu\n", (unsigned long)strut_state_size());
            continue;
        } else if (strcmp(cmd, "repr") == 0) {
            char text[40];
            printf("repr %s\n", model_repr(text, strtod(line + consumed, NULL)));
            continue;
        } else if (strcmp(cmd, "pow") == 0) {
            double x, y;
            sscanf(line + consumed, "%lf %lf", &x, &y);
            printf("pow %.17g\n", model_pow(x, y));
            continue;
        } else if (strcmp(cmd, "timing") == 0) {
            run_timing(atol(line + consumed));
            continue;
        } else {
            printf("err driver unknown command %s\n", cmd);
            continue;
        }
        if (status == MODEL_OK) {
            printf("ok\n");
        } else {
            print_err(status, msg);
        }
    }
    strut_free(strut);
    {
        int k;
        for (k = 0; k < SLOTS; k++) {
            free(slots[k]);
        }
    }
    return 0;
}

/* ---- the vehicle (strut_physics/vehicle.py) -----------------------------------------------------
 *   veh_param NAME VALUE    veh_create EXTRAPOLATE    veh_state ("vstate t <16 states>")
 *   veh_step t h F_fl F_fr F_rl F_rr z_road(4) v_road(4) steer    veh_out F(4) z_road(4) v_road(4) steer
 *   veh_loop N h k c   then N rows "z_road(4) v_road(4) steer": the vehicle on linear stand-in struts
 *                      F_c = F_static - k x_c - c v_c: the outputs ("veh <25 numbers>"), then a step; "end" */
static VehicleParameters vehicle_params;
static Vehicle vehicle;
static int vehicle_params_ready = 0, vehicle_ready = 0;

static int vehicle_set_param(const char *name, double value)
{
    static const struct { const char *name; size_t offset; } FIELDS[] = {
        {"m_body", offsetof(VehicleParameters, m_body)}, {"m_wheel", offsetof(VehicleParameters, m_wheel)},
        {"wheelbase", offsetof(VehicleParameters, wheelbase)}, {"track", offsetof(VehicleParameters, track)},
        {"h_cg", offsetof(VehicleParameters, h_cg)}, {"r_roll", offsetof(VehicleParameters, r_roll)},
        {"r_pitch", offsetof(VehicleParameters, r_pitch)}, {"r_yaw", offsetof(VehicleParameters, r_yaw)},
        {"k_tyre", offsetof(VehicleParameters, k_tyre)}, {"c_tyre", offsetof(VehicleParameters, c_tyre)},
        {"C_alpha", offsetof(VehicleParameters, C_alpha)}, {"mu", offsetof(VehicleParameters, mu)},
        {"n_load", offsetof(VehicleParameters, n_load)}, {"speed", offsetof(VehicleParameters, speed)},
        {"seat_x", offsetof(VehicleParameters, seat_x)}, {"seat_y", offsetof(VehicleParameters, seat_y)},
        {"g", offsetof(VehicleParameters, g)}, {"F_static", offsetof(VehicleParameters, F_static)},
        {"max_step", offsetof(VehicleParameters, max_step)},
    };
    size_t i;
    for (i = 0; i < sizeof FIELDS / sizeof FIELDS[0]; i++) {
        if (strcmp(FIELDS[i].name, name) == 0) {
            *(double *)((char *)&vehicle_params + FIELDS[i].offset) = value;
            vehicle_params.F_static_set |= strcmp(name, "F_static") == 0;
            return 1;
        }
    }
    printf("err driver unknown vehicle parameter %s\n", name);
    return 0;
}

static void vehicle_print_outputs(const VehicleOutputs *o)
{
    const double *v = &o->x_fl;  /* VehicleOutputs is 25 doubles in table order */
    int i;
    printf("veh");
    for (i = 0; i < (int)(sizeof *o / sizeof(double)); i++) {
        printf(" %.17g", v[i]);
    }
    printf("\n");
}

static int vehicle_read_inputs(const char *args, int with_forces, VehicleInputs *in)
{
    double *targets[13];
    int i, k = 0, used = 0;
    for (i = 0; i < 4; i++) {
        targets[k++] = with_forces ? &in->F_strut[i] : NULL;
    }
    for (i = 0; i < 4; i++) {
        targets[k++] = &in->z_road[i];
    }
    for (i = 0; i < 4; i++) {
        targets[k++] = &in->v_road[i];
    }
    targets[k++] = &in->steer;
    for (i = 0; i < k; i++) {
        if (targets[i] == NULL) {
            continue;
        }
        if (sscanf(args, "%lf%n", targets[i], &used) < 1) {
            return 0;
        }
        args += used;
    }
    return 1;
}

static void vehicle_loop(long n, double h, double k, double c)
{
    char line[LINE_LEN], msg[MODEL_MSG_LEN];
    VehicleInputs in;
    VehicleOutputs o;
    long i;
    int j, failed = 0;
    for (j = 0; j < 4; j++) {
        in.F_strut[j] = vehicle.F_body;
    }
    for (i = 0; i < n && read_line(line); i++) {
        const double *x = &o.x_fl, *v = &o.v_fl;
        if (failed || !vehicle_read_inputs(line, 0, &in)) {
            continue;
        }
        vehicle_outputs(&vehicle, &in, &o);
        vehicle_print_outputs(&o);
        for (j = 0; j < 4; j++) {
            in.F_strut[j] = vehicle.F_body - k * x[j] - c * v[j];
        }
        {
            model_status status = vehicle_step(&vehicle, (double)i * h, h, &in, msg);
            if (status != MODEL_OK) {
                print_err(status, msg);
                failed = 1;
            }
        }
    }
    printf("end\n");
}

static int vehicle_command(const char *cmd, const char *args)
{
    char msg[MODEL_MSG_LEN], name[128];
    VehicleInputs in;
    double t, h, value, k, c;
    long n;
    int consumed = 0;
    if (strncmp(cmd, "veh_", 4) != 0) {
        return 0;
    }
    if (!vehicle_params_ready) {
        vehicle_parameters_default(&vehicle_params);
        vehicle_params_ready = 1;
    }
    if (strcmp(cmd, "veh_param") == 0 && sscanf(args, "%127s %lf", name, &value) == 2) {
        vehicle_set_param(name, value);
    } else if (strcmp(cmd, "veh_create") == 0) {
        model_status status = vehicle_init(&vehicle, &vehicle_params, atoi(args), msg);
        vehicle_ready = status == MODEL_OK;
        status == MODEL_OK ? (void)printf("ok\n") : print_err(status, msg);
    } else if (!vehicle_ready) {
        printf("err driver no vehicle\n");
    } else if (strcmp(cmd, "veh_state") == 0) {
        int i;
        printf("vstate %.17g", vehicle.t);
        for (i = 0; i < VEHICLE_STATES; i++) {
            printf(" %.17g", vehicle.state[i]);
        }
        printf("\n");
    } else if (strcmp(cmd, "veh_step") == 0 && sscanf(args, "%lf %lf %n", &t, &h, &consumed) == 2 &&
               vehicle_read_inputs(args + consumed, 1, &in)) {
        model_status status = vehicle_step(&vehicle, t, h, &in, msg);
        status == MODEL_OK ? (void)printf("ok\n") : print_err(status, msg);
    } else if (strcmp(cmd, "veh_out") == 0 && vehicle_read_inputs(args, 1, &in)) {
        VehicleOutputs o;
        vehicle_outputs(&vehicle, &in, &o);
        vehicle_print_outputs(&o);
    } else if (strcmp(cmd, "veh_loop") == 0 && sscanf(args, "%ld %lf %lf %lf", &n, &h, &k, &c) == 4) {
        vehicle_loop(n, h, k, c);
    } else {
        printf("err driver bad vehicle command %s %s\n", cmd, args);
    }
    return 1;
}
