/* The board's side of protocol v1, as octogripper_ros/sim/board.py does it: requests and their
 * answers (requests.c), the host watchdog, overpressure, dwell, the ramp, latched faults and the
 * telemetry schedule (board.c). Pure logic over frames, times and measurements (no registers),
 * so it builds for the host too; main.c feeds it from the UART, the clock and the ADC. Its
 * facts (limits, bits, versions) are the simulated board's too: test/test_board_spec.py holds
 * octogripper_ros/sim/board_spec.py to this file. */
#ifndef OCTO_BOARD_H
#define OCTO_BOARD_H

#include <stdbool.h>
#include <stdint.h>

#include "contact.h"
#include "frame.h"

#define BOARD_MODEL "octoboard-mega2560"
#define FIRMWARE_VERSION "1.1.0"
#define PROTOCOL_VERSION "1"

/* Which lines this build drives (a split rig has a regulator board and a vacuum board). */
#ifndef BOARD_HAS_INFLATION
#define BOARD_HAS_INFLATION 1
#endif
#ifndef BOARD_HAS_VACUUM
#define BOARD_HAS_VACUUM 1
#endif

/* The firmware's own limits (PROTOCOL.md section 9); LIM may only tighten them. */
#define HARD_CAP_INFLATION_KPA 300.0f
#define OVERPRESSURE_MARGIN_KPA 10.0f
#define VACUUM_FLOOR_KPA (-80.0f)
#define FIRMWARE_RAMP_KPA_PER_S 5000.0f
#define FIRMWARE_MAX_DWELL_S 120.0f
#define DWELL_THRESHOLD_KPA 20.0f
#define DEFAULT_WATCHDOG_MS 500.0f
#define WATCHDOG_MIN_MS 50.0f
#define WATCHDOG_MAX_MS 10000.0f
#define DEFAULT_TELEMETRY_HZ 100.0f
#define MAX_TELEMETRY_HZ 2000.0f

enum {
    STATUS_INFLATING = 0x01,
    STATUS_VACUUM_ON = 0x02,
    STATUS_VENTED = 0x04,
    STATUS_WATCHDOG_ARMED = 0x08,
    STATUS_SEALED = 0x10,
};

/* The board's own contact detector (PROTOCOL.md section 15): a vacuum line's feature. */
#define CONTACT_FEATURE "CON"
#define CONTACT_QUEUE 4 /* decisions waiting for TX room; one more is dropped and counted */

enum {
    FAULT_OVERPRESSURE = 0x01,
    FAULT_WATCHDOG = 0x02,
    FAULT_SENSOR = 0x04,
    FAULT_LEAK = 0x08, /* defined by the protocol, never raised */
    FAULT_DWELL = 0x10,
};

typedef struct {
    float inflation_kpa; /* measured, gauge */
    float vacuum_kpa;
    bool inflation_sensor_ok; /* reading inside the sensor's physical range */
    bool vacuum_sensor_ok;
} measurement_t;

/* A decision waiting to go out, with the number its CON frame carries. */
typedef struct {
    contact_event_t event;
    uint16_t seq;
} board_decision_t;

typedef struct {
    /* commanded */
    float inflation_setpoint_kpa;
    float vacuum_setpoint_kpa;
    float inflation_target_kpa; /* the ramped setpoint the pressure loop follows */
    /* limits (LIM) */
    float max_inflation_kpa;
    float ramp_kpa_per_s;
    float ramp_kpa_per_ms;
    float dwell_threshold_kpa;
    uint32_t max_dwell_ms;  /* trips when dwelling longer than this (integer ms compare) */
    uint32_t watchdog_ms;   /* trips when silent longer than this */
    /* safety state */
    uint8_t faults;
    bool watchdog_armed;
    uint32_t last_frame_ms;
    bool dwelling;
    uint32_t dwell_since_ms;
    bool controlled_once;
    uint32_t last_control_ms;
    /* telemetry */
    float telemetry_hz;
    uint32_t telemetry_period_us;
    uint32_t next_telemetry_us;
    uint16_t telemetry_seq;
    /* contact (board_contact.c) */
    contact_t contact;
    bool contact_running;
    board_decision_t contact_queue[CONTACT_QUEUE]; /* oldest at contact_head */
    uint8_t contact_head, contact_queued;
    uint16_t contact_seq;     /* the next decision's number (mod 65536): 0 at boot */
    uint16_t contact_dropped; /* decisions that found the queue full: gaps in the numbers */
} board_t;

void board_init(board_t *b, uint32_t now_us);

/* A frame that passed the decoder: feeds the watchdog, executes, writes the one answer (OK or
 * ERR, same seq) into out. Returns the answer's length. (requests.c) */
uint8_t board_handle(board_t *b, const frame_t *req, uint32_t now_ms, uint32_t now_us,
                     char *out, uint8_t cap);

/* One control cycle, in the order of PROTOCOL.md section 9: watchdog, overpressure (and a
 * sensor out of range), dwell, ramp. */
void board_control(board_t *b, uint32_t now_ms, const measurement_t *m);

bool board_telemetry_due(const board_t *b, uint32_t now_us);
/* Writes the TEL frame and schedules the next one. Returns its length. */
uint8_t board_telemetry(board_t *b, uint32_t now_ms, uint32_t now_us, const measurement_t *m,
                        char *out, uint8_t cap);

uint8_t board_status(const board_t *b);

/* Both setpoints to 0: VENT, and the watchdog's, overpressure's and a sensor fault's action. */
void board_vent(board_t *b);

/* The contact detector on this cycle's vacuum sample (after board_control): started when the
 * vacuum setpoint leaves 0, stopped when it returns; decisions queue for board_contact_frame.
 * (board_contact.c) */
void board_contact(board_t *b, uint32_t now_ms, const measurement_t *m);

/* Writes the oldest queued decision as a CON frame; returns its length, 0 when none waits.
 * board_contact_sent forgets it once it went out (it stays queued while the TX ring is full). */
uint8_t board_contact_frame(const board_t *b, char *out, uint8_t cap);
void board_contact_sent(board_t *b);

#endif
