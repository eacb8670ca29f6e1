#include "control.h"

#include <string.h>

#include "calibration.h"

void control_init(loop_state_t *s)
{
    memset(s, 0, sizeof(*s));
    s->fill_step_kpa = (float)VALVE_STEP_PRIOR_KPA;
    s->exhaust_step_kpa = 2.0f * (float)VALVE_STEP_PRIOR_KPA;
}

/* On-off valves move the pressure a whole step per cycle: on the 4.5 deg arm 10-16 kPa a
 * millisecond at low pressure, under 1 kPa near 250 kPa, and the loop sees a step only a
 * cycle after it starts. So: far from target a valve stays open; near it (within two of its
 * steps) it opens for one cycle and the next cycles wait to see the whole step, and it opens
 * only for an error over half its step (or VALVE_OPEN_ERROR_KPA). The pressure then settles
 * within half a step of target and never exhausts what it just filled. The steps are learnt
 * from what the valves did, pulses included; until then the fill step is taken as
 * VALVE_STEP_PRIOR_KPA and the exhaust's (twice the flow) as twice the fill's. */
static void learn_step(loop_state_t *s, float measured, float target)
{
    float change = measured - s->last_kpa;
    s->last_kpa = measured;
    if (target <= 0.0f) /* venting toward 0 kPa says nothing about a step near target */
        return;
    if (s->run >= 2 && s->action == VALVES_FILL && change > 0.0f) {
        s->fill_step_kpa = 0.5f * (s->fill_step_kpa + change);
        s->fill_learnt = true;
    } else if (s->run >= 2 && s->action == VALVES_EXHAUST && change < 0.0f) {
        s->exhaust_step_kpa = 0.5f * (s->exhaust_step_kpa - change);
        s->exhaust_learnt = true;
    }
}

/* A pulse's whole effect is in once its settling cycles are over. */
static void learn_pulse(loop_state_t *s, float measured)
{
    float change = measured - s->pulse_from_kpa;
    if (s->pulsed == VALVES_FILL && change > 0.0f) {
        s->fill_step_kpa = s->fill_learnt ? 0.5f * (s->fill_step_kpa + change) : change;
        s->fill_learnt = true;
    } else if (s->pulsed == VALVES_EXHAUST && change < 0.0f) {
        s->exhaust_step_kpa = s->exhaust_learnt ? 0.5f * (s->exhaust_step_kpa - change) : -change;
        s->exhaust_learnt = true;
    }
    s->pulsed = VALVES_HOLD;
}

static float exhaust_step(const loop_state_t *s)
{
    return s->exhaust_learnt ? s->exhaust_step_kpa : 2.0f * s->fill_step_kpa;
}

static float at_least_min_error(float kpa)
{
    return kpa > (float)VALVE_OPEN_ERROR_KPA ? kpa : (float)VALVE_OPEN_ERROR_KPA;
}

static valve_action_t decide(const loop_state_t *s, float error, bool *pulse)
{
    *pulse = false;
    if (error > at_least_min_error(0.5f * s->fill_step_kpa)) {
        *pulse = error < 2.0f * s->fill_step_kpa;
        return VALVES_FILL;
    }
    float down = exhaust_step(s);
    if (-error > at_least_min_error(0.5f * down)) {
        *pulse = -error < 2.0f * down;
        return VALVES_EXHAUST;
    }
    return VALVES_HOLD;
}

static void inflation_valves(loop_state_t *s, float target, float measured, outputs_t *out)
{
    learn_step(s, measured, target);
    valve_action_t next;
    bool pulse = false;
    if (target <= 0.0f) {
        next = VALVES_EXHAUST; /* vent: the exhaust stays open */
        s->settling = false;
        s->pulsed = VALVES_HOLD;
    } else if (s->settling) {
        next = VALVES_HOLD;
        s->settling = false;
    } else {
        if (s->pulsed != VALVES_HOLD)
            learn_pulse(s, measured);
        next = decide(s, target - measured, &pulse);
        if (next != VALVES_HOLD && s->action == next && s->run >= 1 && pulse)
            next = VALVES_HOLD; /* a pulse is one cycle long */
        else if (next != VALVES_HOLD && s->action != next && pulse) {
            s->pulsed = next; /* its step is measured once it has settled */
            s->pulse_from_kpa = measured;
        }
    }
    if (next != s->action) {
        s->settling = target > 0.0f && s->action != VALVES_HOLD; /* see the whole step first */
        s->action = next;
        s->run = 0;
    }
    if (s->run < 255)
        s->run++;
    out->fill = s->action == VALVES_FILL;
    out->exhaust_closed = s->action != VALVES_EXHAUST;
}

/* 1 / band, from 1 / PROPORTIONAL_BAND_LOW_KPA at 0 kPa to 1 / PROPORTIONAL_BAND_KPA at the
 * knee (interpolated as a gain: no division in the cycle). */
static float inverse_band(float measured)
{
    const float low = (float)(1.0 / PROPORTIONAL_BAND_LOW_KPA);
    const float high = (float)(1.0 / PROPORTIONAL_BAND_KPA);
    const float knee = (float)PROPORTIONAL_BAND_KNEE_KPA;
    if (measured >= knee)
        return high;
    if (measured <= 0.0f)
        return low;
    return low + (high - low) * (measured * (float)(1.0 / PROPORTIONAL_BAND_KNEE_KPA));
}

static float inflation_proportional(float target, float measured)
{
    if (target <= 0.0f)
        return -1.0f;
    float opening = (target - measured) * inverse_band(measured);
    if (opening > 1.0f)
        return 1.0f;
    if (opening < -1.0f)
        return -1.0f;
    return opening;
}

static void vacuum(loop_state_t *s, float setpoint, float measured, outputs_t *out)
{
    if (setpoint >= 0.0f) { /* off: generator closed, vent open */
        s->generator_on = false;
        out->vacuum_on = false;
        out->vent_closed = false;
        return;
    }
    if (s->generator_on)
        s->generator_on = measured > setpoint;
    else
        s->generator_on = measured > setpoint + (float)VACUUM_HYSTERESIS_KPA;
    out->vacuum_on = s->generator_on;
    out->vent_closed = true;
}

void control_step(loop_state_t *s, float target_kpa, float inflation_kpa,
                  float vacuum_setpoint_kpa, float vacuum_kpa, outputs_t *out)
{
    if (INFLATION_OUTPUT == INFLATION_OUTPUT_VALVES) {
        inflation_valves(s, target_kpa, inflation_kpa, out);
        out->opening = -1.0f;
    } else { /* the on-off valves stay de-energised: vented should the wiring be mixed up */
        out->opening = inflation_proportional(target_kpa, inflation_kpa);
        out->fill = false;
        out->exhaust_closed = false;
    }
    vacuum(s, vacuum_setpoint_kpa, vacuum_kpa, out);
}
