#include "board.h"

#include <string.h>

#include "err_text.h"
#include "number.h"
#include "yield.h"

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
}

static void vent(board_t *b)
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
    return s;
}

/* --- requests -------------------------------------------------------------------------- */

typedef struct {
    const char *kind;
    uint8_t arity;
} request_kind_t;

static const request_kind_t REQUESTS[] = {
    {"ID", 0}, {"HB", 0}, {"INF", 1}, {"VAC", 1}, {"VENT", 0}, {"RATE", 1}, {"LIM", 4}, {"CLR", 0},
};

typedef struct {
    frame_writer_t w;
    const char *code; /* NULL: OK */
    text_t text;
} answer_t;

static void refuse(answer_t *a, const char *code)
{
    a->code = code;
}

static void ok_kpa(answer_t *a, float v)
{
    char num[16];
    format_tenths(num, v);
    frame_field(&a->w, num);
}

static void ok_g(answer_t *a, float v)
{
    char num[16];
    core_yield(); /* LIM prints four */
    format_g(num, v);
    frame_field(&a->w, num);
}

static bool need_no_fault(board_t *b, answer_t *a, const char *kind, float value)
{
    if (value == 0.0f || !b->faults) /* zero is always allowed: it is the safe direction */
        return true;
    refuse(a, "FAULT");
    text_add(&a->text, kind);
    text_add(&a->text, " refused: faults ");
    text_faults(&a->text, b->faults);
    text_add(&a->text, " latched");
    return false;
}

static void set_inflation(board_t *b, answer_t *a, float v, const char *sent)
{
    if (!BOARD_HAS_INFLATION) {
        refuse(a, "NOLINE");
        text_add(&a->text, "this board has no INF line");
        return;
    }
    if (!need_no_fault(b, a, "INF", v))
        return;
    text_add(&a->text, "INF ");
    text_sent(&a->text, sent);
    if (v < 0.0f) {
        refuse(a, "RANGE");
        text_add(&a->text, " kPa is below 0 (gauge)");
        return;
    }
    if (v > HARD_CAP_INFLATION_KPA) {
        refuse(a, "RANGE");
        text_add(&a->text, " kPa exceeds the hard cap ");
        text_g(&a->text, HARD_CAP_INFLATION_KPA);
        text_add(&a->text, " kPa");
        return;
    }
    if (v > b->max_inflation_kpa) {
        refuse(a, "RANGE");
        text_add(&a->text, " kPa exceeds the LIM maximum ");
        text_g(&a->text, b->max_inflation_kpa);
        text_add(&a->text, " kPa");
        return;
    }
    b->inflation_setpoint_kpa = v;
    ok_kpa(a, v);
}

static void set_vacuum(board_t *b, answer_t *a, float v, const char *sent)
{
    if (!BOARD_HAS_VACUUM) {
        refuse(a, "NOLINE");
        text_add(&a->text, "this board has no VAC line");
        return;
    }
    if (!need_no_fault(b, a, "VAC", v))
        return;
    text_add(&a->text, "VAC ");
    text_sent(&a->text, sent);
    if (v > 0.0f) {
        refuse(a, "RANGE");
        text_add(&a->text, " kPa is above 0 (gauge)");
        return;
    }
    if (v < VACUUM_FLOOR_KPA) {
        refuse(a, "RANGE");
        text_add(&a->text, " kPa is deeper than the floor ");
        text_g(&a->text, VACUUM_FLOOR_KPA);
        text_add(&a->text, " kPa");
        return;
    }
    b->vacuum_setpoint_kpa = v;
    ok_kpa(a, v);
}

static void set_rate(board_t *b, answer_t *a, float hz, const char *sent, uint32_t now_us)
{
    if (!(hz >= 0.0f && hz <= MAX_TELEMETRY_HZ)) {
        refuse(a, "RANGE");
        text_add(&a->text, "rate ");
        text_sent(&a->text, sent);
        text_add(&a->text, " Hz is outside 0..");
        text_g(&a->text, MAX_TELEMETRY_HZ);
        text_add(&a->text, " Hz");
        return;
    }
    b->telemetry_hz = hz;
    /* Periods past ~17 min are treated as 17 min: the schedule's clock is 32-bit microseconds. */
    b->telemetry_period_us = hz > 0.001f ? (uint32_t)(1e6f / hz) : 1000000000u;
    b->next_telemetry_us = now_us; /* restarts the schedule: a TEL follows at once */
    ok_g(a, hz);
}

