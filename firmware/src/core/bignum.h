/* Unsigned integers of 256 bits, just enough arithmetic for exact decimal <-> 32-bit float
 * conversion (number.c): a float32 is m * 2^e, a decimal field D * 10^E, and both boards round
 * the exact ratio the same way. Integer-only, so the AVR and the host build compute alike. */
#ifndef OCTO_BIGNUM_H
#define OCTO_BIGNUM_H

#include <stdbool.h>
#include <stdint.h>

#define BIG_LIMBS 16 /* 16-bit limbs, least significant first: the AVR multiplies 16x16 */

typedef struct {
    uint16_t limb[BIG_LIMBS];
    uint8_t len; /* limbs in use: every limb from len on is 0 (loops stop there: most fields
                    need two or three) */
} big_t;

void big_set(big_t *a, uint32_t value);
void big_mul_add(big_t *a, uint16_t factor, uint16_t addend); /* a = a * factor + addend */
void big_mul_pow10(big_t *a, uint8_t n); /* yields (yield.h) every four digits */
void big_shl(big_t *a, uint16_t bits);
uint16_t big_bits(const big_t *a); /* bit length: 0 for 0 */
bool big_is_zero(const big_t *a);

/* floor(n / m) for a quotient below 2^bits (bits <= 31); n becomes the remainder, m is kept.
 * Yields (yield.h) after each quotient bit: the one long loop here. */
uint32_t big_div(big_t *n, big_t *m, uint8_t bits);

/* The sign of 2 * rem - m: where a remainder lies against half the divisor. */
int big_half_cmp(const big_t *rem, const big_t *m);

#endif
