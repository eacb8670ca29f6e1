#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "hw.h"

#define TICKS_PER_MS 250 /* 16 MHz / 64 = 4 us per timer count */

static volatile uint32_t ms;

void clock_init(void)
{
    TCCR0A = (1 << WGM01);              /* CTC */
    TCCR0B = (1 << CS01) | (1 << CS00); /* clk/64 */
    OCR0A = TICKS_PER_MS - 1;
    TIMSK0 = (1 << OCIE0A);
}

ISR(TIMER0_COMPA_vect)
{
    ms++;
    sensors_start_sequence(); /* its completion runs the control cycle */
}

uint32_t clock_ms(void)
{
    uint32_t v;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { v = ms; }
    return v;
}

uint32_t clock_us(void)
{
    uint32_t m;
    uint8_t t;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        m = ms;
        t = TCNT0;
        if ((TIFR0 & (1 << OCF0A)) && t < TICKS_PER_MS / 2)
            m++; /* the compare matched after we disabled interrupts */
    }
    return m * 1000u + (uint32_t)t * 4u;
}
