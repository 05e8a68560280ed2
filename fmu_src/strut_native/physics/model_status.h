/* Status codes and message buffer of the native strut physics (mirror of strut_physics/errors.py).
 *
 * Every function that can fail returns a model_status and writes into `char msg[MODEL_MSG_LEN]`
 * a message that names the quantity and the value, worded as the Python reference words it.
 * The Python exception classes map one to one:
 *   InvalidParameterError -> MODEL_INVALID_PARAMETER   InvalidInputError -> MODEL_INVALID_INPUT
 *   StrokeLimitError      -> MODEL_STROKE_LIMIT        BottomingError    -> MODEL_BOTTOMING
 *   GasStateError         -> MODEL_GAS_STATE           DamperTableError  -> MODEL_DAMPER_TABLE
 *   ActuatorLimitError    -> MODEL_ACTUATOR_LIMIT
 */
#ifndef STRUT_MODEL_STATUS_H
#define STRUT_MODEL_STATUS_H

#include <stddef.h>

#define MODEL_MSG_LEN 512

typedef enum {
    MODEL_OK = 0,
    MODEL_INVALID_PARAMETER,
    MODEL_INVALID_INPUT,
    MODEL_STROKE_LIMIT,
    MODEL_BOTTOMING,
    MODEL_GAS_STATE,
    MODEL_DAMPER_TABLE,
    MODEL_ACTUATOR_LIMIT
} model_status;

/* The Python exception class name of a status ("InvalidParameterError", ...; "OK" for MODEL_OK). */
const char *model_status_name(model_status status);

/* Writes printf-style into msg (MODEL_MSG_LEN bytes, truncated) and returns `status`. */
model_status model_fail(char *msg, model_status status, const char *format, ...);

/* Python's repr() of a float ("0.1", "1e-05", "9420000.0", "nan", "-inf") into buf (>= 32 bytes);
 * returns buf. The messages use it wherever the Python f-strings print {value!r} or {value}. */
char *model_repr(char *buf, double value);

/* Python's repr() of a str ('name', "it's", with \\ \n \t \xNN escapes) into buf of `size` bytes. */
char *model_repr_str(char *buf, size_t size, const char *s);

/* Python's x ** y on floats: libm's pow, called for every exponent. Compilers fold pow(x, 2.0)
 * into x * x, which is correctly rounded, while glibc's pow is not always (measured: about 1 in
 * 1200 squares differ in the last bit); Python calls pow, so the port must too. */
double model_pow(double x, double y);

/* Python's str.replace("  ", " ") in place (the parameter messages apply it to drop empty units). */
void model_squeeze_double_spaces(char *s);

/* A function of the step's hot path, inlined into each caller whatever the compiler's size
 * heuristics say: gcc at -O2 keeps the Runge-Kutta stage's circuit and derivatives as calls, and
 * every call spills the live floating-point values (no xmm register survives a call on x86-64). */
#if defined(__GNUC__) || defined(__clang__)
#define MODEL_HOT_INLINE static inline __attribute__((always_inline))
#elif defined(_MSC_VER)
#define MODEL_HOT_INLINE static __forceinline
#else
#define MODEL_HOT_INLINE static inline
#endif

#endif
