/* Two-state damper as look-up tables (mirror of strut_physics/damper.py).
 * D_on(v), D_off(v): resisting forces [N], same sign as v; linear interpolation, the end segments
 * extended linearly. The CSV reader follows DamperTables.from_csv: Python's csv module (excel
 * dialect) on the file's lines, '#' lines and blank lines skipped, a header v,D_on,D_off in any
 * order, numbers as Python's float() reads them. */
#include "damper.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const CSV_COLUMNS[3] = {"v", "D_on", "D_off"};

model_status validate_tables(const double *v, size_t n_v, const double *D_on, size_t n_on,
                             const double *D_off, size_t n_off, const char *source, char *msg)
{
    char a[32], b[32];
    size_t i, k;
    const char *names[2] = {"D_on", "D_off"};
    const double *tables[2];
    tables[0] = D_on;
    tables[1] = D_off;
    if (!(n_v == n_on && n_on == n_off)) {
        return model_fail(msg, MODEL_DAMPER_TABLE, "%s: columns differ in length (v %lu, D_on %lu, D_off %lu)", source,
                          (unsigned long)n_v, (unsigned long)n_on, (unsigned long)n_off);
    }
    if (n_v < 2) {
        return model_fail(msg, MODEL_DAMPER_TABLE, "%s: needs at least two rows, has %lu", source, (unsigned long)n_v);
    }
    for (i = 0; i < n_v; i++) {
        if (!isfinite(v[i])) {
            return model_fail(msg, MODEL_DAMPER_TABLE, "%s: v[%lu] = %s is not finite", source, (unsigned long)i,
                              model_repr(a, v[i]));
        }
        if (i && !(v[i] > v[i - 1])) {
            return model_fail(msg, MODEL_DAMPER_TABLE,
                              "%s: speeds must increase strictly, but v[%lu] = %s follows v[%lu] = %s", source,
                              (unsigned long)i, model_repr(a, v[i]), (unsigned long)(i - 1), model_repr(b, v[i - 1]));
        }
    }
    for (k = 0; k < 2; k++) {
        for (i = 0; i < n_v; i++) {
            double force = tables[k][i], speed = v[i];
            if (!isfinite(force)) {
                return model_fail(msg, MODEL_DAMPER_TABLE, "%s: %s[%lu] = %s is not finite", source, names[k],
                                  (unsigned long)i, model_repr(a, force));
            }
            if (force * speed < 0.0 || (speed == 0.0 && force != 0.0)) {
                return model_fail(msg, MODEL_DAMPER_TABLE,
                                  "%s: %s[%lu] = %s N at v = %s m/s: a damper resists motion, so its force must "
                                  "have the sign of the speed", source, names[k], (unsigned long)i,
                                  model_repr(a, force), model_repr(b, speed));
            }
        }
    }
    return MODEL_OK;
}

model_status damper_tables_init(DamperTables *t, const double *v, const double *D_on, const double *D_off,
                                size_t n, const char *source, char *msg)
{
    model_status status;
    memset(t, 0, sizeof *t);
    snprintf(t->source, sizeof t->source, "%s", source);
    status = validate_tables(v, n, D_on, n, D_off, n, t->source, msg);
    if (status != MODEL_OK) {
        return status;
    }
    t->v = malloc(3 * n * sizeof(double));
    if (t->v == NULL) {
        return model_fail(msg, MODEL_DAMPER_TABLE, "%s: out of memory for %lu rows", t->source, (unsigned long)n);
    }
    t->D_on = t->v + n;
    t->D_off = t->v + 2 * n;
    memcpy(t->v, v, n * sizeof(double));
    memcpy(t->D_on, D_on, n * sizeof(double));
    memcpy(t->D_off, D_off, n * sizeof(double));
    t->n = n;
    return MODEL_OK;
}

/* Illustrative two-state tables shaped after the seed's description (see damper.py). */
model_status damper_tables_default(DamperTables *t, char *msg)
{
    static const double v[13] = {-2.0, -1.0, -0.5, -0.25, -0.1, -0.05, 0.0, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0};
    static const double D_on[13] = {-9400.0, -8200.0, -6200.0, -4600.0, -2800.0, -1600.0, 0.0,
                                    2400.0, 4200.0, 7000.0, 8600.0, 9400.0, 9800.0};
    static const double D_off[13] = {-4600.0, -4100.0, -3100.0, -2300.0, -900.0, -500.0, 0.0,
                                     800.0, 1500.0, 3000.0, 3800.0, 4400.0, 4700.0};
    return damper_tables_init(t, v, D_on, D_off, 13, "built-in illustrative tables", msg);
}

