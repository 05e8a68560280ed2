/* Two-state damper as look-up tables (mirror of strut_physics/damper.py): linear interpolation,
 * end segments extrapolated linearly, one shared speed column. */
#ifndef STRUT_DAMPER_H
#define STRUT_DAMPER_H

#include <stddef.h>

#include "model_status.h"

#define DAMPER_SOURCE_LEN 1024

typedef struct DamperTables {
    size_t n;
    double *v, *D_on, *D_off;       /* owned, n each */
    size_t last;                    /* the interval damper_force found last: a cache, written through
                                     * const pointers (every DamperTables lives in a malloc'ed Strut) */
    char source[DAMPER_SOURCE_LEN]; /* file name or "built-in illustrative tables" */
} DamperTables;

/* Copies the columns (n rows each) after validate_tables; *t is empty (n = 0) on error. */
model_status damper_tables_init(DamperTables *t, const double *v, const double *D_on, const double *D_off,
                                size_t n, const char *source, char *msg);
model_status damper_tables_default(DamperTables *t, char *msg);
/* Reads a CSV with a header v,D_on,D_off (any order; '#' lines are comments), as DamperTables.from_csv. */
model_status damper_tables_from_csv(DamperTables *t, const char *path, char *msg);
void damper_tables_free(DamperTables *t);
model_status validate_tables(const double *v, size_t n_v, const double *D_on, size_t n_on,
                             const double *D_off, size_t n_off, const char *source, char *msg);
/* Resisting force D(v) [N] of the table picked by the valve state (hard = 1: D_on). */
double damper_force(const DamperTables *t, double v, int hard);

#endif
