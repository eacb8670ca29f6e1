#include "number.h"

#include "bignum.h"
#include "float_bits.h"
#include "frame.h"
#include "yield.h"

const uint64_t POW10_64[20] = {
    1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull, 10000000ull, 100000000ull,
    1000000000ull, 10000000000ull, 100000000000ull, 1000000000000ull, 10000000000000ull,
    100000000000000ull, 1000000000000000ull, 10000000000000000ull, 100000000000000000ull,
    1000000000000000000ull, 10000000000000000000ull,
};

static bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

typedef struct {
    char digits[NUMBER_MAX_DIGITS]; /* significant digits: no leading or trailing zeros */
    uint16_t count;                  /* how many there are (only the first ones are kept) */
    uint16_t zeros;                  /* zeros after the last nonzero digit, so far */
    int16_t exp10;                   /* value = digits * 10^exp10 */
    bool negative;
} decimal_t;

static void take_digit(decimal_t *d, char c, bool fraction)
{
    if (fraction)
        d->exp10--;
    if (c == '0') {
        if (d->count) /* a leading zero is not significant; a trailing one may not be either */
            d->zeros++;
        return;
    }
    for (; d->zeros; d->zeros--) {
        if (d->count < NUMBER_MAX_DIGITS)
            d->digits[d->count] = '0';
        d->count++;
    }
    if (d->count < NUMBER_MAX_DIGITS)
        d->digits[d->count] = c;
    d->count++;
}

/* Python's float() (the simulated board) also takes "_" between digits: so does this. Returns
 * the digits' count; their value goes into *d (the mantissa) or *e (the exponent, saturated:
 * past +-9999 only its sign matters). */
static uint16_t scan_digits(const char **p, decimal_t *d, bool fraction, int32_t *e)
{
    uint16_t n = 0;
    while (is_digit(**p)) {
        char c = *(*p)++;
        n++;
        if (d != NULL)
            take_digit(d, c, fraction);
        else if ((*e = *e * 10 + (c - '0')) > 9999)
            *e = 9999;
        if (**p == '_' && is_digit((*p)[1]))
            (*p)++;
    }
    return n;
}

static bool scan(const char *text, decimal_t *d)
{
    const char *p = text;
    memset(d, 0, sizeof(*d));
    while (*p == ' ')
        p++;
    if (*p == '+' || *p == '-')
        d->negative = *p++ == '-';
    uint16_t mantissa_digits = scan_digits(&p, d, false, NULL);
    if (*p == '.') {
        p++;
        mantissa_digits += scan_digits(&p, d, true, NULL);
    }
    if (mantissa_digits == 0)
        return false;
    if (*p == 'e' || *p == 'E') {
        p++;
        bool negative = false;
        if (*p == '+' || *p == '-')
            negative = *p++ == '-';
        int32_t e = 0;
        if (scan_digits(&p, NULL, false, &e) == 0)
            return false;
        d->exp10 = (int16_t)(d->exp10 + (negative ? -e : e));
    }
    d->exp10 = (int16_t)(d->exp10 + d->zeros); /* 120.500 is 1205 * 10^-1 */
    while (*p == ' ')
        p++;
    return *p == '\0';
}

/* n / m for a quotient of 24 or 25 bits: the quotient, where the remainder lies against half
 * of m, and whether there is one. */
typedef struct {
    uint32_t q;
    int half_cmp;
    bool inexact;
} quotient_t;

static int compare_half(uint64_t rest, uint64_t m) /* the sign of 2 * rest - m; rest < m */
{
    return rest > m - rest ? 1 : rest == m - rest ? 0 : -1;
}

/* 64-bit division is slow on the AVR (no divider: a few thousand cycles): powers of two are
 * shifts, 32-bit operands take the 32-bit routine. */
static quotient_t divide_u64(uint64_t n, uint64_t m, uint8_t m_log2_if_power)
{
    quotient_t d;
    uint64_t rest;
    if (m_log2_if_power != 0xFF) {
        d.q = (uint32_t)(n >> m_log2_if_power);
        rest = n & (m - 1);
    } else if ((n >> 32) == 0 && (m >> 32) == 0) {
        uint32_t n32 = (uint32_t)n, m32 = (uint32_t)m;
        d.q = n32 / m32;
        rest = n32 - d.q * m32;
    } else {
        d.q = (uint32_t)(n / m);
        rest = n - (uint64_t)d.q * m;
    }
    d.half_cmp = compare_half(rest, m);
    d.inexact = rest != 0;
    return d;
}

static uint8_t bits32(uint32_t v)
{
    uint8_t n = 0;
    if (v >> 16) {
        v >>= 16;
        n = 16;
    }
    if (v >> 8) {
        v >>= 8;
        n = (uint8_t)(n + 8);
    }
    for (; v; v >>= 1)
        n++;
    return n;
}

