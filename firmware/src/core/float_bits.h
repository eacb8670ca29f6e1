/* A 32-bit float as m * 2^e, and back; round to nearest, ties to even: what number_parse.c and
 * number_print.c share. Internal to the number code. */
#ifndef OCTO_FLOAT_BITS_H
#define OCTO_FLOAT_BITS_H

#include <stdbool.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    bool negative;
    uint32_t mantissa; /* with the leading 1 of a normal float */
    int16_t exp2;      /* value = mantissa * 2^exp2 */
} float_parts_t;

static inline float_parts_t split(float value)
{
    uint32_t bits;
    memcpy(&bits, &value, sizeof(bits));
    float_parts_t f;
    uint8_t biased = (uint8_t)(bits >> 23);
    f.negative = (bits >> 31) != 0;
    f.mantissa = bits & 0x7FFFFFu;
    if (biased) {
        f.mantissa |= 0x800000u;
        f.exp2 = (int16_t)(biased - 150);
    } else {
        f.exp2 = -149;
    }
    return f;
}

static inline float join(bool negative, uint32_t mantissa, int16_t exp2) /* mantissa in [2^23, 2^24) */
{
    uint32_t bits = (negative ? 0x80000000u : 0) | (uint32_t)(exp2 + 150) << 23 |
                    (mantissa & 0x7FFFFFu);
    float value;
    memcpy(&value, &bits, sizeof(value));
    return value;
}

static inline bool round_up(uint32_t q, int half_cmp) /* to nearest, ties to even */
{
    return half_cmp > 0 || (half_cmp == 0 && (q & 1));
}


extern const uint64_t POW10_64[20]; /* 10^0 .. 10^19 (number_parse.c) */

#endif
