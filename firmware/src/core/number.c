#include "number.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "frame.h"

static bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

/* Python's float() (the simulated board) also takes surrounding spaces and "_" between
 * digits; so does this, so both boards answer every field alike. Returns the digits' count. */
static uint8_t digits(const char **p, char **q)
{
    uint8_t n = 0;
    while (is_digit(**p)) {
        *(*q)++ = *(*p)++;
        n++;
        if (**p == '_' && is_digit((*p)[1]))
            (*p)++;
    }
    return n;
}

bool parse_number(const char *text, float *out)
{
    char clean[FRAME_MAX_LEN + 1]; /* a field is shorter than a frame */
    const char *p = text;
    char *q = clean;
    while (*p == ' ')
        p++;
    if (*p == '+' || *p == '-')
        *q++ = *p++;
    uint8_t mantissa_digits = digits(&p, &q);
    if (*p == '.') {
        *q++ = *p++;
        mantissa_digits += digits(&p, &q);
    }
    if (mantissa_digits == 0)
        return false;
    if (*p == 'e' || *p == 'E') {
        *q++ = *p++;
        if (*p == '+' || *p == '-')
            *q++ = *p++;
        if (digits(&p, &q) == 0)
            return false;
    }
    while (*p == ' ')
        p++;
    if (*p != '\0')
        return false;
    *q = '\0';
    float value = (float)strtod(clean, NULL);
    if (!isfinite(value))
        return false;
    if (fabsf(value) < FLT_MIN) /* subnormal: a signed zero, on the simulated board too */
        value = signbit(value) ? -0.0f : 0.0f;
    *out = value;
    return true;
}

void format_tenths(char *out, float value)
{
    char *p = out;
    if (value < 0.0f) {
        *p++ = '-';
        value = -value;
    }
    float scaled = value * 10.0f + 0.5f;
    uint32_t tenths = scaled < 4.0e9f ? (uint32_t)scaled : 4000000000u;
    uint32_t whole = tenths / 10; /* one division; format_uint does the rest by subtraction */
    p += format_uint(p, whole);
    *p++ = '.';
    *p++ = (char)('0' + (tenths - whole * 10));
    *p = '\0';
}

void format_g(char *out, float value)
{
    char *p = out;
    if (signbit(value)) {
        *p++ = '-';
        value = -value;
    }
    if (value == 0.0f) {
        *p++ = '0';
        *p = '\0';
        return;
    }
    /* Normalise to [1, 10) and take 6 significant digits. */
    int8_t exp10 = 0;
    float m = value;
    while (m >= 10.0f) {
        m /= 10.0f;
        exp10++;
    }
    while (m < 1.0f) {
        m *= 10.0f;
        exp10--;
    }
    uint32_t sig = (uint32_t)(m * 100000.0f + 0.5f);
    if (sig >= 1000000u) { /* rounding carried into a new digit: 9.999996 -> 10.0000 */
        sig /= 10;
        exp10++;
    }
    char d[6];
    for (int8_t i = 5; i >= 0; i--) {
        d[i] = (char)('0' + sig % 10);
        sig /= 10;
    }
    int8_t last = 5; /* last significant digit kept after stripping zeros */
    while (last > 0 && d[last] == '0')
        last--;
    if (exp10 >= -4 && exp10 < 6) {
        if (exp10 < 0) {
            *p++ = '0';
            *p++ = '.';
            for (int8_t i = -1; i > exp10; i--)
                *p++ = '0';
            for (int8_t i = 0; i <= last; i++)
                *p++ = d[i];
        } else {
            for (int8_t i = 0; i <= exp10; i++)
                *p++ = d[i];
            if (last > exp10) {
                *p++ = '.';
                for (int8_t i = exp10 + 1; i <= last; i++)
                    *p++ = d[i];
            }
        }
    } else {
        *p++ = d[0];
        if (last > 0) {
            *p++ = '.';
            for (int8_t i = 1; i <= last; i++)
                *p++ = d[i];
        }
        *p++ = 'e';
        *p++ = exp10 < 0 ? '-' : '+';
        uint8_t e = (uint8_t)(exp10 < 0 ? -exp10 : exp10);
        if (e >= 100)
            *p++ = (char)('0' + e / 100);
        *p++ = (char)('0' + (e / 10) % 10);
        *p++ = (char)('0' + e % 10);
    }
    *p = '\0';
}
