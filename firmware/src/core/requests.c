/* The requests of protocol v1 and their one answer each (docs/PROTOCOL.md sections 5 and 6):
 * board_handle looks the kind up in REQUESTS, checks the number of fields, reads each as a
 * 32-bit float, then hands the request to its handler. A refusal changes nothing and is rebuilt
 * as ERR with its text. */
#include <string.h>

#include "board.h"
#include "err_text.h"
#include "number.h"
#include "yield.h"

typedef struct {
    float values[4];          /* the fields as numbers (every request's fields are numbers) */
    const char *const *fields; /* as sent, for a refusal's text */
    uint32_t now_us;
} request_t;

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

/* A RANGE refusal, "<what> <sent><unit><why>[<bound><unit>]", if `refused`. */
static bool range_refused(answer_t *a, bool refused, const char *what, const char *sent,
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

/* What INF and VAC check first: the board carries the line, and no fault blocks the value. */
static bool setpoint_allowed(board_t *b, answer_t *a, bool has_line, const char *kind, float v)
{
    if (!has_line) {
        refuse(a, "NOLINE");
        text_add(&a->text, "this board has no ");
        text_add(&a->text, kind);
        text_add(&a->text, " line");
        return false;
    }
    return need_no_fault(b, a, kind, v);
}

static void set_inflation(board_t *b, answer_t *a, const request_t *r)
{
    static const float cap = HARD_CAP_INFLATION_KPA;
    float v = r->values[0];
    const char *sent = r->fields[0];
    if (!setpoint_allowed(b, a, BOARD_HAS_INFLATION, "INF", v) ||
        range_refused(a, v < 0.0f, "INF", sent, " kPa", " is below 0 (gauge)", NULL) ||
        range_refused(a, v > cap, "INF", sent, " kPa", " exceeds the hard cap ", &cap) ||
        range_refused(a, v > b->max_inflation_kpa, "INF", sent, " kPa",
                      " exceeds the LIM maximum ", &b->max_inflation_kpa))
        return;
    b->inflation_setpoint_kpa = v;
    ok_kpa(a, v);
}

static void set_vacuum(board_t *b, answer_t *a, const request_t *r)
{
    static const float deepest = VACUUM_FLOOR_KPA;
    float v = r->values[0];
    const char *sent = r->fields[0];
    if (!setpoint_allowed(b, a, BOARD_HAS_VACUUM, "VAC", v) ||
        range_refused(a, v > 0.0f, "VAC", sent, " kPa", " is above 0 (gauge)", NULL) ||
        range_refused(a, v < deepest, "VAC", sent, " kPa", " is deeper than the floor ", &deepest))
        return;
    b->vacuum_setpoint_kpa = v;
    ok_kpa(a, v);
}

static void set_rate(board_t *b, answer_t *a, const request_t *r)
{
    static const float most = MAX_TELEMETRY_HZ;
    float hz = r->values[0];
    if (range_refused(a, !(hz >= 0.0f && hz <= most), "rate", r->fields[0], " Hz",
                      " is outside 0..", &most))
        return;
    b->telemetry_hz = hz;
    /* Periods past ~17 min are treated as 17 min: the schedule's clock is 32-bit microseconds. */
    b->telemetry_period_us = hz > 0.001f ? (uint32_t)(1e6f / hz) : 1000000000u;
    b->next_telemetry_us = r->now_us; /* restarts the schedule: a TEL follows at once */
    ok_g(a, hz);
}

static void set_limits(board_t *b, answer_t *a, const request_t *r)
{
    const float *v = r->values;
    const char *const *sent = r->fields;
    static const float cap = HARD_CAP_INFLATION_KPA, ramp_cap = FIRMWARE_RAMP_KPA_PER_S,
                       dwell_cap = FIRMWARE_MAX_DWELL_S;
    float max_kpa = v[0], ramp = v[1], dwell = v[2], watchdog_ms = v[3];
    /* LIM may only tighten the board's own limits. */
    if (range_refused(a, max_kpa > cap, "max inflation", sent[0], " kPa", " exceeds the board's ",
                      &cap) ||
        range_refused(a, ramp > ramp_cap, "ramp", sent[1], " kPa/s", " exceeds the board's ",
                      &ramp_cap) ||
        range_refused(a, dwell > dwell_cap, "max dwell", sent[2], " s", " exceeds the board's ",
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
    if (range_refused(a, !(max_kpa > 0.0f), "max inflation", sent[0], " kPa", " must be above 0",
                      NULL) ||
        range_refused(a, !(ramp > 0.0f), "ramp", sent[1], " kPa/s", " must be above 0", NULL) ||
        range_refused(a, !(dwell > 0.0f), "max dwell", sent[2], " s", " must be above 0", NULL))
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

static void identify(board_t *b, answer_t *a, const request_t *r)
{
    (void)b;
    (void)r;
    frame_field(&a->w, BOARD_MODEL);
    frame_field(&a->w, FIRMWARE_VERSION);
    frame_field(&a->w, PROTOCOL_VERSION);
    frame_field(&a->w, "");
    if (BOARD_HAS_INFLATION)
        frame_field_raw(&a->w, BOARD_HAS_VACUUM ? "INF+VAC" : "INF");
    else if (BOARD_HAS_VACUUM)
        frame_field_raw(&a->w, "VAC");
    if (BOARD_HAS_VACUUM)
        frame_field(&a->w, CONTACT_FEATURE); /* the features (section 8): it decides contact */
}

static void heartbeat(board_t *b, answer_t *a, const request_t *r)
{
    (void)b; /* feeding the watchdog, as any frame does, is all it does */
    (void)a;
    (void)r;
}

static void vent_lines(board_t *b, answer_t *a, const request_t *r)
{
    (void)a;
    (void)r;
    board_vent(b);
}

static void clear_faults(board_t *b, answer_t *a, const request_t *r)
{
    (void)r;
    char hex[3];
    format_hex2(hex, b->faults);
    b->faults = 0;
    frame_field(&a->w, hex);
}

/* The requests of PROTOCOL.md section 5: kind, number of fields, handler. */
static const struct {
    const char *kind;
    uint8_t fields;
    void (*handle)(board_t *b, answer_t *a, const request_t *r);
} REQUESTS[] = {
    {"ID", 0, identify},        {"HB", 0, heartbeat},    {"INF", 1, set_inflation},
    {"VAC", 1, set_vacuum},     {"VENT", 0, vent_lines}, {"RATE", 1, set_rate},
    {"LIM", 4, set_limits},     {"CLR", 0, clear_faults},
};

static void dispatch(board_t *b, const frame_t *req, uint32_t now_us, answer_t *a)
{
    uint8_t k = 0;
    while (k < sizeof(REQUESTS) / sizeof(REQUESTS[0]) && strcmp(req->kind, REQUESTS[k].kind) != 0)
        k++;
    if (k == sizeof(REQUESTS) / sizeof(REQUESTS[0])) {
        refuse(a, "UNKNOWN");
        text_add(&a->text, "unknown request ");
        text_add(&a->text, req->kind);
        return;
    }
    if (req->nfields != REQUESTS[k].fields) {
        char n[4];
        refuse(a, "ARGS");
        text_add(&a->text, REQUESTS[k].kind);
        text_add(&a->text, " takes ");
        format_uint(n, REQUESTS[k].fields);
        text_add(&a->text, n);
        text_add(&a->text, " field(s)");
        return;
    }
    request_t r;
    r.fields = req->fields;
    r.now_us = now_us;
    for (uint8_t i = 0; i < REQUESTS[k].fields; i++) {
        if (i) /* between LIM's four; not before the first: a cycle run here would miss a new */
            core_yield(); /* INF or VAC setpoint by a whole millisecond */
        number_status_t status = parse_number(req->fields[i], &r.values[i]);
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
    frame_field(&a->w, REQUESTS[k].kind); /* an OK answer names the request first */
    REQUESTS[k].handle(b, a, &r);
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