void damper_tables_free(DamperTables *t)
{
    if (t != NULL) {
        free(t->v);
        t->v = t->D_on = t->D_off = NULL;
        t->n = 0;
    }
}

double damper_force(const DamperTables *t, double v, int hard)
{
    const double *table = hard ? t->D_on : t->D_off;
    const double *speeds = t->v;
    size_t lo = 0, hi = t->n, i = t->last;
    double v0;
    /* bisect_right(speeds, v) - 1, clipped to [0, n - 2]; the last interval first: successive
     * steps mostly stay in it, and where it holds v it is the interval the bisection finds */
    if (!((i == 0 || speeds[i] <= v) && (i == t->n - 2 || v < speeds[i + 1]))) {
        while (lo < hi) {
            size_t mid = (lo + hi) / 2;
            if (v < speeds[mid]) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        i = lo == 0 ? 0 : lo - 1;
        if (i > t->n - 2) {
            i = t->n - 2;
        }
        ((DamperTables *)t)->last = i;
    }
    v0 = speeds[i];
    return table[i] + (table[i + 1] - table[i]) * (v - v0) / (speeds[i + 1] - v0);
}

/* ---- CSV ------------------------------------------------------------------------------------- */

static int is_py_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r' ||
           (c >= '\x1c' && c <= '\x1f');
}

static int is_line_break(char c)
{
    return c == '\n' || c == '\r' || c == '\v' || c == '\f' || c == '\x1c' || c == '\x1d' || c == '\x1e';
}

/* Python's float(text) for ASCII text: 1 and *out on success, 0 if it is not a number. */
static int py_float(const char *text, double *out)
{
    char clean[512];
    const char *begin = text, *end = text + strlen(text), *c;
    size_t n = 0;
    int digits = 0, saw_exp_digit = 0, in_exp = 0, prev_digit = 0, saw_dot = 0;
    char *stop;
    while (begin < end && is_py_space(*begin)) {
        begin++;
    }
    while (end > begin && is_py_space(end[-1])) {
        end--;
    }
    if (begin == end || (size_t)(end - begin) >= sizeof clean) {
        return 0;
    }
    c = begin;
    if (*c == '+' || *c == '-') {
        clean[n++] = *c++;
    }
    {
        /* inf, infinity, nan (any case) */
        size_t rest = (size_t)(end - c);
        const char *words[3] = {"inf", "infinity", "nan"};
        int w;
        for (w = 0; w < 3; w++) {
            size_t len = strlen(words[w]), j;
            int same = rest == len;
            for (j = 0; same && j < len; j++) {
                char ch = c[j];
                if (ch >= 'A' && ch <= 'Z') {
                    ch = (char)(ch - 'A' + 'a');
                }
                same = ch == words[w][j];
            }
            if (same) {
                double value = w == 2 ? NAN : INFINITY;
                *out = clean[0] == '-' && n == 1 ? -value : value;
                return 1;
            }
        }
    }
    for (; c < end; c++) {
        if (*c >= '0' && *c <= '9') {
            clean[n++] = *c;
            if (in_exp) {
                saw_exp_digit = 1;
            } else {
                digits = 1;
            }
            prev_digit = 1;
        } else if (*c == '_') {
            if (!prev_digit || c + 1 >= end || !(c[1] >= '0' && c[1] <= '9')) {
                return 0;
            }
            prev_digit = 0;
        } else if (*c == '.' && !in_exp) {
            if (saw_dot) {
                return 0;
            }
            saw_dot = 1;
            clean[n++] = '.';
            prev_digit = 0;
        } else if ((*c == 'e' || *c == 'E') && !in_exp && digits) {
            clean[n++] = 'e';
            in_exp = 1;
            prev_digit = 0;
            if (c + 1 < end && (c[1] == '+' || c[1] == '-')) {
                clean[n++] = *++c;
            }
        } else {
            return 0;
        }
    }
    if (!digits || (in_exp && !saw_exp_digit)) {
        return 0;
    }
    clean[n] = '\0';
    *out = strtod(clean, &stop);
    return *stop == '\0';
}