static uint8_t bits64(uint64_t v)
{
    uint32_t hi = (uint32_t)(v >> 32);
    return hi ? (uint8_t)(32 + bits32(hi)) : bits32((uint32_t)v);
}


/* digits * 10^exp10 = n / m * 2^-shift, with n / m in [2^23, 2^25): in 64 bits when it fits
 * (every field a host sends: 250.0, 2.5, 0.1000005), else in 256. */
static quotient_t divide_decimal(const decimal_t *d, int16_t *shift)
{
    uint32_t head = 0; /* the first nine digits in 32 bits, the rest in 64 */
    uint8_t i = 0;
    for (; i < d->count && i < 9; i++)
        head = head * 10 + (uint32_t)(d->digits[i] - '0');
    uint64_t digits = head;
    for (; i < d->count; i++) /* count <= NUMBER_MAX_DIGITS: below 2^64 */
        digits = digits * 10 + (uint64_t)(d->digits[i] - '0');
    if (d->exp10 >= -19 && d->exp10 <= 19) {
        uint8_t e = (uint8_t)(d->exp10 < 0 ? -d->exp10 : d->exp10);
        uint64_t n = digits, m = 1;
        bool fits = true;
        if (d->exp10 >= 0) {
            fits = bits64(n) + bits64(POW10_64[e]) <= 64; /* (no 64-bit division to know) */
            n *= POW10_64[e];
        } else {
            m = POW10_64[e];
        }
        uint8_t n_bits = bits64(n), m_bits = bits64(m);
        *shift = (int16_t)(24 - (n_bits - m_bits));
        uint8_t power = m == 1 ? 0 : 0xFF; /* m is 1, or a power of ten past it */
        if (fits && *shift >= 0 && n_bits + *shift <= 63)
            return divide_u64(n << *shift, m, power);
        if (fits && *shift < 0 && m_bits - *shift <= 63)
            return divide_u64(n, m << -*shift, power == 0 ? (uint8_t)-*shift : 0xFF);
    }
    big_t n, m;
    big_set(&n, 0);
    for (uint8_t i = 0; i < d->count; i++)
        big_mul_add(&n, 10, (uint16_t)(d->digits[i] - '0'));
    core_yield();
    big_set(&m, 1);
    if (d->exp10 >= 0)
        big_mul_pow10(&n, (uint8_t)d->exp10);
    else
        big_mul_pow10(&m, (uint8_t)-d->exp10);
    *shift = (int16_t)(24 - ((int16_t)big_bits(&n) - (int16_t)big_bits(&m)));
    if (*shift > 0)
        big_shl(&n, (uint16_t)*shift);
    else
        big_shl(&m, (uint16_t)-*shift);
    quotient_t q;
    q.q = big_div(&n, &m, 25);
    q.half_cmp = big_half_cmp(&n, &m);
    q.inexact = !big_is_zero(&n);
    return q;
}

number_status_t parse_number(const char *text, float *out)
{
    decimal_t d;
    if (!scan(text, &d))
        return NUMBER_SYNTAX;
    if (d.count == 0) {
        *out = d.negative ? -0.0f : 0.0f;
        return NUMBER_OK;
    }
    if (d.count > NUMBER_MAX_DIGITS)
        return NUMBER_TOO_PRECISE;
    int16_t magnitude = (int16_t)(d.count + d.exp10); /* value in [10^(m-1), 10^m) */
    if (magnitude > 39)
        return NUMBER_TOO_LARGE;
    if (magnitude < -37) { /* below 1e-38, less than the smallest normal float */
        *out = d.negative ? -0.0f : 0.0f;
        return NUMBER_OK;
    }
    if (d.exp10 >= 0 && magnitude <= 7) { /* an integer below 10^7 < 2^24: exact (250.0, 120) */
        uint32_t v = 0;
        for (uint8_t i = 0; i < d.count; i++)
            v = v * 10 + (uint32_t)(d.digits[i] - '0');
        for (int16_t e = 0; e < d.exp10; e++)
            v *= 10;
        int16_t up = (int16_t)(24 - bits32(v));
        *out = join(d.negative, v << up, (int16_t)-up);
        return NUMBER_OK;
    }
    int16_t shift;
    quotient_t div = divide_decimal(&d, &shift);
    uint32_t q = div.q;
    int16_t exp2 = (int16_t)-shift;
    bool up;
    if (q >= (1ul << 24)) { /* 25 bits: the last one decides, the remainder breaks a tie */
        uint32_t last = q & 1;
        q >>= 1;
        exp2++;
        up = last && (div.inexact || (q & 1));
    } else {
        up = round_up(q, div.half_cmp);
    }
    q += up;
    if (q == (1ul << 24)) {
        q >>= 1;
        exp2++;
    }
    if (exp2 + 150 >= 255)
        return NUMBER_TOO_LARGE;
    *out = exp2 + 150 <= 0 ? (d.negative ? -0.0f : 0.0f) : join(d.negative, q, exp2);
    return NUMBER_OK;
}

