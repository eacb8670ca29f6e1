#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "calibration.h"
#include "hw.h"
#include "pins.h"

#define SAMPLES_PER_CHANNEL 2 /* per 1 ms tick: 4 conversions of 104 us at 125 kHz */
#define ADC_CODES 1024.0

static const uint8_t CHANNELS[2] = {INF_SENSOR_ADC, VAC_SENSOR_ADC};

static volatile uint16_t acc[2];
static volatile uint8_t step;
static volatile bool converting;
static volatile bool ready; /* a sequence's sums wait for the control cycle */
static volatile uint16_t last_sum[2];
static volatile uint8_t last_count[2];

static void start(uint8_t channel)
{
    ADMUX = (1 << REFS0) | (channel & 0x07); /* AVCC reference */
    ADCSRA |= (1 << ADSC);
}

void sensors_init(void)
{
    DIDR0 = (1 << INF_SENSOR_ADC) | (1 << VAC_SENSOR_ADC); /* no digital input buffers */
    ADCSRB = 0;
    ADCSRA = (1 << ADEN) | (1 << ADIE) | (1 << ADPS2) | (1 << ADPS1) | (1 << ADPS0);
}

/* With interrupts off: the sums go to the control cycle, which runs at once on fresh data
 * (the loop's delay is what limits the gain it can use on a fast actuator). */
static void hand_over(void)
{
    for (uint8_t ch = 0; ch < 2; ch++) {
        last_sum[ch] = acc[ch];
        last_count[ch] = (uint8_t)(step / 2 + ((step & 1) && ch == 0));
        acc[ch] = 0;
    }
    converting = false;
    ready = true;
}

void sensors_start_sequence(void)
{
    if (converting) /* the last sequence did not finish: it hands over what it has (a dead */
        hand_over(); /* ADC: nothing, which the cycle reads as a sensor fault) */
    step = 0;
    converting = true;
    start(CHANNELS[0]);
}

ISR(ADC_vect)
{
    uint8_t ch = step & 1;
    acc[ch] += ADC;
    step++;
    if (step < 2 * SAMPLES_PER_CHANNEL)
        start(CHANNELS[step & 1]);
    else
        hand_over();
}

bool sensors_take_ready(void)
{
    bool was;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        was = ready;
        ready = false;
    }
    return was;
}

bool sensors_ready_pending(void)
{
    return ready;
}

static bool sampled; /* a tick has delivered conversions since reset */

/* kPa = BASE + SCALE * (code + 0.5): the ratiometric line through 10 % and 90 % of supply,
 * folded into two constants at compile time so a reading costs one multiply-add. */
#define SCALE(lo, hi) ((float)(((hi) - (lo)) / (0.8 * ADC_CODES)))
#define BASE(lo, hi, off) ((float)((lo) - (off) - 0.125 * ((hi) - (lo)) + 0.5 * ((hi) - (lo)) / (0.8 * ADC_CODES)))
#define VALID_LOW_CODE ((float)(SENSOR_VALID_LOW_FRACTION * ADC_CODES - 0.5))
#define VALID_HIGH_CODE ((float)(SENSOR_VALID_HIGH_FRACTION * ADC_CODES - 0.5))

static const float INVERSE[2 * SAMPLES_PER_CHANNEL + 1] = {0.0f, 1.0f, 0.5f, 1.0f / 3, 0.25f};

static float to_kpa(uint16_t sum, uint8_t count, float base, float scale, bool *ok)
{
    if (count == 0 || count > 2 * SAMPLES_PER_CHANNEL) {
        /* the first tick after reset has no samples yet; later, no sample means a dead ADC */
        *ok = !sampled;
        return 0.0f;
    }
    float code = (float)sum * INVERSE[count];
    *ok = code >= VALID_LOW_CODE && code <= VALID_HIGH_CODE;
    return base + scale * code;
}

void sensors_read(measurement_t *m)
{
    uint16_t sum[2];
    uint8_t count[2];
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE)
    {
        for (uint8_t ch = 0; ch < 2; ch++) {
            sum[ch] = last_sum[ch];
            count[ch] = last_count[ch];
        }
    }
    m->inflation_kpa = to_kpa(sum[0], count[0],
                              BASE(INF_SENSOR_MIN_KPA, INF_SENSOR_MAX_KPA, INF_SENSOR_OFFSET_KPA),
                              SCALE(INF_SENSOR_MIN_KPA, INF_SENSOR_MAX_KPA), &m->inflation_sensor_ok);
    m->vacuum_kpa = to_kpa(sum[1], count[1],
                           BASE(VAC_SENSOR_MIN_KPA, VAC_SENSOR_MAX_KPA, VAC_SENSOR_OFFSET_KPA),
                           SCALE(VAC_SENSOR_MIN_KPA, VAC_SENSOR_MAX_KPA), &m->vacuum_sensor_ok);
    if (count[0] && count[1])
        sampled = true;
}