typedef struct Row { size_t n; char **fields; } Row;

static void row_free(Row *row)
{
    size_t i;
    for (i = 0; i < row->n; i++) {
        free(row->fields[i]);
    }
    free(row->fields);
    row->fields = NULL;
    row->n = 0;
}

static int row_append(Row *row, const char *text, size_t len)
{
    char **grown = realloc(row->fields, (row->n + 1) * sizeof(char *));
    if (grown == NULL) {
        return 0;
    }
    row->fields = grown;
    row->fields[row->n] = malloc(len + 1);
    if (row->fields[row->n] == NULL) {
        return 0;
    }
    memcpy(row->fields[row->n], text, len);
    row->fields[row->n][len] = '\0';
    row->n++;
    return 1;
}

/* One line through Python's csv.reader (excel dialect, not strict): an empty line is an empty row. */
static int parse_csv_line(const char *line, size_t len, Row *row, char *buf)
{
    size_t i = 0, n;
    row->n = 0;
    row->fields = NULL;
    if (len == 0) {
        return 1;
    }
    for (;;) {
        n = 0;
        if (i < len && line[i] == '"') {
            i++;
            while (i < len) {
                if (line[i] == '"') {
                    if (i + 1 < len && line[i + 1] == '"') {
                        buf[n++] = '"';
                        i += 2;
                        continue;
                    }
                    i++;
                    break;
                }
                buf[n++] = line[i++];
            }
        }
        while (i < len && line[i] != ',') {
            buf[n++] = line[i++];
        }
        if (!row_append(row, buf, n)) {
            return 0;
        }
        if (i >= len) {
            return 1;
        }
        i++; /* the comma */
    }
}

/* Python's str(Path(path)): repeated slashes and "." components dropped, no trailing slash. */
static void normalise_path(char *out, size_t size, const char *path)
{
    size_t n = 0;
    const char *c = path;
    int absolute = path[0] == '/';
    if (absolute && n + 1 < size) {
        out[n++] = '/';
    }
    while (*c) {
        const char *start;
        size_t len;
        while (*c == '/') {
            c++;
        }
        start = c;
        while (*c && *c != '/') {
            c++;
        }
        len = (size_t)(c - start);
        if (len == 0 || (len == 1 && start[0] == '.')) {
            continue;
        }
        if (n > 0 && out[n - 1] != '/' && n + 1 < size) {
            out[n++] = '/';
        }
        if (n + len < size) {
            memcpy(out + n, start, len);
            n += len;
        }
    }
    if (n == 0) {
        out[n++] = '.';
    }
    out[n] = '\0';
}

static model_status read_file(const char *path, const char *shown, char **text, size_t *length, char *msg)
{
    char r1[DAMPER_SOURCE_LEN + 8];
    FILE *file;
    char *data = NULL;
    size_t size = 0, capacity = 0, got;
    int error;
    errno = 0;
    file = fopen(path, "rb");
    if (file != NULL) {
        for (;;) {
            if (size + 4096 + 1 > capacity) {
                char *grown;
                capacity = 2 * capacity + 8192;
                grown = realloc(data, capacity);
                if (grown == NULL) {
                    free(data);
                    fclose(file);
                    return model_fail(msg, MODEL_DAMPER_TABLE, "damper_table = '%s' cannot be read: out of memory",
                                      shown);
                }
                data = grown;
            }
            got = fread(data + size, 1, 4096, file);
            size += got;
            if (got < 4096) {
                break;
            }
        }
        error = ferror(file) ? errno : 0;
        fclose(file);
        if (error == 0) {
            data[size] = '\0';
            *text = data;
            *length = size;
            return MODEL_OK;
        }
        free(data);
    } else {
        error = errno;
    }
    model_repr_str(r1, sizeof r1, shown);
    return model_fail(msg, MODEL_DAMPER_TABLE, "damper_table = %s cannot be read: [Errno %d] %s: %s", r1, error,
                      strerror(error), r1);
}

