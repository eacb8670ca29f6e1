/* The pressure loops closed on the board: from the ramped inflation target, the vacuum
 * setpoint and the measured pressures to the valve outputs. Pure logic, host-buildable.
 *
 * Every output's de-energised state is the safe one (docs/FIRMWARE.md): the fill valve and the
 * vacuum generator valve are normally closed, the exhaust and vent valves normally open, and a
 * proportional valve's input at 0 V exhausts. A reset (all pins high-impedance, pulled down)
 * therefore vents both lines with no code running. */
#ifndef OCTO_CONTROL_H
#define OCTO_CONTROL_H

#include <stdbool.h>
#include <stdint.h>

typedef struct {
    bool fill;           /* fill valve energised: supply into the chamber */
    bool exhaust_closed; /* exhaust valve energised: the chamber holds its air */
    bool vacuum_on;      /* vacuum generator valve energised */
    bool vent_closed;    /* vacuum vent valve energised: the line holds its vacuum */
    float opening;       /* proportional valve: -1 exhaust .. 0 closed .. +1 fill */
} outputs_t;

typedef enum { VALVES_HOLD, VALVES_FILL, VALVES_EXHAUST } valve_action_t;

typedef struct {
    valve_action_t action; /* what the on-off valves do this cycle */
    uint8_t run;           /* cycles the action has lasted */
    bool settling;         /* a valve just closed: wait a cycle to see its whole effect */
    float last_kpa;        /* the previous cycle's measurement */
    float fill_step_kpa;   /* pressure change per cycle of a valve open, as last seen */
    float exhaust_step_kpa;
    bool fill_learnt;      /* seen at least once (else the priors of calibration.h) */
    bool exhaust_learnt;
    valve_action_t pulsed; /* the valve of a one-cycle pulse still settling */
    float pulse_from_kpa;  /* the pressure when it started */
    bool generator_on;
} loop_state_t;

void control_init(loop_state_t *s);

/* target_kpa: the ramped inflation target (0 = vent); vacuum_setpoint_kpa <= 0 (0 = vent). */
void control_step(loop_state_t *s, float target_kpa, float inflation_kpa,
                  float vacuum_setpoint_kpa, float vacuum_kpa, outputs_t *out);

#endif
