/* Numbers on the wire as 32-bit floats, exactly (docs/PROTOCOL.md section 5): the decimal syntax
 * in, correctly rounded to the nearest float (ties to even); "%.1f" and "%g" out, correctly
 * rounded from the float's exact value (ties to even), as printf and Python print them. No
 * printf, no strtod, no floating-point arithmetic: integer-only (bignum.c), so the AVR build
 * and the host build, and the simulated board (octogripper_ros/sim/float32.py), give the same
 * digits. number_parse.c reads, number_print.c prints. */
#ifndef OCTO_NUMBER_H
#define OCTO_NUMBER_H

#include <stdbool.h>
#include <stdint.h>

#define NUMBER_MAX_DIGITS 19 /* significant digits a field may carry (a double's repr has 17) */

typedef enum {
    NUMBER_OK,
    NUMBER_SYNTAX,      /* not a decimal number */
    NUMBER_TOO_LARGE,   /* beyond the largest 32-bit float (about 3.4e38) */
    NUMBER_TOO_PRECISE, /* more than NUMBER_MAX_DIGITS significant digits */
} number_status_t;

/* Optional sign, digits, optional fraction, optional exponent (no hex, no inf/nan), with
 * Python's extras: surrounding spaces, "_" between digits. A value below the smallest normal
 * float (1.17549e-38) is a zero of its sign. */
number_status_t parse_number(const char *text, float *out);

/* printf("%.1f"): -0.04 gives "-0.0", -0.0 gives "0.0"; out needs 16 bytes. Exact below
 * 2^28 (268435456); a larger value saturates there (no pressure comes near it). */
void format_tenths(char *out, float value);

/* printf("%g") (6 significant digits, trailing zeros stripped); out needs 16 bytes. */
void format_g(char *out, float value);

#endif