/* One LIM field against its bound: "<what> <sent> <unit> <why> [<bound> <unit>]". */
static bool limit_refused(answer_t *a, bool refused, const char *what, const char *sent,
                          const char *unit, const char *why, const float *bound)
{
    if (!refused)
        return false;
    refuse(a, "RANGE");
    text_add(&a->text, what);
    text_add(&a->text, " ");
    text_sent(&a->text, sent);
    text_add(&a->text, unit);
    text_add(&a->text, why);
    if (bound != NULL) {
        text_g(&a->text, *bound);
        text_add(&a->text, unit);
    }
    return true;
}

static void set_limits(board_t *b, answer_t *a, const float *v, const char *const *sent)
{
    static const float cap = HARD_CAP_INFLATION_KPA, ramp_cap = FIRMWARE_RAMP_KPA_PER_S,
                       dwell_cap = FIRMWARE_MAX_DWELL_S;
    float max_kpa = v[0], ramp = v[1], dwell = v[2], watchdog_ms = v[3];
    /* LIM may only tighten the board's own limits. */
    if (limit_refused(a, max_kpa > cap, "max inflation", sent[0], " kPa", " exceeds the board's ",
                      &cap) ||
        limit_refused(a, ramp > ramp_cap, "ramp", sent[1], " kPa/s", " exceeds the board's ",
                      &ramp_cap) ||
        limit_refused(a, dwell > dwell_cap, "max dwell", sent[2], " s", " exceeds the board's ",
                      &dwell_cap))
        return;
    if (!(watchdog_ms >= WATCHDOG_MIN_MS && watchdog_ms <= WATCHDOG_MAX_MS)) {
        refuse(a, "RANGE");
        text_add(&a->text, "watchdog timeout ");
        text_sent(&a->text, sent[3]);
        text_add(&a->text, " ms is outside ");
        text_g(&a->text, WATCHDOG_MIN_MS);
        text_add(&a->text, "..");
        text_g(&a->text, WATCHDOG_MAX_MS);
        text_add(&a->text, " ms");
        return;
    }
    if (b->inflation_setpoint_kpa > max_kpa) {
        refuse(a, "RANGE");
        text_add(&a->text, "INF setpoint ");
        text_g(&a->text, b->inflation_setpoint_kpa);
        text_add(&a->text, " kPa is above the new maximum ");
        text_sent(&a->text, sent[0]);
        text_add(&a->text, " kPa");
        return;
    }
    if (limit_refused(a, !(max_kpa > 0.0f), "max inflation", sent[0], " kPa", " must be above 0",
                      NULL) ||
        limit_refused(a, !(ramp > 0.0f), "ramp", sent[1], " kPa/s", " must be above 0", NULL) ||
        limit_refused(a, !(dwell > 0.0f), "max dwell", sent[2], " s", " must be above 0", NULL))
        return;
    b->max_inflation_kpa = max_kpa;
    b->ramp_kpa_per_s = ramp;
    b->ramp_kpa_per_ms = ramp * 0.001f;
    /* Elapsed whole ms > limit <=> elapsed > floor(limit): the cycle compares integers. A
     * running dwell timer keeps running: repeating LIM cannot defeat DWELL. */
    b->max_dwell_ms = (uint32_t)(dwell * 1000.0f);
    b->dwell_threshold_kpa = DWELL_THRESHOLD_KPA < max_kpa / 2 ? DWELL_THRESHOLD_KPA : max_kpa / 2;
    b->watchdog_ms = (uint32_t)watchdog_ms;
    for (uint8_t i = 0; i < 4; i++)
        ok_g(a, v[i]);
}

static void identify(answer_t *a)
{
    frame_field(&a->w, BOARD_MODEL);
    frame_field(&a->w, FIRMWARE_VERSION);
    frame_field(&a->w, PROTOCOL_VERSION);
    frame_field(&a->w, "");
    if (BOARD_HAS_INFLATION)
        frame_field_raw(&a->w, BOARD_HAS_VACUUM ? "INF+VAC" : "INF");
    else if (BOARD_HAS_VACUUM)
        frame_field_raw(&a->w, "VAC");
}

