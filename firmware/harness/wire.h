/* The wire between the host and the emulated MCU (wire.c): a pty at a path of this run's own,
 * bytes into USART0 at its byte time, bytes out of it to the pty, and the output pins read for
 * the plant. It knows only simavr: the harness (octoboard_emu.c) hands it the MCU, the trace
 * and the clock, and calls it; it never calls back into the harness but through those. */
#ifndef OCTOBOARD_WIRE_H
#define OCTOBOARD_WIRE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "sim_avr.h"

typedef struct {
    avr_t *avr;
    FILE *trace;                  /* NULL unless --trace: events in emulated cycles */
    uint64_t (*now_cycles)(void); /* emulated cycles since start, across resets */
} wire_setup_t;

/* Takes <link>.lock, creates the pty and links it at link_path; false (with the reason on
 * stderr) if it cannot. */
bool wire_open(const char *link_path);
void wire_close(void);                      /* removes the link, then the lock */
void wire_attach(const wire_setup_t *setup); /* hooks the UART and the port pins */
int wire_fd(void);                          /* the pty master, for waiting on host bytes */
bool wire_has_room(void);                   /* room for more host bytes */
void wire_read_host(void);
void wire_schedule_inject(void);
void wire_flush(void);
void wire_timers_reset(void); /* a reset cancelled the cycle timers */
uint8_t wire_valves(void);    /* bit 0 fill, 1 exhaust closed, 2 vacuum generator, 3 vent closed */
double wire_pwm_duty(void);   /* OC1A as the valve's input sees it */
uint64_t wire_bytes_dropped(void);

#endif