model_status damper_tables_from_csv(DamperTables *t, const char *path, char *msg)
{
    char shown[DAMPER_SOURCE_LEN];
    char r1[600], r2[600];
    char *text = NULL, *buf = NULL;
    size_t length = 0, pos = 0, number = 0, n_rows = 0, capacity = 0, i;
    double *columns[3] = {NULL, NULL, NULL};
    int index[3] = {-1, -1, -1};
    int have_header = 0;
    model_status status;
    Row row;

    memset(t, 0, sizeof *t);
    normalise_path(shown, sizeof shown, path);
    status = read_file(path, shown, &text, &length, msg);
    if (status != MODEL_OK) {
        return status;
    }
    buf = malloc(length + 1);
    if (buf == NULL) {
        free(text);
        return model_fail(msg, MODEL_DAMPER_TABLE, "%s: out of memory", shown);
    }
    status = MODEL_OK;
    while (pos < length && status == MODEL_OK) {
        size_t start = pos, end;
        const char *first;
        while (pos < length && !is_line_break(text[pos])) {
            pos++;
        }
        end = pos;
        if (pos < length) {
            if (text[pos] == '\r' && pos + 1 < length && text[pos + 1] == '\n') {
                pos++;
            }
            pos++;
        }
        number++;
        if (!parse_csv_line(text + start, end - start, &row, buf)) {
            row_free(&row);
            status = model_fail(msg, MODEL_DAMPER_TABLE, "%s: out of memory", shown);
            break;
        }
        if (row.n == 0) {
            continue;
        }
        first = row.fields[0];
        while (is_py_space(*first)) {
            first++;
        }
        if (*first == '#') {
            row_free(&row);
            continue;
        }
        if (!have_header) {
            /* header = tuple(name.strip()); it must be a permutation of CSV_COLUMNS */
            char header[1200];
            size_t hn = 0, k;
            int counts[3] = {0, 0, 0}, ok = row.n == 3;
            for (k = 0; k < row.n; k++) {
                char *name = row.fields[k], *e;
                int c;
                while (is_py_space(*name)) {
                    name++;
                }
                e = name + strlen(name);
                while (e > name && is_py_space(e[-1])) {
                    e--;
                }
                *e = '\0';
                memmove(row.fields[k], name, strlen(name) + 1);
                for (c = 0; c < 3; c++) {
                    if (strcmp(row.fields[k], CSV_COLUMNS[c]) == 0) {
                        counts[c]++;
                        if (index[c] < 0) {
                            index[c] = (int)k;
                        }
                    }
                }
            }
            ok = ok && counts[0] == 1 && counts[1] == 1 && counts[2] == 1;
            if (!ok) {
                hn += (size_t)snprintf(header + hn, sizeof header - hn, "(");
                for (k = 0; k < row.n && hn < sizeof header; k++) {
                    hn += (size_t)snprintf(header + hn, sizeof header - hn, "%s%s", k ? ", " : "",
                                           model_repr_str(r1, sizeof r1, row.fields[k]));
                }
                if (hn < sizeof header) {
                    snprintf(header + hn, sizeof header - hn, "%s)", row.n == 1 ? "," : "");
                }
                status = model_fail(msg, MODEL_DAMPER_TABLE,
                                    "%s: columns %s do not match the expected ('v', 'D_on', 'D_off')", shown, header);
            }
            have_header = 1;
            row_free(&row);
            continue;
        }
        if (n_rows == capacity) {
            int c;
            capacity = capacity ? 2 * capacity : 64;
            for (c = 0; c < 3; c++) {
                double *grown = realloc(columns[c], capacity * sizeof(double));
                if (grown == NULL) {
                    status = model_fail(msg, MODEL_DAMPER_TABLE, "%s: out of memory", shown);
                    break;
                }
                columns[c] = grown;
            }
        }
        for (i = 0; i < 3 && status == MODEL_OK; i++) {
            const char *raw = (size_t)index[i] < row.n ? row.fields[index[i]] : "";
            if (!py_float(raw, &columns[i][n_rows])) {
                status = model_fail(msg, MODEL_DAMPER_TABLE, "%s: line %lu, column '%s': %s is not a number", shown,
                                    (unsigned long)number, CSV_COLUMNS[i], model_repr_str(r2, sizeof r2, raw));
            }
        }
        n_rows++;
        row_free(&row);
    }
    if (status == MODEL_OK && !have_header) {
        status = model_fail(msg, MODEL_DAMPER_TABLE, "%s: no header and no data", shown);
    }
    if (status == MODEL_OK) {
        status = damper_tables_init(t, columns[0], columns[1], columns[2], n_rows, shown, msg);
    }
    free(columns[0]);
    free(columns[1]);
    free(columns[2]);
    free(buf);
    free(text);
    return status;
}
