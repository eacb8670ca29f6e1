/* The ATmega2560's peripherals behind small calls: 1 kHz clock, ADC sequence, UART rings,
 * valve outputs. */
#ifndef OCTO_HW_H
#define OCTO_HW_H

#include <stdbool.h>
#include <stdint.h>

#include "board.h"
#include "control.h"

/* clock.c: Timer0, 1 ms tick */
void clock_init(void);
uint32_t clock_ms(void);
uint32_t clock_us(void);

/* sensors.c: ADC0/ADC1, a sequence of conversions per tick, averaged */
void sensors_init(void);
void sensors_start_sequence(void); /* from the tick interrupt */
bool sensors_take_ready(void);      /* true once per sequence handed over: run the cycle */
bool sensors_ready_pending(void);
void sensors_read(measurement_t *m); /* the last sequence's averages */

/* uart.c: USART0, interrupt-driven rings */
void uart_init(void);
bool uart_read(uint8_t *byte);
bool uart_rx_pending(void);
uint16_t uart_tx_free(void);
bool uart_write(const char *data, uint8_t len); /* all of it, or nothing if there is no room */
uint16_t uart_tx_written(void);      /* where the next byte written goes, counted since boot */
bool uart_tx_queued(uint16_t end);   /* the bytes written before `end` are not all gone yet */

/* outputs.c: valves, PWM, probe, LED */
void outputs_init(void); /* safe state: every valve de-energised */
void outputs_apply(const outputs_t *out);
void probe(bool high);
void fault_led(bool on);

#endif
