#include "control.h"

#include "calibration.h"

void control_init(loop_state_t *s)
{
    s->filling = false;
    s->exhausting = false;
    s->generator_on = false;
}

static void inflation_valves(loop_state_t *s, float target, float measured, outputs_t *out)
{
    if (target <= 0.0f) { /* vent: exhaust open, and it stays open */
        s->filling = s->exhausting = false;
        out->fill = false;
        out->exhaust_closed = false;
        return;
    }
    float error = target - measured;
    /* Three states with hysteresis: fill, hold (both closed), exhaust. */
    if (s->filling)
        s->filling = error > (float)VALVE_CLOSE_ERROR_KPA;
    else
        s->filling = error > (float)VALVE_OPEN_ERROR_KPA;
    if (s->exhausting)
        s->exhausting = error < -(float)VALVE_CLOSE_ERROR_KPA;
    else
        s->exhausting = error < -(float)VALVE_OPEN_ERROR_KPA;
    out->fill = s->filling;
    out->exhaust_closed = !s->exhausting;
}

static float inflation_proportional(float target, float measured)
{
    if (target <= 0.0f)
        return -1.0f;
    float opening = (target - measured) * (float)(1.0 / PROPORTIONAL_BAND_KPA);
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
    out->opening = inflation_proportional(target_kpa, inflation_kpa);
    if (INFLATION_OUTPUT == INFLATION_OUTPUT_VALVES) {
        inflation_valves(s, target_kpa, inflation_kpa, out);
    } else { /* the on-off valves stay de-energised: vented should the wiring be mixed up */
        out->fill = false;
        out->exhaust_closed = false;
    }
    vacuum(s, vacuum_setpoint_kpa, vacuum_kpa, out);
}
