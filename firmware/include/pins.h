/* Pin map of the reference board on an Arduino Mega 2560 (docs/FIRMWARE.md, "Pin map").
 * Port letters and bit numbers only, no register names, so the emulator harness includes this
 * file as well and reads the very pins the firmware drives. */
#ifndef OCTO_PINS_H
#define OCTO_PINS_H

/* Valve drivers (logic-level MOSFETs, pull-down on each gate): PORTA, Mega pins D22..D25. */
#define VALVE_PORT A
#define FILL_VALVE_BIT 0      /* D22: fill valve, normally closed, energise to fill */
#define EXHAUST_VALVE_BIT 1   /* D23: exhaust valve, normally open, energise to hold */
#define VACUUM_VALVE_BIT 2    /* D24: vacuum generator valve, normally closed */
#define VENT_VALVE_BIT 3      /* D25: vacuum vent valve, normally open, energise to hold */

/* Proportional valve input: OC1A = PB5 = D11, 10-bit fast PWM at 15.6 kHz, RC-filtered and
 * amplified to the valve's 0..10 V input (0 V exhausts, 50 % = closed). */
#define PWM_PORT B
#define PWM_BIT 5
#define PWM_TOP 1023

/* D12 = PB6 is high while a control cycle runs: a scope (or the emulator) measures its cost.
 * D13 = PB7, the Mega's own LED, is lit while any fault is latched. */
#define PROBE_PORT B
#define PROBE_BIT 6
#define LED_PORT B
#define LED_BIT 7

/* Sensors: ADC0 = A0 inflation, ADC1 = A1 vacuum, AVCC (5 V) reference. */
#define INF_SENSOR_ADC 0
#define VAC_SENSOR_ADC 1

#define F_CPU_HZ 16000000UL
#define UART_BAUD 115200UL

#endif
