#include <avr/io.h>

#include "calibration.h"
#include "hw.h"
#include "pins.h"

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define VALVE_PORTR CAT(PORT, VALVE_PORT)
#define VALVE_DDR CAT(DDR, VALVE_PORT)
#define AUX_PORTR CAT(PORT, PROBE_PORT) /* probe, LED and PWM share port B */
#define AUX_DDR CAT(DDR, PROBE_PORT)

#define VALVE_MASK                                                                            \
    ((1 << FILL_VALVE_BIT) | (1 << EXHAUST_VALVE_BIT) | (1 << VACUUM_VALVE_BIT) |             \
     (1 << VENT_VALVE_BIT))

void outputs_init(void)
{
    VALVE_PORTR &= (uint8_t)~VALVE_MASK; /* low first, then drive: never a glitch high */
    VALVE_DDR |= VALVE_MASK;
    AUX_PORTR &= (uint8_t) ~((1 << PROBE_BIT) | (1 << LED_BIT) | (1 << PWM_BIT));
    AUX_DDR |= (1 << PROBE_BIT) | (1 << LED_BIT);
    if (INFLATION_OUTPUT == INFLATION_OUTPUT_PROPORTIONAL) {
        OCR1A = 0; /* 0 V: full exhaust until the first control cycle */
        ICR1 = PWM_TOP;
        TCCR1A = (1 << COM1A1) | (1 << WGM11);                /* fast PWM, TOP = ICR1 */
        TCCR1B = (1 << WGM13) | (1 << WGM12) | (1 << CS10);  /* clk/1: 15.6 kHz */
        AUX_DDR |= (1 << PWM_BIT);
    }
}

void outputs_apply(const outputs_t *out)
{
    uint8_t v = 0;
    if (out->fill)
        v |= 1 << FILL_VALVE_BIT;
    if (out->exhaust_closed)
        v |= 1 << EXHAUST_VALVE_BIT;
    if (out->vacuum_on)
        v |= 1 << VACUUM_VALVE_BIT;
    if (out->vent_closed)
        v |= 1 << VENT_VALVE_BIT;
    VALVE_PORTR = (uint8_t)((VALVE_PORTR & (uint8_t)~VALVE_MASK) | v);
    if (INFLATION_OUTPUT == INFLATION_OUTPUT_PROPORTIONAL) {
        float duty = 0.5f + 0.5f * out->opening; /* -1 .. +1 -> 0 .. 100 % */
        OCR1A = (uint16_t)(duty * PWM_TOP + 0.5f);
    }
}

void probe(bool high)
{
    if (high)
        AUX_PORTR |= (1 << PROBE_BIT);
    else
        AUX_PORTR &= (uint8_t) ~(1 << PROBE_BIT);
}

void fault_led(bool on)
{
    if (on)
        AUX_PORTR |= (1 << LED_BIT);
    else
        AUX_PORTR &= (uint8_t) ~(1 << LED_BIT);
}
