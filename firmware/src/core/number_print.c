#include "number.h"

#include "bignum.h"
#include "float_bits.h"
#include "frame.h"

void format_tenths(char *out, float value)
{
    float_parts_t f = split(value);
    char *p = out;
    uint32_t m10 = f.mantissa * 10u; /* < 2^28 */
    uint32_t tenths;
    if (f.exp2 >= 0) {
        tenths = f.exp2 <= 4 ? m10 << f.exp2 : 2684354560u; /* saturated at 2^28 */
    } else if (f.exp2 <= -32) {
        tenths = 0; /* below 2^-5: far under half a tenth */
    } else {
        uint8_t sh = (uint8_t)-f.exp2;
        tenths = m10 >> sh;
        uint32_t rest = m10 & ((1ul << sh) - 1), half = 1ul << (sh - 1);
        tenths += round_up(tenths, rest > half ? 1 : rest == half ? 0 : -1);
    }
    if (f.negative && f.mantissa) /* -0.04 prints "-0.0" as printf does; -0.0 prints "0.0" */
        *p++ = '-';
    uint32_t whole = tenths / 10;
    p += format_uint(p, whole);
    *p++ = '.';
    *p++ = (char)('0' + (tenths - whole * 10));
    *p = '\0';
}

static const uint32_t POW10[] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000,
                                 1000000000};

/* Six significant digits of an integer value, rounded; *exp10 its decimal exponent. */
static uint32_t six_digits_of_integer(uint32_t v, int8_t *exp10)
{
    int8_t digits = 1;
    while (digits < 10 && v >= POW10[digits])
        digits++;
    *exp10 = (int8_t)(digits - 1);
    if (digits <= 6)
        return v * POW10[6 - digits];
    uint32_t div = POW10[digits - 6], q = v / div, rest = v - q * div;
    q += round_up(q, rest * 2 > div ? 1 : rest * 2 == div ? 0 : -1);
    return q;
}

/* Six significant digits of m * 2^exp2, rounded; *exp10 its decimal exponent. */
static uint32_t six_digits(const float_parts_t *f, int8_t *exp10)
{
    int16_t log2 = (int16_t)(f->exp2 + 23); /* a normal float: value in [2^log2, 2^(log2+1)) */
    int32_t t = (int32_t)log2 * 1233;       /* log10(2) ~ 1233 / 4096 */
    int16_t k = (int16_t)(t >= 0 ? t / 4096 : -((-t + 4095) / 4096));
    for (;;) {
        uint32_t q; /* value * 10^(5-k): below 10^7 < 2^24 */
        int half_cmp;
        if (f->exp2 < 0 && f->exp2 > -64 && k <= 5 && k >= -7) { /* 64 bits: 1e-7 .. 1e6 */
            uint64_t n = (uint64_t)f->mantissa * POW10_64[5 - k];
            uint8_t sh = (uint8_t)-f->exp2;
            uint64_t rest = n & ((1ull << sh) - 1), half = 1ull << (sh - 1);
            q = (uint32_t)(n >> sh);
            half_cmp = rest > half ? 1 : rest == half ? 0 : -1;
        } else {
            big_t n, m;
            big_set(&n, f->mantissa);
            big_set(&m, 1);
            if (f->exp2 >= 0)
                big_shl(&n, (uint16_t)f->exp2);
            else
                big_shl(&m, (uint16_t)-f->exp2);
            if (k <= 5)
                big_mul_pow10(&n, (uint8_t)(5 - k));
            else
                big_mul_pow10(&m, (uint8_t)(k - 5));
            q = big_div(&n, &m, 24);
            half_cmp = big_half_cmp(&n, &m);
        }
        if (q < 100000u) {
            k--;
        } else if (q >= 1000000u) {
            k++;
        } else {
            *exp10 = (int8_t)k;
            return q + round_up(q, half_cmp);
        }
    }
}

void format_g(char *out, float value)
{
    float_parts_t f = split(value);
    char *p = out;
    if (f.negative)
        *p++ = '-';
    if (f.mantissa == 0) {
        *p++ = '0';
        *p = '\0';
        return;
    }
    int8_t exp10;
    uint32_t sig;
    if (f.exp2 >= 0 && f.exp2 <= 7) {
        sig = six_digits_of_integer(f.mantissa << f.exp2, &exp10);
    } else if (f.exp2 < 0 && f.exp2 > -24 && (f.mantissa & ((1ul << -f.exp2) - 1)) == 0) {
        sig = six_digits_of_integer(f.mantissa >> -f.exp2, &exp10); /* 250.0, 1000.0 */
    } else {
        sig = six_digits(&f, &exp10);
    }
    if (sig >= 1000000u) { /* rounding carried into a new digit: 999999.5 -> 1e+06 */
        sig /= 10;
        exp10++;
    }
    char d[11];
    format_uint(d, sig); /* six digits: sig is in [10^5, 10^6) (no division: the AVR has none) */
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
                for (int8_t i = (int8_t)(exp10 + 1); i <= last; i++)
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