static void dispatch(board_t *b, const frame_t *req, uint32_t now_us, answer_t *a)
{
    const request_kind_t *kind = NULL;
    for (uint8_t i = 0; i < sizeof(REQUESTS) / sizeof(REQUESTS[0]); i++)
        if (strcmp(req->kind, REQUESTS[i].kind) == 0)
            kind = &REQUESTS[i];
    if (kind == NULL) {
        refuse(a, "UNKNOWN");
        text_add(&a->text, "unknown request ");
        text_add(&a->text, req->kind);
        return;
    }
    if (req->nfields != kind->arity) {
        char n[4];
        refuse(a, "ARGS");
        text_add(&a->text, kind->kind);
        text_add(&a->text, " takes ");
        format_uint(n, kind->arity);
        text_add(&a->text, n);
        text_add(&a->text, " field(s)");
        return;
    }
    float v[4];
    for (uint8_t i = 0; i < kind->arity; i++) {
        core_yield(); /* LIM reads four */
        number_status_t status = parse_number(req->fields[i], &v[i]);
        if (status != NUMBER_OK) {
            refuse(a, "ARGS");
            text_add(&a->text, "value '");
            text_add(&a->text, req->fields[i]);
            if (status == NUMBER_TOO_LARGE) {
                text_add(&a->text, "' is too large for a 32-bit float");
            } else if (status == NUMBER_TOO_PRECISE) {
                char n[4];
                format_uint(n, NUMBER_MAX_DIGITS);
                text_add(&a->text, "' has over ");
                text_add(&a->text, n);
                text_add(&a->text, " significant digits");
            } else {
                text_add(&a->text, "' is not a decimal number");
            }
            return;
        }
    }
    frame_field(&a->w, kind->kind); /* an OK answer names the request first */
    switch (kind - REQUESTS) {
    case 0:
        identify(a);
        break;
    case 1: /* HB: feeding the watchdog is all it does */
        break;
    case 2:
        set_inflation(b, a, v[0], req->fields[0]);
        break;
    case 3:
        set_vacuum(b, a, v[0], req->fields[0]);
        break;
    case 4:
        vent(b);
        break;
    case 5:
        set_rate(b, a, v[0], req->fields[0], now_us);
        break;
    case 6:
        set_limits(b, a, v, req->fields);
        break;
    default: { /* CLR */
        char hex[3];
        format_hex2(hex, b->faults);
        b->faults = 0;
        frame_field(&a->w, hex);
        break;
    }
    }
}

uint8_t board_handle(board_t *b, const frame_t *req, uint32_t now_ms, uint32_t now_us,
                     char *out, uint8_t cap)
{
    /* Any frame that decoded feeds and arms the watchdog, even one answered with ERR. */
    b->last_frame_ms = now_ms;
    b->watchdog_armed = true;

    answer_t a;
    a.code = NULL;
    a.text.len = 0;
    a.text.buf[0] = '\0';
    frame_begin(&a.w, out, cap, req->seq, "OK");
    dispatch(b, req, now_us, &a);
    if (a.code != NULL) { /* refused: nothing changed; the answer is rebuilt as ERR */
        frame_begin(&a.w, out, cap, req->seq, "ERR");
        frame_field(&a.w, a.code);
        text_fit(&a.text);
        frame_field(&a.w, a.text.buf);
    }
    return frame_end(&a.w);
}

/* --- control cycle --------------------------------------------------------------------- */

void board_control(board_t *b, uint32_t now_ms, const measurement_t *m)
{
    uint32_t dt_ms = b->controlled_once ? now_ms - b->last_control_ms : 0;
    b->controlled_once = true;
    b->last_control_ms = now_ms;

    if (b->watchdog_armed && now_ms - b->last_frame_ms > b->watchdog_ms) {
        vent(b);
        b->faults |= FAULT_WATCHDOG;
        b->watchdog_armed = false;
    }
    if (BOARD_HAS_INFLATION && m->inflation_kpa > HARD_CAP_INFLATION_KPA + OVERPRESSURE_MARGIN_KPA) {
        vent(b);
        b->faults |= FAULT_OVERPRESSURE;
    }
    /* A sensor out of its physical range (a cut wire reads 0 V): the loop would be blind. */
    if ((BOARD_HAS_INFLATION && !m->inflation_sensor_ok) ||
        (BOARD_HAS_VACUUM && !m->vacuum_sensor_ok)) {
        vent(b);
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
