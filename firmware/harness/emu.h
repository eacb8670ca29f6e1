/* The simavr harness's parts: octoboard_emu.c (plant, pacing, main) and wire.c (the pty, the
 * UART bridge and the output pins). One emulated MCU per process. */
#ifndef OCTOBOARD_EMU_H
#define OCTOBOARD_EMU_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "sim_avr.h"

/* ATmega2560 data-space addresses (datasheet, register summary). */
enum {
    R_DDRA = 0x21, R_PORTA = 0x22, R_DDRB = 0x24, R_PORTB = 0x25, R_TCCR1A = 0x80,
    R_OCR1AL = 0x88, R_OCR1AH = 0x89, R_UCSR0A = 0xC0, R_UBRR0L = 0xC4, R_UBRR0H = 0xC5,
};

/* octoboard_emu.c */
extern avr_t *avr;
extern FILE *trace; /* NULL unless --trace */
uint64_t now_cycles(void); /* emulated cycles since start, across resets */
void die(const char *what);

/* wire.c */
void wire_open(const char *link_path); /* takes <link>.lock, creates the pty and its link */
void wire_close(void);                 /* removes the link, then the lock */
void wire_attach(void);                /* hooks the UART and the port pins */
int wire_fd(void);                     /* the pty master, for waiting on host bytes */
bool wire_has_room(void);              /* room for more host bytes */
void wire_read_host(void);
void wire_schedule_inject(void);
void wire_flush(void);
void wire_timers_reset(void); /* a reset cancelled the cycle timers */
uint8_t wire_valves(void);    /* bit 0 fill, 1 exhaust closed, 2 vacuum generator, 3 vent closed */
double wire_pwm_duty(void);   /* OC1A as the valve's input sees it */
uint64_t wire_bytes_dropped(void);

#endif
