#include "board.h"

#include <string.h>

#include "number.h"

void board_init(board_t *b, uint32_t now_us)
{
    memset(b, 0, sizeof(*b));
    b->max_inflation_kpa = HARD_CAP_INFLATION_KPA;
    b->ramp_kpa_per_s = FIRMWARE_RAMP_KPA_PER_S;
    b->ramp_kpa_per_ms = FIRMWARE_RAMP_KPA_PER_S * 0.001f;
    b->max_dwell_ms = (uint32_t)(FIRMWARE_MAX_DWELL_S * 1000.0f);
    b->dwell_threshold_kpa = DWELL_THRESHOLD_KPA;
    b->watchdog_ms = (uint32_t)DEFAULT_WATCHDOG_MS;
    b->telemetry_hz = DEFAULT_TELEMETRY_HZ;
    b->telemetry_period_us = (uint32_t)(1e6f / DEFAULT_TELEMETRY_HZ);
    b->next_telemetry_us = now_us; /* streaming from boot, before any host */
    contact_config_t defaults;
    contact_config_default(&defaults);
    contact_init(&b->contact, &defaults);
}

void board_vent(board_t *b)
{
    b->inflation_setpoint_kpa = 0.0f;
    b->vacuum_setpoint_kpa = 0.0f;
}

uint8_t board_status(const board_t *b)
{
    uint8_t s = 0;
    if (b->inflation_setpoint_kpa > 0.0f)
        s |= STATUS_INFLATING;
    if (b->vacuum_setpoint_kpa < 0.0f)
        s |= STATUS_VACUUM_ON;
    if (b->inflation_setpoint_kpa == 0.0f && b->vacuum_setpoint_kpa == 0.0f)
        s |= STATUS_VENTED;
    if (b->watchdog_armed)
        s |= STATUS_WATCHDOG_ARMED;
    if (b->contact_running && b->contact.state == CONTACT_STATE_SEALED)
        s |= STATUS_SEALED;
    return s;
}

/* --- control cycle --------------------------------------------------------------------- */

void board_control(board_t *b, uint32_t now_ms, const measurement_t *m)
{
    uint32_t dt_ms = b->controlled_once ? now_ms - b->last_control_ms : 0;
    b->controlled_once = true;
    b->last_control_ms = now_ms;

    if (b->watchdog_armed && now_ms - b->last_frame_ms > b->watchdog_ms) {
        board_vent(b);
        b->faults |= FAULT_WATCHDOG;
        b->watchdog_armed = false;
    }
    if (BOARD_HAS_INFLATION && m->inflation_kpa > HARD_CAP_INFLATION_KPA + OVERPRESSURE_MARGIN_KPA) {
        board_vent(b);
        b->faults |= FAULT_OVERPRESSURE;
    }
    /* A sensor out of its physical range (a cut wire reads 0 V): the loop would be blind. */
    if ((BOARD_HAS_INFLATION && !m->inflation_sensor_ok) ||
        (BOARD_HAS_VACUUM && !m->vacuum_sensor_ok)) {
        board_vent(b);
        b->faults |= FAULT_SENSOR;
    }
    if (BOARD_HAS_INFLATION && m->inflation_kpa > b->dwell_threshold_kpa) {
        if (!b->dwelling) {
            b->dwelling = true;
            b->dwell_since_ms = now_ms;
        }
        if (now_ms - b->dwell_since_ms > b->max_dwell_ms) {
            b->inflation_setpoint_kpa = 0.0f;
            b->faults |= FAULT_DWELL;
        }
    } else {
        b->dwelling = false;
    }
    /* Ramp: up by at most ramp * dt, down at once (less pressure is the safe direction). */
    float target = b->inflation_target_kpa;
    float set = b->inflation_setpoint_kpa;
    if (set <= target) {
        target = set;
    } else {
        target += dt_ms == 1 ? b->ramp_kpa_per_ms : b->ramp_kpa_per_ms * (float)dt_ms;
        if (target > set)
            target = set;
    }
    b->inflation_target_kpa = target;
}

/* --- telemetry ------------------------------------------------------------------------- */

bool board_telemetry_due(const board_t *b, uint32_t now_us)
{
    return b->telemetry_hz > 0.0f && (int32_t)(now_us - b->next_telemetry_us) >= 0;
}

uint8_t board_telemetry(board_t *b, uint32_t now_ms, uint32_t now_us, const measurement_t *m,
                        char *out, uint8_t cap)
{
    frame_writer_t w;
    char num[16];
    frame_begin(&w, out, cap, b->telemetry_seq, "TEL");
    format_uint(num, now_ms);
    frame_field(&w, num);
    frame_field(&w, "");
    if (BOARD_HAS_INFLATION) {
        format_tenths(num, m->inflation_kpa);
        frame_field_raw(&w, num);
    }
    frame_field(&w, "");
    if (BOARD_HAS_VACUUM) {
        format_tenths(num, m->vacuum_kpa);
        frame_field_raw(&w, num);
    }
    format_hex2(num, board_status(b));
    frame_field(&w, num);
    format_hex2(num, b->faults);
    frame_field(&w, num);
    uint8_t len = frame_end(&w);

    b->telemetry_seq++;
    /* Next due: max(previous due + period, now - period): the average rate is kept and at most
     * one missed period is caught up, so a late loop sends no burst of backlog. */
    uint32_t next = b->next_telemetry_us + b->telemetry_period_us;
    uint32_t floor = now_us - b->telemetry_period_us;
    if ((int32_t)(next - floor) < 0)
        next = floor;
    b->next_telemetry_us = next;
    return len;
}
