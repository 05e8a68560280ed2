/* Status names, message formatting and Python's float repr (mirror of strut_physics/errors.py). */
#include "model_status.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *model_status_name(model_status status)
{
    switch (status) {
    case MODEL_OK: return "OK";
    case MODEL_INVALID_PARAMETER: return "InvalidParameterError";
    case MODEL_INVALID_INPUT: return "InvalidInputError";
    case MODEL_STROKE_LIMIT: return "StrokeLimitError";
    case MODEL_BOTTOMING: return "BottomingError";
    case MODEL_GAS_STATE: return "GasStateError";
    case MODEL_DAMPER_TABLE: return "DamperTableError";
    case MODEL_ACTUATOR_LIMIT: return "ActuatorLimitError";
    }
    return "StrutModelError";
}

model_status model_fail(char *msg, model_status status, const char *format, ...)
{
    va_list args;
    if (msg != NULL) {
        va_start(args, format);
        vsnprintf(msg, MODEL_MSG_LEN, format, args);
        va_end(args);
    }
    return status;
}

/* The shortest decimal that reads back as `value`, laid out as Python's float repr: fixed notation
 * for decimal exponents -4..15 (with at least one digit after the point), else d.ddde+XX. */
char *model_repr(char *buf, double value)
{
    char tmp[40], digits[24];
    int precision, exponent, n_digits, i, pos;
    const char *mantissa_end;
    if (isnan(value)) {
        strcpy(buf, "nan");
        return buf;
    }
    if (isinf(value)) {
        strcpy(buf, value > 0 ? "inf" : "-inf");
        return buf;
    }
    if (value == 0.0) {
        strcpy(buf, signbit(value) ? "-0.0" : "0.0");
        return buf;
    }
    for (precision = 1; precision <= 17; precision++) {
        sprintf(tmp, "%.*e", precision - 1, value);
        if (strtod(tmp, NULL) == value) {
            break;
        }
    }
    /* tmp is [-]d[.ddd]e[+-]XX */
    n_digits = 0;
    mantissa_end = strchr(tmp, 'e');
    for (i = 0; tmp + i < mantissa_end; i++) {
        if (tmp[i] >= '0' && tmp[i] <= '9') {
            digits[n_digits++] = tmp[i];
        }
    }
    while (n_digits > 1 && digits[n_digits - 1] == '0') {
        n_digits--;
    }
    digits[n_digits] = '\0';
    exponent = atoi(mantissa_end + 1);
    pos = 0;
    if (value < 0) {
        buf[pos++] = '-';
    }
    if (exponent < -4 || exponent >= 16) {
        buf[pos++] = digits[0];
        if (n_digits > 1) {
            buf[pos++] = '.';
            memcpy(buf + pos, digits + 1, (size_t)(n_digits - 1));
            pos += n_digits - 1;
        }
        sprintf(buf + pos, "e%c%02d", exponent < 0 ? '-' : '+', exponent < 0 ? -exponent : exponent);
        return buf;
    }
    if (exponent < 0) {
        buf[pos++] = '0';
        buf[pos++] = '.';
        for (i = 0; i < -exponent - 1; i++) {
            buf[pos++] = '0';
        }
        memcpy(buf + pos, digits, (size_t)n_digits);
        pos += n_digits;
        buf[pos] = '\0';
        return buf;
    }
    for (i = 0; i <= exponent; i++) {
        buf[pos++] = i < n_digits ? digits[i] : '0';
    }
    buf[pos++] = '.';
    if (n_digits > exponent + 1) {
        memcpy(buf + pos, digits + exponent + 1, (size_t)(n_digits - exponent - 1));
        pos += n_digits - exponent - 1;
    } else {
        buf[pos++] = '0';
    }
    buf[pos] = '\0';
    return buf;
}

char *model_repr_str(char *buf, size_t size, const char *s)
{
    size_t pos = 0;
    char quote = '\'';
    const unsigned char *c;
    char esc[8];
    if (size == 0) {
        return buf;
    }
    if (s == NULL) {
        snprintf(buf, size, "None");
        return buf;
    }
    if (strchr(s, '\'') != NULL && strchr(s, '"') == NULL) {
        quote = '"';
    }
#define PUT(ch) do { if (pos + 1 < size) buf[pos++] = (ch); } while (0)
    PUT(quote);
    for (c = (const unsigned char *)s; *c; c++) {
        if (*c == '\\' || *c == (unsigned char)quote) {
            PUT('\\');
            PUT((char)*c);
        } else if (*c == '\n') {
            PUT('\\'); PUT('n');
        } else if (*c == '\r') {
            PUT('\\'); PUT('r');
        } else if (*c == '\t') {
            PUT('\\'); PUT('t');
        } else if (*c < 0x20 || *c == 0x7f) {
            size_t k;
            sprintf(esc, "\\x%02x", *c);
            for (k = 0; esc[k]; k++) {
                PUT(esc[k]);
            }
        } else {
            PUT((char)*c);
        }
    }
    PUT(quote);
#undef PUT
    buf[pos] = '\0';
    return buf;
}

void model_squeeze_double_spaces(char *s)
{
    char *out = s;
    const char *in = s;
    while (*in) {
        if (in[0] == ' ' && in[1] == ' ') {
            *out++ = ' ';
            in += 2;
        } else {
            *out++ = *in++;
        }
    }
    *out = '\0';
}

double model_pow(double x, double y)
{
    volatile double exponent = y; /* hides the exponent from the compiler: no folding into x * x */
    return pow(x, exponent);
}
