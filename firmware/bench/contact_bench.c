/* The contact detector alone on the ATmega2560, for bench/contact_firmware.py: plays a table
 * case's stream (build/contact_stream.h, written by the bench) through contact.c and raises
 * the probe pin (PB6) for every contact_update, the decision pin (PB7) for a pulse after each
 * decision, so the harness (contact_bench_emu.c) counts the cycles of each sample exactly as
 * bench/firmware.py counts the control cycle's. Built with -DBENCH_NO_DETECTOR it plays the
 * stream without the detector: the difference of the two builds is what the detector costs. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/pgmspace.h>
#include <avr/sleep.h>

#include "contact.h"
#include "contact_stream.h" /* CONTACT_STREAM_N, stream_op/t_ms/kpa[], STREAM_CONFIG */

enum { OP_SAMPLE, OP_START, OP_STOP };

#ifndef BENCH_NO_DETECTOR
static contact_t detector;
#endif
volatile uint32_t bench_decisions; /* read by nobody: keeps the detector's result alive */

int main(void)
{
    DDRB |= (1 << 6) | (1 << 7);
#ifndef BENCH_NO_DETECTOR
    contact_config_t cfg;
    contact_config_default(&cfg);
    STREAM_CONFIG(cfg);
    contact_init(&detector, &cfg);
#endif
    for (uint16_t i = 0; i < CONTACT_STREAM_N; i++) {
        uint8_t op = pgm_read_byte(&stream_op[i]);
        uint32_t t_ms = pgm_read_dword(&stream_t_ms[i]);
        float kpa = pgm_read_float(&stream_kpa[i]);
#ifdef BENCH_NO_DETECTOR
        bench_decisions += op + t_ms + (uint32_t)kpa;
#else
        contact_event_t ev;
        if (op == OP_START) {
            contact_start(&detector, t_ms);
        } else if (op == OP_STOP) {
            contact_stop(&detector);
        } else {
            PORTB |= 1 << 6;
            bool made = contact_update(&detector, t_ms, kpa, &ev);
            PORTB &= (uint8_t) ~(1 << 6);
            if (made) {
                bench_decisions++;
                PORTB |= 1 << 7;
                PORTB &= (uint8_t) ~(1 << 7);
            }
        }
#endif
    }
    cli();
    sleep_enable();
    sleep_cpu(); /* simavr: asleep with interrupts off is the end */
    return 0;
}
