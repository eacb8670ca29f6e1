/* Numbers on the wire: the strict decimal syntax of PROTOCOL.md section 5 in, "%.1f" and "%g"
 * out, without printf (so the AVR build links no floating-point printf). */
#ifndef OCTO_NUMBER_H
#define OCTO_NUMBER_H

#include <stdbool.h>

/* Optional sign, digits, optional fraction, optional exponent (strtod's decimal form; no hex,
 * no inf/nan), with Python's extras: surrounding spaces, "_" between digits. False if the text
 * is not such a number or its value is not finite as a 32-bit float (|v| < 3.4e38). */
bool parse_number(const char *text, float *out);

/* printf("%.1f"): -0.04 gives "-0.0" as Python does; out needs 16 bytes. */
void format_tenths(char *out, float value);

/* printf("%g") (6 significant digits, trailing zeros stripped); out needs 16 bytes. */
void format_g(char *out, float value);

#endif
