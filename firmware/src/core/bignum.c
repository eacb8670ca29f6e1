#include "bignum.h"

#include <string.h>

#include "yield.h"

static void trim(big_t *a)
{
    while (a->len && a->limb[a->len - 1] == 0)
        a->len--;
}

void big_set(big_t *a, uint32_t value)
{
    memset(a, 0, sizeof(*a));
    a->limb[0] = (uint16_t)value;
    a->limb[1] = (uint16_t)(value >> 16);
    a->len = 2;
    trim(a);
}

void big_mul_add(big_t *a, uint16_t factor, uint16_t addend)
{
    uint16_t carry = addend;
    for (uint8_t i = 0; i < a->len; i++) {
        uint32_t t = (uint32_t)a->limb[i] * factor + carry;
        a->limb[i] = (uint16_t)t;
        carry = (uint16_t)(t >> 16);
    }
    if (carry && a->len < BIG_LIMBS)
        a->limb[a->len++] = carry;
}

void big_mul_pow10(big_t *a, uint8_t n)
{
    for (; n >= 4; n -= 4) {
        big_mul_add(a, 10000, 0);
        core_yield();
    }
    static const uint16_t SMALL[] = {1, 10, 100, 1000};
    if (n)
        big_mul_add(a, SMALL[n], 0);
}

void big_shl(big_t *a, uint16_t bits)
{
    if (a->len == 0)
        return;
    uint8_t words = (uint8_t)(bits / 16), rest = (uint8_t)(bits % 16);
    uint8_t len = (uint8_t)(a->len + words + 1);
    if (len > BIG_LIMBS)
        len = BIG_LIMBS;
    for (int8_t i = (int8_t)(len - 1); i >= 0; i--) {
        int8_t from = (int8_t)(i - words);
        uint16_t hi = from >= 0 ? a->limb[from] : 0;
        uint16_t lo = from >= 1 ? a->limb[from - 1] : 0;
        a->limb[i] = rest ? (uint16_t)(hi << rest | lo >> (16 - rest)) : hi;
    }
    a->len = len;
    trim(a);
}

static void shr1(big_t *a)
{
    for (uint8_t i = 0; i < a->len; i++) {
        uint16_t next = i + 1 < a->len ? a->limb[i + 1] : 0;
        a->limb[i] = (uint16_t)(a->limb[i] >> 1 | next << 15);
    }
    trim(a);
}

uint16_t big_bits(const big_t *a)
{
    if (a->len == 0)
        return 0;
    uint16_t v = a->limb[a->len - 1], bits = (uint16_t)(16 * (a->len - 1));
    while (v) {
        v >>= 1;
        bits++;
    }
    return bits;
}

bool big_is_zero(const big_t *a)
{
    return a->len == 0;
}

static int cmp(const big_t *a, const big_t *b)
{
    if (a->len != b->len)
        return a->len > b->len ? 1 : -1;
    for (int8_t i = (int8_t)(a->len - 1); i >= 0; i--)
        if (a->limb[i] != b->limb[i])
            return a->limb[i] > b->limb[i] ? 1 : -1;
    return 0;
}

static void sub(big_t *a, const big_t *b) /* a >= b */
{
    bool borrow = false;
    for (uint8_t i = 0; i < a->len; i++) {
        uint16_t x = a->limb[i], y = i < b->len ? b->limb[i] : 0;
        uint16_t d = (uint16_t)(x - y - borrow);
        borrow = x < y || (x == y && borrow);
        a->limb[i] = d;
    }
    trim(a);
}

__attribute__((weak)) void core_yield(void)
{
}

uint32_t big_div(big_t *n, big_t *m, uint8_t bits)
{
    /* Restoring division: the quotient is short (a float's mantissa, six digits), so one
     * compare-and-subtract per quotient bit. */
    uint32_t q = 0;
    big_shl(m, (uint16_t)(bits - 1));
    for (int8_t i = (int8_t)(bits - 1); i >= 0; i--) {
        if (cmp(n, m) >= 0) {
            sub(n, m);
            q |= (uint32_t)1 << i;
        }
        if (i)
            shr1(m);
        core_yield();
    }
    return q;
}

int big_half_cmp(const big_t *rem, const big_t *m)
{
    big_t twice = *rem;
    big_shl(&twice, 1);
    return cmp(&twice, m);
}
